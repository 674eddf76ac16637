# Dataset I/O: tables and column batches (table.*), the Parquet codec (parquet/) and
# the CSV reader (csv/). One library; it knows nothing of rules or physics.
find_package(zstd REQUIRED)
find_package(Snappy REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MOUNTSCREEN_COMPRESS REQUIRED IMPORTED_TARGET liblz4 libbrotlidec)

add_library(mountscreen_io
  table.cpp
  summary.cpp
  atomic_file.cpp
  manifest.cpp
  table_output.cpp
  dataset.cpp
  parquet/thrift.cpp
  parquet/metadata.cpp
  parquet/footer.cpp
  parquet/buffer.cpp
  parquet/codec.cpp
  parquet/column_statistics.cpp
  parquet/encoding.cpp
  parquet/reader.cpp
  parquet/writer.cpp
  csv/csv_reader.cpp
  csv/csv_writer.cpp)
target_include_directories(mountscreen_io PUBLIC ${PROJECT_SOURCE_DIR})
if(MOUNTSCREEN_STATIC_PROGRAM)
  # The static archives of the same Debian packages (libzstd-dev, libsnappy-dev,
  # zlib1g-dev, liblz4-dev, libbrotli-dev ship them beside the shared objects).
  set(MOUNTSCREEN_CODECS zstd::libzstd_static)
  foreach(lib snappy z lz4 brotlidec brotlicommon)
    find_library(MOUNTSCREEN_${lib}_ARCHIVE NAMES lib${lib}.a REQUIRED)
    list(APPEND MOUNTSCREEN_CODECS ${MOUNTSCREEN_${lib}_ARCHIVE})
  endforeach()
elseif(TARGET zstd::libzstd_shared)
  set(MOUNTSCREEN_CODECS zstd::libzstd_shared Snappy::snappy ZLIB::ZLIB PkgConfig::MOUNTSCREEN_COMPRESS)
else()
  set(MOUNTSCREEN_CODECS zstd::libzstd_static Snappy::snappy ZLIB::ZLIB PkgConfig::MOUNTSCREEN_COMPRESS)
endif()
target_link_libraries(mountscreen_io
  PUBLIC mountscreen_diag mountscreen_exec
  PRIVATE mountscreen_fmt nlohmann_json::nlohmann_json ${MOUNTSCREEN_CODECS} Threads::Threads mountscreen_options)
target_compile_definitions(mountscreen_io PRIVATE MOUNTSCREEN_IO_VERSION="${PROJECT_VERSION}")
