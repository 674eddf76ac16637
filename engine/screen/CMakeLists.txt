add_library(mountscreen_screen request.cpp evaluation.cpp metric_bins.cpp metrics.cpp scan_pipeline.cpp
  screening.cpp tune.cpp breakpoints.cpp)
target_include_directories(mountscreen_screen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mountscreen_screen
  PUBLIC mountscreen_exec mountscreen_dist mountscreen_expr mountscreen_io mountscreen_grammar
  PRIVATE nlohmann_json::nlohmann_json mountscreen_fmt mountscreen_options)
