// In-memory columnar tables: the form every dataset (Parquet or CSV) takes once read,
// and the form the writer takes. Knows nothing of rules or physics.
//
// A `Table` is a list of `Column`s of equal length. Each column has a descriptor
// (name, value type, nullability, and the Parquet annotations it came with, so that
// `screen convert` keeps them) and one typed value vector:
//
//   value type  storage               a NULL row holds
//   boolean     std::vector<uint8_t>  0          (0 = false, 1 = true)
//   int32       std::vector<int32_t>  0
//   int64       std::vector<int64_t>  0
//   float32     std::vector<float>    NaN
//   float64     std::vector<double>   NaN
//   string      StringVector          ""         (UTF-8 bytes, not validated)
//
// Validity is one byte per row (1 = present, 0 = NULL), empty when the column has no
// NULL. A byte rather than a bit per row: the evaluator reads it branch-free next to
// the values, and at 8 bytes per double the mask is 1/8 of the data anyway. A NULL
// double therefore reads as NaN *and* validity 0, so code that ignores validity still
// never sees a made-up number, and code that cares can tell NULL from a stored NaN.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace mountscreen::io {

// Parquet's physical types (numbering as in parquet.thrift `Type`).
enum class PhysicalType : int {
  boolean = 0,
  int32 = 1,
  int64 = 2,
  int96 = 3,
  float32 = 4,
  float64 = 5,
  byte_array = 6,
  fixed_len_byte_array = 7,
};

// The type of the values once read: what a Column stores.
enum class ValueType { boolean, int32, int64, float32, float64, string, unsupported };

// Parquet's ConvertedType (numbering as in parquet.thrift); `none` when absent.
enum class ConvertedType : int {
  none = -1,
  utf8 = 0,
  map = 1,
  map_key_value = 2,
  list = 3,
  enum_ = 4,
  decimal = 5,
  date = 6,
  time_millis = 7,
  time_micros = 8,
  timestamp_millis = 9,
  timestamp_micros = 10,
  uint_8 = 11,
  uint_16 = 12,
  uint_32 = 13,
  uint_64 = 14,
  int_8 = 15,
  int_16 = 16,
  int_32 = 17,
  int_64 = 18,
  json = 19,
  bson = 20,
  interval = 21,
};

// The LogicalType union, reduced to what a flat reader needs to name it.
struct LogicalType {
  enum class Kind {
    none,
    string,
    map,
    list,
    enum_,
    decimal,
    date,
    time,
    timestamp,
    integer,
    unknown,
    json,
    bson,
    uuid,
    float16,
    variant,
    geometry,
    geography,
    other
  };
  Kind kind = Kind::none;
  int bit_width = 0;      // integer only: 8, 16, 32 or 64
  bool is_signed = true;  // integer only
  friend bool operator==(const LogicalType&, const LogicalType&) = default;
};

struct ColumnDescriptor {
  std::string name;
  PhysicalType physical = PhysicalType::float64;
  ValueType value_type = ValueType::float64;
  ConvertedType converted = ConvertedType::none;
  LogicalType logical;
  bool nullable = false;         // OPTIONAL in Parquet
  int type_length = 0;           // FIXED_LEN_BYTE_ARRAY only
  int scale = 0, precision = 0;  // DECIMAL only
  // The Parquet LogicalType exactly as read (Thrift compact bytes), so that a
  // conversion writes back what it read (TIMESTAMP units, DECIMAL, …); empty when
  // absent or when the column was not read from Parquet.
  std::string parquet_logical_bytes;
  // Why the column cannot be read, when value_type is unsupported (e.g. "nested").
  std::string unsupported_reason;
  friend bool operator==(const ColumnDescriptor&, const ColumnDescriptor&) = default;
};

// The descriptor of a plain column of `type`, as the writer will annotate it
// (strings get UTF8/STRING).
ColumnDescriptor make_descriptor(std::string name, ValueType type, bool nullable);

std::string_view to_string(PhysicalType t);
std::string_view to_string(ValueType t);
std::string_view to_string(ConvertedType t);  // "" for none
std::string to_string(const LogicalType& t);  // "" for none; "INTEGER(16,signed)"

// The summary's canonical type name: DOUBLE, FLOAT, INT32, INT64, INT8 … UINT64,
// BOOLEAN, VARCHAR, or PHYSICAL(ANNOTATION) for anything else.
std::string canonical_type_name(const ColumnDescriptor& d);

// Strings of a column, stored as one byte buffer and n+1 offsets (offsets[0] = 0).
class StringVector {
 public:
  StringVector() : offsets_{0} {}
  void reserve(std::size_t n, std::size_t bytes) {
    offsets_.reserve(n + 1);
    data_.reserve(bytes);
  }
  void push_back(std::string_view s) {
    data_.append(s.data(), s.size());
    offsets_.push_back(data_.size());
  }
  [[nodiscard]] std::size_t size() const { return offsets_.size() - 1; }
  [[nodiscard]] std::string_view operator[](std::size_t i) const {
    return std::string_view(data_).substr(offsets_[i], offsets_[i + 1] - offsets_[i]);
  }
  [[nodiscard]] std::size_t byte_size() const { return data_.size(); }
  void clear() {
    offsets_.assign(1, 0);
    data_.clear();
  }
  friend bool operator==(const StringVector&, const StringVector&) = default;

 private:
  std::vector<std::uint64_t> offsets_;
  std::string data_;
};

using ColumnValues =
    std::variant<std::vector<std::uint8_t>, std::vector<std::int32_t>, std::vector<std::int64_t>,
                 std::vector<float>, std::vector<double>, StringVector>;

// An empty value vector of the storage `type` uses (unsupported → booleans, unused).
ColumnValues make_values(ValueType type);

struct Column {
  ColumnDescriptor descriptor;
  ColumnValues values;
  // One byte per row, 1 = present; empty means every row is present.
  std::vector<std::uint8_t> validity;

  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] bool is_valid(std::size_t row) const {
    return validity.empty() || validity[row] != 0;
  }
  [[nodiscard]] std::size_t null_count() const;

  template <class T>
  [[nodiscard]] const std::vector<T>& as() const {
    return std::get<std::vector<T>>(values);
  }
  template <class T>
  [[nodiscard]] std::vector<T>& as() {
    return std::get<std::vector<T>>(values);
  }
  [[nodiscard]] const StringVector& strings() const { return std::get<StringVector>(values); }
  [[nodiscard]] StringVector& strings() { return std::get<StringVector>(values); }
};

// A batch of rows: one row group of a Parquet file, or a whole CSV file. Columns
// appear in the order they were asked for.
struct Table {
  std::vector<Column> columns;
  std::size_t num_rows = 0;

  [[nodiscard]] const Column* find(std::string_view name) const;
  [[nodiscard]] std::vector<ColumnDescriptor> schema() const;
};
using ColumnBatch = Table;

// A table of no rows with the columns of `schema`, each with its storage type's values.
Table empty_table(const std::vector<ColumnDescriptor>& schema);

// Appends the rows of `src` to `dst` (same value type): all, or rows [begin, end).
void append_rows(Column& dst, const Column& src);
void append_rows(Column& dst, const Column& src, std::size_t begin, std::size_t end);

// Rows [begin, end) of `t` as a table of their own (copies).
Table slice_rows(const Table& t, std::size_t begin, std::size_t end);

// The positions in `schema` of the columns `names` asks for, in that order; every
// column when `names` is empty. InputError convert-unknown-column (with a "did you
// mean") for a name not in `schema`; `option` and `input` name where the list was
// given and the file it was looked up in, for the message.
std::vector<std::size_t> pick_columns(const std::vector<std::string>& names,
                                      const std::vector<ColumnDescriptor>& schema,
                                      const std::string& input, const std::string& option);

// The columns at `positions` of `t`, in that order (moved out of `t`).
Table project(Table t, const std::vector<std::size_t>& positions);
std::vector<ColumnDescriptor> project(const std::vector<ColumnDescriptor>& schema,
                                      const std::vector<std::size_t>& positions);

}  // namespace mountscreen::io
