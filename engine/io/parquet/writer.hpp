// Streaming Parquet writer for flat tables.
//
// Rows arrive in one of two forms:
//  - `write(Table)`: rows are copied into the pending row group; every
//    `row_group_rows` rows it is encoded and written out, so memory holds at most
//    one row group of values plus its encoded column chunks. Strings are dictionary
//    encoded (RLE_DICTIONARY) when that pays.
//  - `append(EncodedBatch)`: a batch already encoded and compressed by a
//    `BatchEncoder`, on any thread, so that a producer with several threads does the
//    encoding work where the rows are made and the writer only concatenates bytes.
//    Memory: the encoded bytes of one row group. Strings are PLAIN (a dictionary
//    page would be per batch, which a column chunk cannot hold).
// Pages are DATA_PAGE (V1), values PLAIN unless said above, definition levels RLE,
// each page compressed with the chosen codec. Every chunk carries statistics (see
// column_statistics.hpp: a float chunk holding NaN has no min/max), the file the
// metadata `mountscreen.float_statistics` = `nan-free` saying so, and the footer
// declares type-defined column order so that readers may use them.
//
// Output is atomic (engine/io/atomic_file.hpp): bytes go to a temporary file beside the target
// which `close()` renames over the target; if `close()` is never reached (an
// exception, a destructor during unwinding) the temporary file is removed and the
// target is left as it was.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/exec/executor.hpp"
#include "engine/io/parquet/column_statistics.hpp"
#include "engine/io/table.hpp"

namespace mountscreen::io::parquet {

enum class Compression { none, snappy, zstd };

struct WriterOptions {
  Compression compression = Compression::zstd;
  int zstd_level = 3;
  std::size_t row_group_rows = 128 * 1024;
  std::size_t page_bytes = 1 << 20;  // target uncompressed size of one data page
  bool dictionary_strings = true;
  // Encodes and compresses the column chunks of a row group side by side on its
  // threads (null: on the caller's only); chunks are still written in column order, so
  // the file does not depend on it. Not owned: it must outlive the writer.
  exec::Executor* executor = nullptr;
  // Written as given, except kFloatStatisticsKey, which the writer sets itself.
  std::vector<std::pair<std::string, std::string>> key_value_metadata;
};

// One column's part of an EncodedBatch.
struct EncodedColumn {
  std::string pages;                    // data pages, each header + compressed body
  std::int64_t uncompressed_bytes = 0;  // the same pages before compression
  ColumnStatistics statistics;          // of the batch's rows
};

// Rows encoded and compressed by a BatchEncoder, ready for ParquetWriter::append.
// Encoding into the same object again reuses its buffers' capacity.
struct EncodedBatch {
  std::size_t num_rows = 0;
  int codec = 0;  // parquet.thrift CompressionCodec of the pages
  std::vector<EncodedColumn> columns;
};

// Encodes batches of rows for the writer that made it (ParquetWriter::encoder()).
// Holds only its own scratch buffers and compression context: encoders run side by
// side on different threads, each used by one thread at a time.
class BatchEncoder {
 public:
  BatchEncoder(std::vector<ColumnDescriptor> schema, const WriterOptions& options);
  ~BatchEncoder();
  BatchEncoder(BatchEncoder&&) noexcept;
  BatchEncoder& operator=(BatchEncoder&&) = delete;
  BatchEncoder(const BatchEncoder&) = delete;
  BatchEncoder& operator=(const BatchEncoder&) = delete;

  // Encodes the rows of `batch` (columns as the schema, in order and type; throws
  // std::invalid_argument otherwise) into `out`, replacing what it held.
  void encode(const Table& batch, EncodedBatch& out);

 private:
  struct Scratch;
  std::vector<ColumnDescriptor> schema_;
  WriterOptions options_;
  std::unique_ptr<Scratch> scratch_;
};

class ParquetWriter {
 public:
  // Creates the temporary file. Every column of `schema` must have a supported value
  // type; `descriptor.physical`/annotations are written as given.
  ParquetWriter(std::string path, std::vector<ColumnDescriptor> schema, WriterOptions options = {});
  ~ParquetWriter();
  ParquetWriter(const ParquetWriter&) = delete;
  ParquetWriter& operator=(const ParquetWriter&) = delete;

  // Appends the rows of `batch`, whose columns match the schema in order and type.
  void write(const Table& batch);
  // An encoder of batches for `append` (same schema, codec and page size).
  [[nodiscard]] BatchEncoder encoder() const;
  // Appends a batch from `encoder()` (its bytes are copied; `batch` can be reused at
  // once). A row group holds whole batches: it is ended before a batch that would
  // take it past `row_group_rows` rows, so batches whose sizes add up to
  // `row_group_rows` give row groups of exactly that size. Rows pending from
  // `write` end their row group first.
  void append(const EncodedBatch& batch);
  // The same without copying: the writer keeps `batch`'s buffers until its row group
  // is written (gathered with one writev per column chunk) and `batch` receives the
  // buffers of an earlier, written batch (or none), whose capacity an encoder reuses.
  void append_and_recycle(EncodedBatch& batch);
  void add_metadata(std::string key, std::string value);
  // Ends the current row group early (no-op when it is empty), e.g. to keep the row
  // groups of a file being converted.
  void end_row_group();
  // Flushes the last row group, writes the footer and renames the file into place.
  void close();

  [[nodiscard]] std::uint64_t rows_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convenience: writes `table` to `path` in one go.
void write_parquet(const std::string& path, const Table& table, WriterOptions options = {});

}  // namespace mountscreen::io::parquet
