#include "engine/io/dataset.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

#include "engine/io/csv/csv_reader.hpp"
#include "engine/io/parquet/column_statistics.hpp"
#include "engine/io/parquet/reader.hpp"

namespace mountscreen::io {

namespace {

bool numeric(ValueType t) {
  return t == ValueType::float64 || t == ValueType::float32 || t == ValueType::int32 ||
         t == ValueType::int64 || t == ValueType::boolean;
}

// A column chunk's min or max as a double, when the statistics hold one.
std::optional<double> stat_as_double(const parquet::StatValue& v) {
  if (const auto* x = std::get_if<double>(&v)) return *x;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  if (const auto* t = std::get_if<bool>(&v)) return *t ? 1.0 : 0.0;
  return std::nullopt;
}

}  // namespace

struct Dataset::Impl {
  std::string path;
  std::optional<parquet::ParquetReader> parquet;
  std::optional<Table> csv;
  bool float_statistics_nan_free = false;
  std::size_t first_batch = 0;             // restrict_batches
  std::optional<std::size_t> batch_count;  // none: every batch
  std::int64_t rows = 0;                   // in those batches
  // from_columns: the borrowed columns, their common length and the batch size.
  std::optional<std::vector<BorrowedColumn>> borrowed;
  std::size_t borrowed_rows = 0;
  std::size_t borrowed_batch = 1;
};

Dataset::Dataset(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Dataset::Dataset(Dataset&&) noexcept = default;
Dataset& Dataset::operator=(Dataset&&) noexcept = default;
Dataset::~Dataset() = default;

Dataset Dataset::open(const std::string& path, exec::Executor* executor, Diagnostics* warnings,
                      std::optional<std::pair<std::size_t, std::size_t>> parts) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  if (csv::looks_like_csv(path)) {
    csv::CsvOptions csv_options;
    csv_options.warnings = warnings;
    impl->csv = csv::read_csv(path, csv_options);
  } else {
    // The projected columns of a row group are decoded side by side on the executor's
    // threads; the values do not depend on their count.
    parquet::ReaderOptions options;
    options.executor = executor;
    options.parts = parts;
    impl->parquet = parquet::ParquetReader::open(path, options);
    impl->rows = impl->parquet->num_rows();
    for (const auto& e : impl->parquet->key_value_metadata()) {
      if (e.key == parquet::kFloatStatisticsKey && e.value == parquet::kFloatStatisticsNanFree) {
        impl->float_statistics_nan_free = true;
      }
    }
  }
  return Dataset(std::move(impl));
}

Dataset Dataset::from_columns(std::string name, std::vector<BorrowedColumn> columns,
                              std::size_t rows, std::size_t batch_rows) {
  auto impl = std::make_unique<Impl>();
  impl->path = std::move(name);
  impl->borrowed = std::move(columns);
  impl->borrowed_rows = rows;
  impl->borrowed_batch = std::max<std::size_t>(1, batch_rows);
  return Dataset(std::move(impl));
}

const std::string& Dataset::path() const { return impl_->path; }

std::vector<ColumnInfo> Dataset::columns() const {
  std::vector<ColumnInfo> out;
  if (impl_->parquet) {
    for (const auto& d : impl_->parquet->schema()) out.push_back({d.name, numeric(d.value_type)});
  } else if (impl_->borrowed) {
    for (const auto& c : *impl_->borrowed) out.push_back({c.name, c.values != nullptr});
  } else {
    for (const auto& c : impl_->csv->columns)
      out.push_back({c.descriptor.name, numeric(c.descriptor.value_type)});
  }
  return out;
}

bool Dataset::has_column(const std::string& name) const {
  for (const auto& c : columns()) {
    if (c.name == name) return true;
  }
  return false;
}

std::int64_t Dataset::num_rows() const {
  if (impl_->borrowed) return static_cast<std::int64_t>(impl_->borrowed_rows);
  return impl_->parquet ? impl_->rows : static_cast<std::int64_t>(impl_->csv->num_rows);
}

std::size_t Dataset::num_batches() const {
  if (impl_->batch_count) return *impl_->batch_count;
  if (impl_->borrowed) {  // one (empty) batch for no rows, as a CSV file without rows
    return std::max<std::size_t>(
        1, (impl_->borrowed_rows + impl_->borrowed_batch - 1) / impl_->borrowed_batch);
  }
  return impl_->parquet ? impl_->parquet->num_row_groups() : 1;
}

void Dataset::restrict_batches(std::size_t first, std::size_t count) {
  const std::size_t all = impl_->parquet ? impl_->parquet->num_row_groups() : 1;
  if (first > all || count > all - first)
    throw std::out_of_range("Dataset::restrict_batches: past the file");
  if (!impl_->parquet && (first != 0 || count != 1)) {
    throw std::logic_error("Dataset::restrict_batches: a CSV file is one batch");
  }
  impl_->first_batch = first;
  impl_->batch_count = count;
  impl_->rows = 0;
  if (impl_->parquet) {
    for (std::size_t b = first; b < first + count; ++b)
      impl_->rows += impl_->parquet->row_group_rows(b);
  }
}

std::vector<std::pair<std::string, std::string>> Dataset::metadata() const {
  std::vector<std::pair<std::string, std::string>> out;
  if (impl_->parquet) {
    for (const auto& e : impl_->parquet->key_value_metadata())
      out.emplace_back(e.key, e.value.value_or(""));
  }
  return out;
}

std::size_t Dataset::batch_rows(std::size_t b) const {
  if (impl_->borrowed) {
    const std::size_t begin = b * impl_->borrowed_batch;
    return begin >= impl_->borrowed_rows
               ? 0
               : std::min(impl_->borrowed_batch, impl_->borrowed_rows - begin);
  }
  return impl_->parquet
             ? static_cast<std::size_t>(impl_->parquet->row_group_rows(impl_->first_batch + b))
             : impl_->csv->num_rows;
}

namespace {

// Points entry k of `view` at column `c` (nullptr: not read), converting a column
// that is not DOUBLE.
void point_at(BatchView& view, std::size_t k, const Column* c) {
  const std::size_t rows = view.rows;
  if (c == nullptr) {
    view.values[k] = nullptr;
    view.validity[k] = nullptr;
    return;
  }
  view.validity[k] = c->validity.empty() ? nullptr : c->validity.data();
  const auto* d = std::get_if<std::vector<double>>(&c->values);
  if (d != nullptr && c->validity.empty()) {  // read in place
    view.values[k] = d->data();
    return;
  }
  // Converted (or, for DOUBLE with NULLs, copied), NaN in every NULL row whatever the
  // source stored there.
  std::vector<double>& out = view.converted[k];
  out.resize(rows);
  std::visit(
      [&](const auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, StringVector>) {
          std::fill(out.begin(), out.end(), std::numeric_limits<double>::quiet_NaN());
        } else {
          for (std::size_t i = 0; i < rows; ++i) out[i] = static_cast<double>(v[i]);
        }
      },
      c->values);
  if (!c->validity.empty()) {
    for (std::size_t i = 0; i < rows; ++i) {
      if (c->validity[i] == 0) out[i] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  view.values[k] = out.data();
}

}  // namespace

std::vector<std::size_t> Dataset::resolve(const std::vector<std::string>& names) const {
  if (impl_->parquet) return impl_->parquet->resolve(names);
  std::vector<std::size_t> out;
  if (impl_->borrowed) {
    const std::vector<BorrowedColumn>& cols = *impl_->borrowed;
    for (const std::string& n : names) {
      const auto it = std::find_if(cols.begin(), cols.end(),
                                   [&](const BorrowedColumn& c) { return c.name == n; });
      if (it == cols.end())
        throw std::logic_error(fmt::format("column '{}' not in the dataset", n));
      out.push_back(static_cast<std::size_t>(it - cols.begin()));
    }
    return out;
  }
  const Table& t = *impl_->csv;
  for (const std::string& n : names) {
    const Column* c = t.find(n);
    if (c == nullptr) throw std::logic_error(fmt::format("column '{}' not in the CSV", n));
    out.push_back(static_cast<std::size_t>(c - t.columns.data()));
  }
  return out;
}

void Dataset::reserve_readers(std::size_t n) const {
  if (impl_->parquet) impl_->parquet->reserve_workers(n);
}

void Dataset::begin_view(std::size_t b, std::size_t columns, BatchView& view) const {
  view.rows = batch_rows(b);
  view.values.assign(columns, nullptr);
  view.validity.assign(columns, nullptr);
  view.storage.resize(columns);
  view.doubles.resize(columns);
  view.converted.resize(columns);
}

void Dataset::read_column(std::size_t b, std::size_t column, std::size_t k, BatchView& view,
                          std::size_t worker) const {
  if (impl_->parquet) {
    if (impl_->parquet->schema()[column].value_type == ValueType::float64) {
      // Straight into the view's buffer, NaN already in NULL rows.
      parquet::DoubleChunk& chunk = view.doubles[k];
      impl_->parquet->read_double_chunk(impl_->first_batch + b, column, chunk, worker);
      view.values[k] = chunk.values();
      view.validity[k] = chunk.validity().empty() ? nullptr : chunk.validity().data();
      return;
    }
    impl_->parquet->read_chunk(impl_->first_batch + b, column, view.storage[k], worker);
    point_at(view, k, &view.storage[k]);
  } else if (impl_->borrowed) {
    // In place: the batch's rows of the caller's column.
    const BorrowedColumn& c = (*impl_->borrowed)[column];
    const std::size_t begin = b * impl_->borrowed_batch;
    view.validity[k] = c.validity != nullptr ? c.validity + begin : nullptr;
    if (c.values != nullptr) {
      view.values[k] = c.values + begin;
    } else {  // not numeric: NaN, as a string column of a file
      view.converted[k].assign(view.rows, std::numeric_limits<double>::quiet_NaN());
      view.values[k] = view.converted[k].data();
    }
  } else {
    point_at(view, k, &impl_->csv->columns[column]);
  }
}

std::vector<std::optional<ChunkRange>> Dataset::column_ranges(
    std::size_t b, const std::vector<std::string>& names) const {
  std::vector<std::optional<ChunkRange>> out(names.size());
  if (!impl_->parquet) return out;
  const parquet::ParquetReader& r = *impl_->parquet;
  for (std::size_t c = 0; c < names.size(); ++c) {
    const auto col = r.column_index(names[c]);
    if (!col) continue;
    const ColumnDescriptor& d = r.schema()[*col];
    const parquet::ChunkStatistics& st = r.chunk(impl_->first_batch + b, *col).statistics;
    if (!st.null_count || *st.null_count != 0) continue;
    const bool floating = d.value_type == ValueType::float64 || d.value_type == ValueType::float32;
    if (floating && !impl_->float_statistics_nan_free) continue;
    // Unsigned 64-bit statistics are stored bits in unsigned order: not used.
    const bool unsigned64 =
        d.physical == PhysicalType::int64 &&
        (d.converted == ConvertedType::uint_64 ||
         (d.logical.kind == LogicalType::Kind::integer && !d.logical.is_signed));
    if (unsigned64) continue;
    const auto lo = stat_as_double(st.min), hi = stat_as_double(st.max);
    if (!lo || !hi || std::isnan(*lo) || std::isnan(*hi) || *lo > *hi) continue;
    out[c] = ChunkRange{*lo, *hi};
  }
  return out;
}

std::optional<std::pair<double, double>> Dataset::value_bounds(const std::string& name) const {
  if (!impl_->parquet) return std::nullopt;
  const parquet::ParquetReader& r = *impl_->parquet;
  const auto col = r.column_index(name);
  if (!col || r.num_row_groups() == 0) return std::nullopt;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t b = 0; b < r.num_row_groups(); ++b) {
    const parquet::ChunkStatistics& st = r.chunk(b, *col).statistics;
    const auto mn = stat_as_double(st.min), mx = stat_as_double(st.max);
    if (!mn || !mx || std::isnan(*mn) || std::isnan(*mx)) return std::nullopt;
    lo = std::min(lo, *mn);
    hi = std::max(hi, *mx);
  }
  if (!(lo <= hi)) return std::nullopt;
  return std::pair{lo, hi};
}

DoubleBatch Dataset::read(std::size_t b, const std::vector<std::string>& names) const {
  // One batch kept by the caller (--explain, the report, tune): its Parquet chunks
  // decoded side by side on the reader's threads, then copied out.
  BatchView v;
  begin_view(b, names.size(), v);
  const std::vector<std::size_t> idx = resolve(names);
  if (impl_->parquet) {
    std::vector<Table> tables(1);
    impl_->parquet->read_row_groups(impl_->first_batch + b, 1, idx, tables);
    for (std::size_t k = 0; k < names.size(); ++k) {
      v.storage[k] = std::move(tables[0].columns[k]);
      point_at(v, k, &v.storage[k]);
    }
  } else {
    for (std::size_t k = 0; k < names.size(); ++k) read_column(b, idx[k], k, v, 0);
  }
  DoubleBatch out;
  out.rows = v.rows;
  for (std::size_t k = 0; k < names.size(); ++k) {
    out.values.emplace_back(v.values[k], v.values[k] + v.rows);
    out.validity.push_back(v.validity[k] != nullptr
                               ? std::vector<std::uint8_t>(v.validity[k], v.validity[k] + v.rows)
                               : std::vector<std::uint8_t>{});
  }
  return out;
}

}  // namespace mountscreen::io
