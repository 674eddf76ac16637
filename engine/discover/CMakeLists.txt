# Requirement discovery: `screen rank` (single limits, Spearman) and `screen suggest`
# (lines over pairs of quantities, held-out check). Stands on screen's metrics
# (thresholds, RPI) and its Dataset; knows nothing of the command line or the report.
add_library(mountscreen_discover table.cpp row_order.cpp rank.cpp suggest.cpp)
target_include_directories(mountscreen_discover PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mountscreen_discover
  PUBLIC mountscreen_screen
  PRIVATE nlohmann_json::nlohmann_json mountscreen_fmt mountscreen_options)
