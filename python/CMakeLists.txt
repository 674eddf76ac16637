# The Python package `mountscreen` (docs/python.md): __init__.py and the pybind11
# extension _mountscreen, placed together in <build dir>/python/mountscreen so that
# PYTHONPATH=<build dir>/python imports it. The extension is thin: it converts Python
# arguments to the engine's inputs and its results back, and runs the same entry
# points as the `screen` program.
pybind11_add_module(mountscreen_python MODULE NO_EXTRAS
  module.cpp
  arrays.cpp
  errors.cpp
  arguments.cpp
  screening.cpp)
set(MOUNTSCREEN_PYTHON_PACKAGE ${PROJECT_BINARY_DIR}/python/mountscreen)
set_target_properties(mountscreen_python PROPERTIES
  OUTPUT_NAME _mountscreen
  LIBRARY_OUTPUT_DIRECTORY ${MOUNTSCREEN_PYTHON_PACKAGE}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(mountscreen_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(mountscreen_python PRIVATE
  mountscreen_analysis mountscreen_generate mountscreen_screen mountscreen_discover mountscreen_report mountscreen_io mountscreen_diag mountscreen_exec
  mountscreen_toml mountscreen_fmt mountscreen_options)
target_compile_definitions(mountscreen_python PRIVATE MOUNTSCREEN_VERSION="${PROJECT_VERSION}")
# Only PyInit__mountscreen is exported (exports.map): the engine's and the codecs' symbols
# (linked from static archives) stay inside, so they cannot clash with another extension's.
target_link_options(mountscreen_python PRIVATE
  -Wl,--exclude-libs,ALL -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
set_property(TARGET mountscreen_python APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)

set(MOUNTSCREEN_PYTHON_SOURCES __init__.py)
set(MOUNTSCREEN_PYTHON_COPIES)
foreach(f IN LISTS MOUNTSCREEN_PYTHON_SOURCES)
  add_custom_command(
    OUTPUT ${MOUNTSCREEN_PYTHON_PACKAGE}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/mountscreen/${f}
            ${MOUNTSCREEN_PYTHON_PACKAGE}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mountscreen/${f}
    VERBATIM)
  list(APPEND MOUNTSCREEN_PYTHON_COPIES ${MOUNTSCREEN_PYTHON_PACKAGE}/${f})
endforeach()
add_custom_target(mountscreen_python_files DEPENDS ${MOUNTSCREEN_PYTHON_COPIES})
add_dependencies(mountscreen_python mountscreen_python_files)
