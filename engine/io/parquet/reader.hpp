// Streaming, column-projected Parquet reader for flat schemas.
//
// Opening reads only the footer(s). `read_row_group(g, columns)` then reads the bytes
// of just those column chunks of row group `g` (one pread per chunk), decodes them
// and returns a Table of `row_group_rows(g)` rows. Nothing else is kept between calls,
// so memory is bounded by one row group of the projected columns, plus the footer:
//   peak ≈ Σ(projected chunk compressed size) + largest page + decoded values.
// Every size read from the file is checked against the file before it sizes an
// allocation; a decoded column chunk larger than `ReaderOptions::max_chunk_bytes`
// is refused (parquet-too-large) rather than allocated.
//
// A dataset is either one file or a directory of part files ("*.parquet", read in
// byte-wise name order) with one schema; their row groups are numbered in order, as
// one table. A directory with a manifest (engine/io/manifest.hpp) is read in the
// manifest's order, and must hold exactly the parts it lists, each of the listed size
// and rows (InputError dataset-part-missing, -truncated, -changed, -unlisted).
//
// Errors in the input are InputError with a `parquet-…` code, the file name and the
// byte offset of the offending structure. The footer's column chunk entries are parsed
// on first use (footer.hpp): opening checks their structure and that each has its
// metadata, and an entry that is well-formed but wrong (a field of the wrong type) is
// reported by the first call that needs it (read_*, chunk), with the same error. The reader is not
// thread-safe; use one per thread (a reader is cheap to copy: parts share their open file).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "engine/exec/executor.hpp"
#include "engine/io/parquet/buffer.hpp"
#include "engine/io/table.hpp"

namespace mountscreen::io::parquet {

struct FileMetaData;

struct ReaderOptions {
  // Upper limit on the decoded size of one column chunk (values + validity), bytes.
  std::uint64_t max_chunk_bytes = std::uint64_t{4} << 30;
  // Decodes the column chunks of read_row_groups side by side on its threads; null:
  // only on the caller's. Not owned: it must outlive the reader.
  exec::Executor* executor = nullptr;
  // For a directory with a manifest: open only its parts [first, second) (0-based, in
  // the manifest's order), e.g. one rank's share. The whole directory is still
  // checked against the manifest (every listed part present and of its size; only
  // the opened parts' footers are read). Ignored for a file or a directory without
  // a manifest.
  std::optional<std::pair<std::size_t, std::size_t>> parts = std::nullopt;
};

// One statistic value: bool, int64 (INT32/INT64; UINT_* as stored bits), double
// (FLOAT/DOUBLE) or bytes (strings).
using StatValue = std::variant<std::monostate, bool, std::int64_t, double, std::string>;

struct ChunkStatistics {
  std::optional<std::int64_t> null_count;
  StatValue min, max;  // monostate when the writer stored none (or they can't be trusted)
};

// One key-value metadata pair; a key without a value has none (not an empty one).
struct KeyValueEntry {
  std::string key;
  std::optional<std::string> value;
};

// What the footer says about one column chunk.
struct ChunkInfo {
  std::string codec;                   // "ZSTD", …
  std::vector<std::string> encodings;  // as listed in the footer
  std::int64_t num_values = 0;
  std::int64_t compressed_bytes = 0;
  std::int64_t uncompressed_bytes = 0;
  ChunkStatistics statistics;
  std::vector<KeyValueEntry> key_value_metadata;  // the chunk's own (ColumnMetaData field 8)
};

// A DOUBLE column chunk as a scan reads it: `size()` values (NaN in NULL rows) and
// their validity (empty: no NULL). Reused from chunk to chunk: its storage is only
// allocated when a chunk is larger than any before, and never zeroed. The pointers
// stay valid until it is read into again.
class DoubleChunk {
 public:
  [[nodiscard]] const double* values() const { return buffer_.data(); }
  [[nodiscard]] const std::vector<std::uint8_t>& validity() const { return validity_; }
  [[nodiscard]] std::size_t size() const { return rows_; }

 private:
  friend class ParquetReader;
  // Room for `rows` values.
  double* allocate(std::size_t rows);
  detail::OverwrittenBuffer<double> buffer_;
  std::size_t rows_ = 0;  // values
  std::vector<std::uint8_t> validity_;
};

class ParquetReader {
 public:
  // Opens a file or a directory of part files; throws InputError on bad input.
  static ParquetReader open(const std::string& path, ReaderOptions options = {});

  ParquetReader(ParquetReader&&) noexcept;
  ParquetReader& operator=(ParquetReader&&) noexcept;
  ~ParquetReader();

  // Leaf columns in file order; nested or unsupported ones have value_type unsupported.
  [[nodiscard]] const std::vector<ColumnDescriptor>& schema() const;
  [[nodiscard]] std::optional<std::size_t> column_index(std::string_view name) const;
  [[nodiscard]] const std::vector<KeyValueEntry>& key_value_metadata() const;
  [[nodiscard]] std::int64_t num_rows() const;
  [[nodiscard]] std::size_t num_row_groups() const;
  [[nodiscard]] std::int64_t row_group_rows(std::size_t group) const;
  [[nodiscard]] const ChunkInfo& chunk(std::size_t group, std::size_t column) const;
  [[nodiscard]] int format_version() const;
  [[nodiscard]] const std::optional<std::string>& created_by() const;
  [[nodiscard]] const std::vector<std::string>& files() const;

  // Reads the listed columns (schema indices) of one row group, in the order given.
  // Throws InputError (parquet-unsupported-column) if one of them is unsupported.
  [[nodiscard]] Table read_row_group(std::size_t group, std::span<const std::size_t> columns) const;
  // The same into `out`, reusing its columns' storage (no fresh allocation, hence no
  // page faults, when the row groups are of similar size): the streaming loop's form.
  void read_row_group(std::size_t group, std::span<const std::size_t> columns, Table& out) const;
  // Row groups [first, first + count) at once into out[0..count), reusing their
  // storage; with ReaderOptions::executor the (row group, column) chunks are
  // decoded side by side, so even a few columns keep every thread busy. Memory: the
  // `count` row groups.
  void read_row_groups(std::size_t first, std::size_t count, std::span<const std::size_t> columns,
                       std::vector<Table>& out) const;
  // The same with a column list of its own for each row group (columns[k] for group
  // first + k), so that a scan can leave out chunks that statistics made unnecessary.
  void read_row_groups(std::size_t first, std::span<const std::vector<std::size_t>> columns,
                       std::vector<Table>& out) const;
  // One column chunk (row group `group`, schema column `column`) into `out`, reusing its
  // storage, with the scratch buffers of `worker`: for a scan that schedules chunks on
  // threads of its own. Calls with distinct workers may run concurrently, once
  // reserve_workers(n) has made workers [0, n) (not concurrently with anything else).
  // Throws as read_row_group.
  void reserve_workers(std::size_t n) const;
  void read_chunk(std::size_t group, std::size_t column, Column& out, std::size_t worker) const;
  // The same for a DOUBLE column (std::logic_error for another type), into a DoubleChunk.
  void read_double_chunk(std::size_t group, std::size_t column, DoubleChunk& out,
                         std::size_t worker) const;
  // Every supported column.
  [[nodiscard]] Table read_row_group(std::size_t group) const;
  // Indices of the named columns; InputError `parquet-unknown-column` (with a
  // "did you mean") for a name not in the schema.
  [[nodiscard]] std::vector<std::size_t> resolve(std::span<const std::string> names) const;

 private:
  friend Table read_parquet_bytes(std::span<const std::uint8_t>, const std::string&, ReaderOptions);
  struct Impl;
  explicit ParquetReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Raw bytes of one file; used by the fuzz target and by tests of in-memory data.
// Reads a whole Parquet file image (footer and every row group); InputError on bad input.
Table read_parquet_bytes(std::span<const std::uint8_t> bytes, const std::string& name,
                         ReaderOptions options = {});

}  // namespace mountscreen::io::parquet
