#include "engine/io/table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "engine/diag/diagnostic.hpp"
#include "engine/diag/suggest.hpp"

namespace mountscreen::io {

ColumnDescriptor make_descriptor(std::string name, ValueType type, bool nullable) {
  ColumnDescriptor d;
  d.name = std::move(name);
  d.value_type = type;
  d.nullable = nullable;
  switch (type) {
    case ValueType::boolean:
      d.physical = PhysicalType::boolean;
      break;
    case ValueType::int32:
      d.physical = PhysicalType::int32;
      break;
    case ValueType::int64:
      d.physical = PhysicalType::int64;
      break;
    case ValueType::float32:
      d.physical = PhysicalType::float32;
      break;
    case ValueType::float64:
      d.physical = PhysicalType::float64;
      break;
    case ValueType::string:
      d.physical = PhysicalType::byte_array;
      d.converted = ConvertedType::utf8;
      d.logical.kind = LogicalType::Kind::string;
      break;
    case ValueType::unsupported:
      throw std::invalid_argument("make_descriptor: unsupported value type");
  }
  return d;
}

std::string_view to_string(PhysicalType t) {
  switch (t) {
    case PhysicalType::boolean:
      return "BOOLEAN";
    case PhysicalType::int32:
      return "INT32";
    case PhysicalType::int64:
      return "INT64";
    case PhysicalType::int96:
      return "INT96";
    case PhysicalType::float32:
      return "FLOAT";
    case PhysicalType::float64:
      return "DOUBLE";
    case PhysicalType::byte_array:
      return "BYTE_ARRAY";
    case PhysicalType::fixed_len_byte_array:
      return "FIXED_LEN_BYTE_ARRAY";
  }
  return "UNKNOWN";
}

std::string_view to_string(ValueType t) {
  switch (t) {
    case ValueType::boolean:
      return "boolean";
    case ValueType::int32:
      return "int32";
    case ValueType::int64:
      return "int64";
    case ValueType::float32:
      return "float";
    case ValueType::float64:
      return "double";
    case ValueType::string:
      return "string";
    case ValueType::unsupported:
      return "unsupported";
  }
  return "unsupported";
}

std::string_view to_string(ConvertedType t) {
  static constexpr std::string_view names[] = {"UTF8",
                                               "MAP",
                                               "MAP_KEY_VALUE",
                                               "LIST",
                                               "ENUM",
                                               "DECIMAL",
                                               "DATE",
                                               "TIME_MILLIS",
                                               "TIME_MICROS",
                                               "TIMESTAMP_MILLIS",
                                               "TIMESTAMP_MICROS",
                                               "UINT_8",
                                               "UINT_16",
                                               "UINT_32",
                                               "UINT_64",
                                               "INT_8",
                                               "INT_16",
                                               "INT_32",
                                               "INT_64",
                                               "JSON",
                                               "BSON",
                                               "INTERVAL"};
  const int i = static_cast<int>(t);
  if (i < 0 || i >= static_cast<int>(std::size(names))) return "";
  return names[i];
}

std::string to_string(const LogicalType& t) {
  using K = LogicalType::Kind;
  switch (t.kind) {
    case K::none:
      return "";
    case K::string:
      return "STRING";
    case K::map:
      return "MAP";
    case K::list:
      return "LIST";
    case K::enum_:
      return "ENUM";
    case K::decimal:
      return "DECIMAL";
    case K::date:
      return "DATE";
    case K::time:
      return "TIME";
    case K::timestamp:
      return "TIMESTAMP";
    case K::integer:
      return fmt::format("INTEGER({},{})", t.bit_width, t.is_signed ? "signed" : "unsigned");
    case K::unknown:
      return "UNKNOWN";
    case K::json:
      return "JSON";
    case K::bson:
      return "BSON";
    case K::uuid:
      return "UUID";
    case K::float16:
      return "FLOAT16";
    case K::variant:
      return "VARIANT";
    case K::geometry:
      return "GEOMETRY";
    case K::geography:
      return "GEOGRAPHY";
    case K::other:
      return "OTHER";
  }
  return "";
}

std::string canonical_type_name(const ColumnDescriptor& d) {
  using K = LogicalType::Kind;
  const bool plain = d.converted == ConvertedType::none && d.logical.kind == K::none;
  const auto other = [&]() -> std::string {
    std::string ann(to_string(d.converted));
    if (ann.empty() && d.logical.kind != K::none) {
      ann = d.logical.kind == K::integer ? "INTEGER" : to_string(d.logical);
    }
    if (ann.empty()) return std::string(to_string(d.physical));
    return fmt::format("{}({})", to_string(d.physical), ann);
  };
  if (!d.unsupported_reason.empty() && d.unsupported_reason == "nested") return other();
  switch (d.physical) {
    case PhysicalType::boolean:
    case PhysicalType::float32:
    case PhysicalType::float64:
      return plain ? std::string(to_string(d.physical)) : other();
    case PhysicalType::int32:
    case PhysicalType::int64: {
      if (plain) return std::string(to_string(d.physical));
      const int bits = d.physical == PhysicalType::int32 ? 32 : 64;
      std::string t;
      int w = 0;
      const int c = static_cast<int>(d.converted);
      if (c >= 11 && c <= 18) {
        static constexpr const char* names[] = {"UINT8", "UINT16", "UINT32", "UINT64",
                                                "INT8",  "INT16",  "INT32",  "INT64"};
        static constexpr int widths[] = {8, 16, 32, 64, 8, 16, 32, 64};
        t = names[c - 11];
        w = widths[c - 11];
      } else if (d.converted == ConvertedType::none && d.logical.kind == K::integer &&
                 d.logical.bit_width != 0) {
        t = fmt::format("{}INT{}", d.logical.is_signed ? "" : "U", d.logical.bit_width);
        w = d.logical.bit_width;
      }
      if (!t.empty() && ((bits == 64) == (w == 64))) return t;
      return other();
    }
    case PhysicalType::byte_array:
      if (d.converted == ConvertedType::utf8 ||
          (d.converted == ConvertedType::none && d.logical.kind == K::string)) {
        return "VARCHAR";
      }
      return other();
    default:
      return other();
  }
}

ColumnValues make_values(ValueType type) {
  switch (type) {
    case ValueType::int32:
      return std::vector<std::int32_t>{};
    case ValueType::int64:
      return std::vector<std::int64_t>{};
    case ValueType::float32:
      return std::vector<float>{};
    case ValueType::float64:
      return std::vector<double>{};
    case ValueType::string:
      return StringVector{};
    case ValueType::boolean:
    case ValueType::unsupported:
      break;
  }
  return std::vector<std::uint8_t>{};
}

std::size_t Column::size() const {
  return std::visit([](const auto& v) { return v.size(); }, values);
}

std::size_t Column::null_count() const {
  if (validity.empty()) return 0;
  return static_cast<std::size_t>(std::count(validity.begin(), validity.end(), 0));
}

const Column* Table::find(std::string_view name) const {
  for (const Column& c : columns) {
    if (c.descriptor.name == name) return &c;
  }
  return nullptr;
}

Table empty_table(const std::vector<ColumnDescriptor>& schema) {
  Table t;
  t.columns.reserve(schema.size());
  for (const ColumnDescriptor& d : schema)
    t.columns.push_back(Column{d, make_values(d.value_type), {}});
  return t;
}

std::vector<ColumnDescriptor> Table::schema() const {
  std::vector<ColumnDescriptor> out;
  out.reserve(columns.size());
  for (const Column& c : columns) out.push_back(c.descriptor);
  return out;
}

void append_rows(Column& dst, const Column& src, std::size_t begin, std::size_t end) {
  const std::size_t before = dst.size();
  std::visit(
      [&](auto& d) {
        using V = std::decay_t<decltype(d)>;
        const V& s = std::get<V>(src.values);
        if constexpr (std::is_same_v<V, StringVector>) {
          for (std::size_t i = begin; i < end; ++i) d.push_back(s[i]);
        } else {
          d.insert(d.end(), s.begin() + static_cast<std::ptrdiff_t>(begin),
                   s.begin() + static_cast<std::ptrdiff_t>(end));
        }
      },
      dst.values);
  if (!src.validity.empty() || !dst.validity.empty()) {
    if (dst.validity.empty()) dst.validity.assign(before, 1);
    if (src.validity.empty()) {
      dst.validity.insert(dst.validity.end(), end - begin, 1);
    } else {
      dst.validity.insert(dst.validity.end(),
                          src.validity.begin() + static_cast<std::ptrdiff_t>(begin),
                          src.validity.begin() + static_cast<std::ptrdiff_t>(end));
    }
  }
}

void append_rows(Column& dst, const Column& src) { append_rows(dst, src, 0, src.size()); }

Table slice_rows(const Table& t, std::size_t begin, std::size_t end) {
  Table out;
  out.num_rows = end - begin;
  for (const Column& c : t.columns) {
    Column part{c.descriptor, make_values(c.descriptor.value_type), {}};
    append_rows(part, c, begin, end);
    out.columns.push_back(std::move(part));
  }
  return out;
}

std::vector<std::size_t> pick_columns(const std::vector<std::string>& names,
                                      const std::vector<ColumnDescriptor>& schema,
                                      const std::string& input, const std::string& option) {
  std::vector<std::size_t> out;
  if (names.empty()) {
    for (std::size_t i = 0; i < schema.size(); ++i) out.push_back(i);
    return out;
  }
  std::vector<std::string> all;
  for (const auto& d : schema) all.push_back(d.name);
  Diagnostics problems;
  for (const auto& name : names) {
    const auto it = std::find(all.begin(), all.end(), name);
    if (it != all.end()) {
      out.push_back(static_cast<std::size_t>(it - all.begin()));
      continue;
    }
    Diagnostic d;
    d.code = "convert-unknown-column";
    d.message = fmt::format("{}: no column '{}' in {}", option, name, input);
    const auto m = closest_match(name, all);
    d.hint = m ? fmt::format("did you mean '{}'?", *m) : "`screen inspect` lists the columns";
    problems.add(std::move(d));
  }
  if (!problems.empty()) throw InputError(std::move(problems));
  return out;
}

Table project(Table t, const std::vector<std::size_t>& positions) {
  Table out;
  out.num_rows = t.num_rows;
  for (const std::size_t c : positions) out.columns.push_back(std::move(t.columns[c]));
  return out;
}

std::vector<ColumnDescriptor> project(const std::vector<ColumnDescriptor>& schema,
                                      const std::vector<std::size_t>& positions) {
  std::vector<ColumnDescriptor> out;
  for (const std::size_t c : positions) out.push_back(schema[c]);
  return out;
}

}  // namespace mountscreen::io
