# Interop tests (label `interop`): files our writer produces must read back in
# DuckDB and hyparquet (pinned npm packages, installed in tests/interop/node_modules
# by scripts/install-npm.sh), and `screen convert` of every fixture must read in
# DuckDB like the original, and screening counts and thresholds must equal DuckDB SQL
# over the same files (check-screening.mjs). Skipped, with a message, only when node is absent.
add_executable(interop_write interop_write.cpp)
target_link_libraries(interop_write PRIVATE mountscreen_io mountscreen_options)

find_program(MOUNTSCREEN_NODE node)
set(INTEROP_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(INTEROP_OUT ${CMAKE_CURRENT_BINARY_DIR}/out)
if(NOT MOUNTSCREEN_NODE)
  add_test(NAME interop.node_missing
    COMMAND ${CMAKE_COMMAND} -E echo "SKIP: node is not installed; the DuckDB/hyparquet interop tests need it (scripts/install-deps.sh installs it)")
  set_tests_properties(interop.node_missing PROPERTIES LABELS interop SKIP_REGULAR_EXPRESSION "SKIP:")
  return()
endif()

add_test(NAME interop.node_modules
  COMMAND sh -c
    "test -d '${INTEROP_DIR}/node_modules/@duckdb/node-api' && test -d '${INTEROP_DIR}/node_modules/hyparquet' || { echo 'tests/interop/node_modules is missing: run scripts/install-npm.sh'; exit 1; }")
add_test(NAME interop.write_cases
  COMMAND sh -c "rm -rf '${INTEROP_OUT}/written' && '$<TARGET_FILE:interop_write>' '${INTEROP_OUT}/written'")
add_test(NAME interop.written_files_read_in_duckdb_and_hyparquet
  COMMAND ${MOUNTSCREEN_NODE} ${INTEROP_DIR}/check-written.mjs ${INTEROP_OUT}/written)
file(GLOB INTEROP_FIXTURES ${PROJECT_SOURCE_DIR}/tests/data/parquet/*.parquet)
add_test(NAME interop.converted_fixtures_read_like_the_originals
  COMMAND ${MOUNTSCREEN_NODE} ${INTEROP_DIR}/check-converted.mjs $<TARGET_FILE:screen> ${INTEROP_OUT}/converted ${INTEROP_FIXTURES})
# The hand-made fixtures (reader_conformance_test.cpp builds them): what inspect says
# of layouts our writer does not produce, against DuckDB.
set(INTEROP_HAND_MADE bool_rle v2_empty_values column_chunk_kv)
list(TRANSFORM INTEROP_HAND_MADE PREPEND ${PROJECT_SOURCE_DIR}/tests/data/parquet/)
list(TRANSFORM INTEROP_HAND_MADE APPEND .parquet)
add_test(NAME interop.hand_made_files_inspect_like_duckdb
  COMMAND ${MOUNTSCREEN_NODE} ${INTEROP_DIR}/check-inspected.mjs $<TARGET_FILE:screen> ${INTEROP_HAND_MADE})
add_test(NAME interop.screening_matches_duckdb_sql
  COMMAND ${MOUNTSCREEN_NODE} ${INTEROP_DIR}/check-screening.mjs $<TARGET_FILE:screen> ${INTEROP_OUT}/screening
    ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/data/parquet/mc_like_small.parquet)
add_test(NAME interop.generated_files_read_in_duckdb_and_hyparquet
  COMMAND ${MOUNTSCREEN_NODE} ${INTEROP_DIR}/check-generated.mjs $<TARGET_FILE:screen> ${INTEROP_OUT}/generated ${PROJECT_SOURCE_DIR})
set_tests_properties(interop.node_modules PROPERTIES LABELS interop FIXTURES_SETUP interop_npm)
set_tests_properties(interop.write_cases PROPERTIES LABELS interop FIXTURES_SETUP interop_written FIXTURES_REQUIRED interop_npm)
set_tests_properties(interop.written_files_read_in_duckdb_and_hyparquet PROPERTIES LABELS interop
  FIXTURES_REQUIRED "interop_npm;interop_written" TIMEOUT 300)
set_tests_properties(interop.converted_fixtures_read_like_the_originals PROPERTIES LABELS interop
  FIXTURES_REQUIRED interop_npm TIMEOUT 600)
set_tests_properties(interop.hand_made_files_inspect_like_duckdb PROPERTIES LABELS interop
  FIXTURES_REQUIRED interop_npm TIMEOUT 120)
set_tests_properties(interop.generated_files_read_in_duckdb_and_hyparquet PROPERTIES LABELS interop
  FIXTURES_REQUIRED interop_npm TIMEOUT 300)
set_tests_properties(interop.screening_matches_duckdb_sql PROPERTIES LABELS interop
  FIXTURES_REQUIRED interop_npm TIMEOUT 600)
