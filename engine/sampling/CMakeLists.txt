find_package(Boost 1.74 REQUIRED)  # header-only Boost.Random (Sobol, Joe-Kuo directions)
add_library(mountscreen_sampling counter_rng.cpp design.cpp)
target_include_directories(mountscreen_sampling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mountscreen_sampling
  PUBLIC mountscreen_model
  PRIVATE Boost::headers mountscreen_fmt mountscreen_options)
