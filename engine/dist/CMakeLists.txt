# The ranks of a run (reducer.hpp). mountscreen_dist: the Reducer interface, the
# local (one-process) implementation and what the error protocol exchanges; every
# module that works across ranks uses only it. How a process starts (launch.hpp) is
# linked into each program on its own: mountscreen_dist_local into `screen` (no MPI),
# mountscreen_dist_mpi into `screen-mpi`, which only exists where MPI is found.
add_library(mountscreen_dist reducer.cpp launch_env.cpp)
target_include_directories(mountscreen_dist PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mountscreen_dist PUBLIC mountscreen_diag
  PRIVATE nlohmann_json::nlohmann_json mountscreen_fmt mountscreen_options)

add_library(mountscreen_dist_local launch_local.cpp)
target_link_libraries(mountscreen_dist_local PUBLIC mountscreen_dist PRIVATE mountscreen_fmt mountscreen_options)

# Optional: without MPI the build has `screen` alone, and `mpirun screen` stops with
# mpi-not-built. The C API from C++, without the deprecated C++ bindings (libmpi_cxx).
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_library(mountscreen_dist_mpi mpi_reducer.cpp)
  target_link_libraries(mountscreen_dist_mpi PUBLIC mountscreen_dist MPI::MPI_CXX PRIVATE mountscreen_options)
endif()
