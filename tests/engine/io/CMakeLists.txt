# Dataset I/O tests, mirroring engine/io/.
set(IO_TEST_LIBS mountscreen_io nlohmann_json::nlohmann_json)
mountscreen_add_test(table_test SOURCES table_test.cpp LIBS ${IO_TEST_LIBS})
mountscreen_add_test(summary_test SOURCES summary_test.cpp LIBS ${IO_TEST_LIBS})
mountscreen_add_test(atomic_file_test SOURCES atomic_file_test.cpp LIBS ${IO_TEST_LIBS} mountscreen_test_support)
mountscreen_add_test(thrift_test SOURCES parquet/thrift_test.cpp LIBS ${IO_TEST_LIBS})
mountscreen_add_test(metadata_test SOURCES parquet/metadata_test.cpp LIBS ${IO_TEST_LIBS})
mountscreen_add_test(footer_test SOURCES parquet/footer_test.cpp LIBS ${IO_TEST_LIBS})
mountscreen_add_test(codec_test SOURCES parquet/codec_test.cpp LIBS ${IO_TEST_LIBS})
mountscreen_add_test(encoding_test SOURCES parquet/encoding_test.cpp LIBS ${IO_TEST_LIBS})
mountscreen_add_test(reader_test SOURCES parquet/reader_test.cpp LIBS ${IO_TEST_LIBS})
mountscreen_add_test(reader_bad_input_test SOURCES parquet/reader_bad_input_test.cpp
  LIBS ${IO_TEST_LIBS} mountscreen_test_support RUNS_SCREEN)
mountscreen_add_test(reader_conformance_test SOURCES parquet/reader_conformance_test.cpp
  LIBS ${IO_TEST_LIBS})
mountscreen_add_test(writer_test SOURCES parquet/writer_test.cpp LIBS ${IO_TEST_LIBS})
mountscreen_add_test(csv_reader_test SOURCES csv/csv_reader_test.cpp LIBS ${IO_TEST_LIBS})
# (The bad-input cases also run `screen inspect` on each file: exit code 2, error text.)
mountscreen_add_test(column_statistics_test SOURCES parquet/column_statistics_test.cpp LIBS ${IO_TEST_LIBS})
