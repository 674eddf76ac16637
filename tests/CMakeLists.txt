# Tests mirror the sources: engine/<dir>/<file>.cpp <-> tests/engine/<dir>/<file>_test.cpp.
add_subdirectory(engine)
add_subdirectory(grammar)
if(MOUNTSCREEN_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
add_subdirectory(interop)
add_subdirectory(mpi)
add_subdirectory(report)
