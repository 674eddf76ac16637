# The `screen` program: a thin layer that parses the command line and wires the
# engine libraries together. One source file per subcommand.
add_executable(screen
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
target_link_libraries(screen PRIVATE nlohmann_json::nlohmann_json
  mountscreen_analysis mountscreen_generate mountscreen_screen mountscreen_discover mountscreen_report mountscreen_io mountscreen_diag CLI11::CLI11 mountscreen_fmt mountscreen_options)
target_compile_definitions(screen PRIVATE MOUNTSCREEN_VERSION="${PROJECT_VERSION}")
if(MOUNTSCREEN_STATIC_PROGRAM)
  # No dynamic loader at start-up: mapping and relocating 13 shared libraries cost
  # ~4 ms of every run on the project's virtual machines (docs/benchmarks.md).
  target_link_options(screen PRIVATE -static)
endif()
