# Benchmarks (Google Benchmark); bench/parquet_vs_duckdb.sh compares them with DuckDB.
add_executable(parquet_bench parquet_bench.cpp)
target_link_libraries(parquet_bench PRIVATE mountscreen_io benchmark::benchmark mountscreen_options)

# Physics core (docs/benchmarks.md): Google Benchmark per stage, a batch driver for
# comparing against the NumPy peer (bench/peer/), and the comparison script.
add_library(mountscreen_bench_common INTERFACE)
target_include_directories(mountscreen_bench_common INTERFACE ${PROJECT_SOURCE_DIR})

add_executable(physics_bench physics_bench.cpp)
target_link_libraries(physics_bench PRIVATE
  mountscreen_analysis mountscreen_bench_common benchmark::benchmark mountscreen_options)

add_executable(analyze_batch analyze_batch.cpp)
target_link_libraries(analyze_batch PRIVATE
  mountscreen_analysis mountscreen_bench_common mountscreen_fmt mountscreen_options)
target_compile_definitions(physics_bench PRIVATE MOUNTSCREEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Screening (docs/benchmarks.md): the compiled rule program alone on in-memory
# columns; bench/screen_vs_duckdb.sh times the whole `screen` beside DuckDB.
add_executable(evaluator_bench evaluator_bench.cpp)
target_link_libraries(evaluator_bench PRIVATE
  mountscreen_expr mountscreen_screen mountscreen_grammar mountscreen_bench_common benchmark::benchmark mountscreen_options)

# The in-process side of bench/screen_vs_duckdb.mjs: `screen RULES DATA` as a call in a
# process that stays up, as DuckDB's queries run in its instance. Linked as `screen`
# is (static), so the two differ only in process start.
add_executable(screen_server screen_server.cpp)
target_link_libraries(screen_server PRIVATE
  mountscreen_report mountscreen_bench_common mountscreen_options)
if(MOUNTSCREEN_STATIC_PROGRAM)
  target_link_options(screen_server PRIVATE -static)
endif()

# Requirement discovery (docs/discovery.md): bench/discover_vs_numpy.sh times `screen
# rank` and `screen suggest` beside a NumPy brute-force scan of the same pairs, whose
# input discover_dump writes.
add_executable(discover_dump discover_dump.cpp)
target_link_libraries(discover_dump PRIVATE mountscreen_discover mountscreen_options)

# The discovery kernels alone on in-memory columns (bench/discover_bench.cpp).
add_executable(discover_bench discover_bench.cpp)
target_link_libraries(discover_bench PRIVATE mountscreen_discover benchmark::benchmark mountscreen_options)
