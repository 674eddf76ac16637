add_library(mountscreen_model setup.cpp setup_file.cpp model.cpp assembly.cpp)
target_include_directories(mountscreen_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mountscreen_model
  PUBLIC Eigen3::Eigen mountscreen_diag
  PRIVATE mountscreen_toml mountscreen_fmt mountscreen_options)
