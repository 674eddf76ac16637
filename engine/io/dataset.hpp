// A dataset as the screening engine sees it: a Parquet file (or directory of part
// files), a CSV file or columns in memory (from_columns), read batch by batch (one Parquet row
// group at a time) with only the requested columns, every numeric column as doubles plus validity.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/diag/diagnostic.hpp"
#include "engine/exec/executor.hpp"
#include "engine/io/parquet/reader.hpp"
#include "engine/io/table.hpp"

namespace mountscreen::io {

// A column as the dataset offers it to rules: numeric ones (DOUBLE, FLOAT, integers,
// booleans) are read as doubles; strings are not.
struct ColumnInfo {
  std::string name;
  bool numeric = true;
};

// Bounds every value of a column chunk lies in: lo <= v <= hi, no NULL and no NaN.
struct ChunkRange {
  double lo = 0.0, hi = 0.0;
};

struct DoubleBatch {
  std::size_t rows = 0;
  std::vector<std::vector<double>> values;          // per requested column
  std::vector<std::vector<std::uint8_t>> validity;  // per requested column; empty = all present
};

// One batch as column pointers, for the streaming evaluation: `values[k]` holds `rows`
// doubles of the k-th requested column (NULL rows are NaN), `validity[k]` its mask
// (1 = present) or nullptr when every value is present. The pointers are valid until
// the view is read into again; its storage is reused from call to call, so a scan
// allocates (and page-faults) only for its first batches.
struct BatchView {
  std::size_t rows = 0;
  std::vector<const double*> values;
  std::vector<const std::uint8_t*> validity;

  std::vector<Column> storage;                 // per requested column: its decoded chunk
  std::vector<parquet::DoubleChunk> doubles;   // per requested column: a DOUBLE one's
  std::vector<std::vector<double>> converted;  // non-DOUBLE columns as doubles
};

// A numeric column in the caller's memory, for Dataset::from_columns: the dataset's
// `rows` doubles at `values` (NaN where NULL) and, when not null, one validity byte per
// row at `validity` (1 = present). `values` null: a column that is not numeric
// (strings), known by its name only, as a CSV string column is. Not owned.
struct BorrowedColumn {
  std::string name;
  const double* values = nullptr;
  const std::uint8_t* validity = nullptr;
};

class Dataset {
 public:
  // Rows per batch of a dataset of borrowed columns: as many as the row groups
  // `screen generate` writes, so that the scan spreads over the executor's threads
  // alike and its per-batch work stays in the caches.
  static constexpr std::size_t kBorrowedBatchRows = 32 * 1024;
  // Throws InputError (parquet-*, csv-*) for unreadable input. `executor` (not owned,
  // null: the caller's thread only) decodes read()'s columns side by side; it must
  // outlive the dataset. A CSV file's warnings (Excel error cells read as NULL) go to
  // `warnings` (not owned; null: dropped). `parts`: of a directory with a manifest,
  // only those parts (parquet::ReaderOptions::parts).
  static Dataset open(const std::string& path, exec::Executor* executor = nullptr,
                      Diagnostics* warnings = nullptr,
                      std::optional<std::pair<std::size_t, std::size_t>> parts = std::nullopt);
  // `rows` rows of columns the caller holds in memory (the Python module's NumPy
  // arrays), read in place, without a copy, in batches of `batch_rows` rows. The
  // memory must stay unchanged and alive as long as the dataset. `name` is what
  // path() returns (reports show it). There are no statistics: column_ranges() and
  // value_bounds() know nothing.
  static Dataset from_columns(std::string name, std::vector<BorrowedColumn> columns,
                              std::size_t rows, std::size_t batch_rows = kBorrowedBatchRows);
  Dataset(Dataset&&) noexcept;
  Dataset& operator=(Dataset&&) noexcept;
  ~Dataset();

  [[nodiscard]] const std::string& path() const;
  [[nodiscard]] std::vector<ColumnInfo> columns() const;
  [[nodiscard]] std::int64_t num_rows() const;
  [[nodiscard]] std::size_t num_batches() const;
  // Key-value metadata (Parquet) for provenance; empty for CSV.
  [[nodiscard]] std::vector<std::pair<std::string, std::string>> metadata() const;
  // The named numeric columns of batch `b`, in the order given.
  [[nodiscard]] DoubleBatch read(std::size_t b, const std::vector<std::string>& names) const;
  [[nodiscard]] bool has_column(const std::string& name) const;
  // Rows in batch `b`.
  [[nodiscard]] std::size_t batch_rows(std::size_t b) const;
  // Batches into views one column at a time, for a scan that schedules its own threads
  // and reuses the views' storage from batch to batch: resolve the names once
  // (InputError for an unknown one), reserve_readers(n) once, then for each batch
  // begin_view (every entry unread: null pointers) and read_column per wanted entry. read_column
  // calls with distinct workers (< n) and distinct views may run concurrently; the pointers of
  // entry k stay valid until it is read into again.
  [[nodiscard]] std::vector<std::size_t> resolve(const std::vector<std::string>& names) const;
  void reserve_readers(std::size_t n) const;
  void begin_view(std::size_t b, std::size_t columns, BatchView& view) const;
  void read_column(std::size_t b, std::size_t column, std::size_t k, BatchView& view,
                   std::size_t worker) const;
  // What the file's statistics guarantee about the named columns in batch `b`: a range
  // when the column chunk holds no NULL and no NaN and its min/max are trustworthy
  // (integers and booleans; floating-point columns only in files whose writer states
  // that a chunk with min/max has no NaN: `mountscreen.float_statistics` = `nan-free`).
  [[nodiscard]] std::vector<std::optional<ChunkRange>> column_ranges(
      std::size_t b, const std::vector<std::string>& names) const;
  // The smallest and largest value the statistics of every batch state for a numeric
  // column, whatever wrote them (NaN bounds ignored), or nothing when a batch has
  // none. A hint for sizing (the metric's bins), never for deciding anything.
  [[nodiscard]] std::optional<std::pair<double, double>> value_bounds(
      const std::string& name) const;

  // From now on, the dataset is batches [first, first + count) of the file: one rank's
  // share of a run over several (dist::Reducer). Batch b means file batch first + b,
  // and num_rows() counts the rows of those batches; value_bounds() still covers every
  // batch of the file, so that every rank's metric bins have one scale. Parquet only
  // (a CSV file is one batch); std::out_of_range beyond the file's batches.
  void restrict_batches(std::size_t first, std::size_t count);

 private:
  struct Impl;
  explicit Dataset(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mountscreen::io
