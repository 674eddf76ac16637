// The dataset summary (`summary_format: 1`, defined by the Parquet fixtures' README):
// row and row-group counts, schema, per-column counts/min/max/sum/first values and
// the footer's codecs and encodings. `screen inspect` prints it; tests compare it
// with what DuckDB reads from the same file.
//
// Conventions (those of the summary format): integers (any width) are exact decimal
// strings (UINT_* columns are read as unsigned); floats are numbers in shortest
// round-trip form, NaN/±Infinity as "NaN"/"Infinity"/"-Infinity"; float min/max skip
// NaN, float sums add finite values only (Neumaier-compensated, in double).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/io/table.hpp"

namespace mountscreen::io {

namespace parquet {
class ParquetReader;
}

struct ColumnSummary {
  ColumnDescriptor descriptor;
  std::string type;  // canonical type name
  enum class Kind { integer, floating, boolean, string, other } kind = Kind::other;
  // False for a column this reader cannot decode (nested, INT96, …): it is listed,
  // with its layout, but has no counts (`null` in JSON; none in the text view).
  bool read = true;
  std::uint64_t count = 0, null_count = 0, nan_count = 0, true_count = 0;
  // JSON text of min, max, sum (or bytes for strings); "null" when absent.
  std::string min = "null", max = "null", sum = "null";
  std::vector<std::string> first_values;  // JSON text, at most three
  std::vector<std::string> codecs, encodings;
  // The column chunks' own key-value metadata, each distinct pair once, in the order
  // first met (row group by row group); shown by the text view only.
  std::vector<std::pair<std::string, std::optional<std::string>>> key_value_metadata;
};

struct DatasetSummary {
  std::uint64_t num_rows = 0;
  std::vector<std::uint64_t> row_group_rows;
  std::optional<int> format_version;
  std::optional<std::string> created_by;
  std::vector<ColumnSummary> columns;
  std::vector<std::pair<std::string, std::optional<std::string>>> key_value_metadata;
  std::vector<std::string> files;
};

// Reads every row group of `reader` once (all supported columns, one group at a time).
DatasetSummary summarize(const parquet::ParquetReader& reader);
// A table already in memory (e.g. read from CSV): one "row group", no layout.
DatasetSummary summarize(const Table& table);

// `summary_format: 1` JSON, one object.
std::string to_json(const DatasetSummary& s);
// A human-readable view: schema, row groups, layout, per-column summary, metadata.
std::string to_text(const DatasetSummary& s);

// JSON string literal of `s` (UTF-8 passed through, control characters escaped).
std::string json_quote(std::string_view s);
// JSON text of a double: shortest round-trip number, or "NaN"/"Infinity"/"-Infinity".
std::string json_double(double v);

}  // namespace mountscreen::io
