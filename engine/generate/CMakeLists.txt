find_package(Threads REQUIRED)
add_library(mountscreen_generate generator.cpp parts.cpp)
target_include_directories(mountscreen_generate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mountscreen_generate
  PUBLIC mountscreen_exec mountscreen_dist mountscreen_sampling mountscreen_analysis mountscreen_io
  PRIVATE Threads::Threads mountscreen_fmt nlohmann_json::nlohmann_json mountscreen_options)
