add_library(mountscreen_expr binder.cpp program.cpp ranges.cpp reference.cpp)
target_include_directories(mountscreen_expr PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mountscreen_expr
  PUBLIC mountscreen_grammar mountscreen_diag  # bound.hpp holds grammar's AST and spans
  PRIVATE mountscreen_fmt mountscreen_options)
