# The rule-file grammar: text -> AST with spans. parser.cpp is the only translation
# unit in the project that includes PEGTL (its templates are heavy).
add_library(mountscreen_grammar parser.cpp print.cpp)
target_include_directories(mountscreen_grammar PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mountscreen_grammar
  PUBLIC mountscreen_diag
  PRIVATE taocpp::pegtl mountscreen_fmt mountscreen_options)
