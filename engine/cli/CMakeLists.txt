# The `screen` program: a thin layer that parses the command line and wires the
# engine libraries together. One source file per subcommand, compiled once (an object
# library) into two programs that differ only in how a process starts
# (engine/dist/launch.hpp): `screen`, without MPI, and `screen-mpi`, which `screen`
# becomes under mpirun/srun, built where MPI is found.
add_library(mountscreen_cli OBJECT
  main.cpp
  analyze_command.cpp
  schema_command.cpp
  generate_command.cpp
  screen_command.cpp
  tune_command.cpp
  check_command.cpp
  inspect_command.cpp
  convert_command.cpp
  one_setup.cpp
  rank_command.cpp
  suggest_command.cpp)
target_link_libraries(mountscreen_cli PUBLIC nlohmann_json::nlohmann_json
  mountscreen_analysis mountscreen_generate mountscreen_screen mountscreen_discover mountscreen_report
  mountscreen_io mountscreen_dist mountscreen_diag CLI11::CLI11 mountscreen_fmt mountscreen_options)
target_compile_definitions(mountscreen_cli PRIVATE MOUNTSCREEN_VERSION="${PROJECT_VERSION}")

add_executable(screen)
target_link_libraries(screen PRIVATE mountscreen_cli mountscreen_dist_local)
if(MOUNTSCREEN_STATIC_PROGRAM)
  # No dynamic loader at start-up: mapping and relocating 13 shared libraries cost
  # ~4 ms of every run on the project's virtual machines (docs/benchmarks.md).
  target_link_options(screen PRIVATE -static)
endif()

if(TARGET mountscreen_dist_mpi)
  # Linked dynamically whatever MOUNTSCREEN_STATIC_PROGRAM says: Debian's Open MPI
  # has no static archives (and its plugins are loaded at run time anyway).
  add_executable(screen-mpi)
  target_link_libraries(screen-mpi PRIVATE mountscreen_cli mountscreen_dist_mpi)
  # Building `screen` builds the program it hands over to under mpirun, so the two
  # never come from different sources.
  add_dependencies(screen screen-mpi)
endif()
