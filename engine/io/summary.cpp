#include "engine/io/summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "engine/io/parquet/reader.hpp"

namespace mountscreen::io {

namespace {

__extension__ typedef __int128 Int128;
__extension__ typedef unsigned __int128 UInt128;

std::string int128_text(Int128 v) {
  if (v == 0) return "0";
  const bool neg = v < 0;
  // Work on the magnitude as unsigned so that the most negative value is safe.
  UInt128 u = neg ? static_cast<UInt128>(-(v + 1)) + 1 : static_cast<UInt128>(v);
  std::string s;
  while (u > 0) {
    s.push_back(static_cast<char>('0' + static_cast<int>(u % 10)));
    u /= 10;
  }
  if (neg) s.push_back('-');
  std::reverse(s.begin(), s.end());
  return s;
}

bool is_unsigned(const ColumnDescriptor& d) {
  const int c = static_cast<int>(d.converted);
  if (c >= 11 && c <= 14) return true;
  return d.converted == ConvertedType::none && d.logical.kind == LogicalType::Kind::integer &&
         !d.logical.is_signed;
}

ColumnSummary::Kind kind_of(const std::string& type) {
  using K = ColumnSummary::Kind;
  if (type == "DOUBLE" || type == "FLOAT") return K::floating;
  if (type == "BOOLEAN") return K::boolean;
  if (type == "VARCHAR") return K::string;
  if (type.find('(') == std::string::npos &&
      (type.starts_with("INT") || type.starts_with("UINT"))) {
    return K::integer;
  }
  return K::other;
}

struct Accumulator {
  ColumnSummary s;
  bool unsigned_ = false;
  bool has = false;
  Int128 imin = 0, imax = 0, isum = 0;
  double fmin = 0, fmax = 0, fsum = 0, fcomp = 0;
  bool has_f = false, has_finite = false;
  bool bmin = true, bmax = false;
  std::string smin, smax;
  std::uint64_t bytes = 0;
  bool readable = true;

  explicit Accumulator(const ColumnDescriptor& d) {
    s.descriptor = d;
    s.type = canonical_type_name(d);
    s.kind = kind_of(s.type);
    unsigned_ = is_unsigned(d);
    readable = d.value_type != ValueType::unsupported;
    s.read = readable;
    if (!readable) s.kind = ColumnSummary::Kind::other;
  }

  void add_float(double v) {
    if (std::isnan(v)) {
      ++s.nan_count;
      return;
    }
    if (!has_f) {
      fmin = fmax = v;
      has_f = true;
    } else {
      fmin = std::min(fmin, v);
      fmax = std::max(fmax, v);
    }
    if (std::isfinite(v)) {
      // Neumaier's compensated sum.
      const double t = fsum + v;
      fcomp += std::fabs(fsum) >= std::fabs(v) ? (fsum - t) + v : (v - t) + fsum;
      fsum = t;
      has_finite = true;
    }
  }
  void add_int(Int128 v) {
    if (!has) {
      imin = imax = v;
    } else {
      imin = std::min(imin, v);
      imax = std::max(imax, v);
    }
    isum += v;
  }

  std::string value_text(const Column& c, std::size_t i) const {
    if (!c.is_valid(i)) return "null";
    switch (c.descriptor.value_type) {
      case ValueType::boolean:
        return c.as<std::uint8_t>()[i] ? "true" : "false";
      case ValueType::int32: {
        const std::int32_t v = c.as<std::int32_t>()[i];
        return json_quote(unsigned_ ? int128_text(static_cast<std::uint32_t>(v)) : int128_text(v));
      }
      case ValueType::int64: {
        const std::int64_t v = c.as<std::int64_t>()[i];
        return json_quote(unsigned_ ? int128_text(static_cast<std::uint64_t>(v)) : int128_text(v));
      }
      case ValueType::float32:
        return json_double(static_cast<double>(c.as<float>()[i]));
      case ValueType::float64:
        return json_double(c.as<double>()[i]);
      case ValueType::string:
        return json_quote(c.strings()[i]);
      case ValueType::unsupported:
        break;
    }
    return "null";
  }

  void add(const Column& c, std::uint64_t rows_before) {
    const std::size_t n = c.size();
    if (s.kind != ColumnSummary::Kind::other) {
      for (std::size_t i = 0; i < n && rows_before + i < 3; ++i)
        s.first_values.push_back(value_text(c, i));
    }
    const std::size_t nulls = c.null_count();
    s.null_count += nulls;
    s.count += n - nulls;
    if (s.kind == ColumnSummary::Kind::other) return;
    const auto each = [&](auto&& f) {
      for (std::size_t i = 0; i < n; ++i) {
        if (c.is_valid(i)) f(i);
      }
    };
    switch (c.descriptor.value_type) {
      case ValueType::boolean: {
        const auto& v = c.as<std::uint8_t>();
        each([&](std::size_t i) {
          const bool b = v[i] != 0;
          bmin = has ? (bmin && b) : b;
          bmax = has ? (bmax || b) : b;
          s.true_count += b;
          has = true;
        });
        break;
      }
      case ValueType::int32: {
        const auto& v = c.as<std::int32_t>();
        each([&](std::size_t i) {
          add_int(unsigned_ ? Int128{static_cast<std::uint32_t>(v[i])} : Int128{v[i]});
          has = true;
        });
        break;
      }
      case ValueType::int64: {
        const auto& v = c.as<std::int64_t>();
        each([&](std::size_t i) {
          add_int(unsigned_ ? Int128{static_cast<std::uint64_t>(v[i])} : Int128{v[i]});
          has = true;
        });
        break;
      }
      case ValueType::float32: {
        const auto& v = c.as<float>();
        each([&](std::size_t i) { add_float(static_cast<double>(v[i])); });
        break;
      }
      case ValueType::float64: {
        const auto& v = c.as<double>();
        each([&](std::size_t i) { add_float(v[i]); });
        break;
      }
      case ValueType::string: {
        const StringVector& v = c.strings();
        each([&](std::size_t i) {
          const std::string_view x = v[i];
          bytes += x.size();
          if (!has) {
            smin = smax = std::string(x);
          } else {
            if (x < smin) smin = std::string(x);  // string_view compares bytes (char_traits)
            if (x > smax) smax = std::string(x);
          }
          has = true;
        });
        break;
      }
      case ValueType::unsupported:
        break;
    }
  }

  ColumnSummary finish() {
    using K = ColumnSummary::Kind;
    switch (s.kind) {
      case K::integer:
        if (has) {
          s.min = json_quote(int128_text(imin));
          s.max = json_quote(int128_text(imax));
          s.sum = json_quote(int128_text(isum));
        }
        break;
      case K::floating:
        if (has_f) {
          s.min = json_double(fmin);
          s.max = json_double(fmax);
        }
        if (has_finite) s.sum = json_double(fsum + fcomp);
        break;
      case K::boolean:
        if (has) {
          s.min = bmin ? "true" : "false";
          s.max = bmax ? "true" : "false";
        }
        break;
      case K::string:
        if (has) {
          s.min = json_quote(smin);
          s.max = json_quote(smax);
          s.sum = json_quote(std::to_string(bytes));
        }
        break;
      case K::other:
        break;
    }
    return std::move(s);
  }
};

std::string string_list(const std::vector<std::string>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += ", ";
    out += json_quote(v[i]);
  }
  return out + "]";
}

}  // namespace

std::string json_quote(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out.push_back('"');
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      default:
        if (c < 0x20) {
          out += fmt::format("\\u{:04x}", c);
        } else {
          out.push_back(ch);
        }
    }
  }
  out.push_back('"');
  return out;
}

std::string json_double(double v) {
  if (std::isnan(v)) return "\"NaN\"";
  if (std::isinf(v)) return v > 0 ? "\"Infinity\"" : "\"-Infinity\"";
  if (v == 0) return std::signbit(v) ? "-0.0" : "0";
  return fmt::format("{}", v);
}

DatasetSummary summarize(const parquet::ParquetReader& r) {
  DatasetSummary s;
  s.num_rows = static_cast<std::uint64_t>(r.num_rows());
  s.format_version = r.format_version();
  s.created_by = r.created_by();
  s.files = r.files();
  for (const auto& kv : r.key_value_metadata()) s.key_value_metadata.emplace_back(kv.key, kv.value);
  const auto& schema = r.schema();
  std::vector<Accumulator> acc;
  acc.reserve(schema.size());
  std::vector<std::size_t> readable;
  for (std::size_t i = 0; i < schema.size(); ++i) {
    acc.emplace_back(schema[i]);
    if (acc.back().readable) readable.push_back(i);
  }
  std::vector<std::set<std::string>> codecs(schema.size()), encodings(schema.size());
  std::uint64_t rows = 0;
  for (std::size_t g = 0; g < r.num_row_groups(); ++g) {
    const auto n = static_cast<std::uint64_t>(r.row_group_rows(g));
    s.row_group_rows.push_back(n);
    for (std::size_t c = 0; c < schema.size(); ++c) {
      const parquet::ChunkInfo& info = r.chunk(g, c);
      codecs[c].insert(info.codec);
      encodings[c].insert(info.encodings.begin(), info.encodings.end());
      auto& pairs = acc[c].s.key_value_metadata;
      for (const auto& kv : info.key_value_metadata) {
        const std::pair<std::string, std::optional<std::string>> p{kv.key, kv.value};
        if (std::find(pairs.begin(), pairs.end(), p) == pairs.end()) pairs.push_back(p);
      }
    }
    const Table t = r.read_row_group(g, readable);
    for (std::size_t k = 0; k < readable.size(); ++k) acc[readable[k]].add(t.columns[k], rows);
    rows += n;
  }
  for (std::size_t c = 0; c < schema.size(); ++c) {
    ColumnSummary cs = acc[c].finish();
    cs.codecs.assign(codecs[c].begin(), codecs[c].end());
    cs.encodings.assign(encodings[c].begin(), encodings[c].end());
    s.columns.push_back(std::move(cs));
  }
  return s;
}

DatasetSummary summarize(const Table& t) {
  DatasetSummary s;
  s.num_rows = t.num_rows;
  if (t.num_rows > 0) s.row_group_rows.push_back(t.num_rows);
  for (const Column& c : t.columns) {
    Accumulator a(c.descriptor);
    a.add(c, 0);
    s.columns.push_back(a.finish());
  }
  return s;
}

std::string to_json(const DatasetSummary& s) {
  using K = ColumnSummary::Kind;
  std::string o = "{\n  \"summary_format\": 1,\n";
  o += fmt::format("  \"num_rows\": {},\n  \"num_row_groups\": {},\n", s.num_rows,
                   s.row_group_rows.size());
  o += "  \"row_group_rows\": [";
  for (std::size_t i = 0; i < s.row_group_rows.size(); ++i) {
    o += fmt::format("{}{}", i ? ", " : "", s.row_group_rows[i]);
  }
  o += "],\n";
  o += fmt::format("  \"format_version\": {},\n",
                   s.format_version ? std::to_string(*s.format_version) : "null");
  o += fmt::format("  \"created_by\": {},\n", s.created_by ? json_quote(*s.created_by) : "null");
  o += "  \"schema\": [";
  const auto opt = [](std::string_view v) {
    return v.empty() ? std::string("null") : json_quote(v);
  };
  for (std::size_t i = 0; i < s.columns.size(); ++i) {
    const ColumnDescriptor& d = s.columns[i].descriptor;
    o += fmt::format(
        "{}\n    {{\"name\": {}, \"type\": {}, \"physical_type\": {}, \"converted_type\": {}, "
        "\"logical_type\": {}, \"nullable\": {}}}",
        i ? "," : "", json_quote(d.name), json_quote(s.columns[i].type),
        json_quote(to_string(d.physical)), opt(to_string(d.converted)), opt(to_string(d.logical)),
        d.nullable ? "true" : "false");
  }
  o += s.columns.empty() ? "],\n" : "\n  ],\n";
  o += "  \"columns\": [";
  for (std::size_t i = 0; i < s.columns.size(); ++i) {
    const ColumnSummary& c = s.columns[i];
    o += fmt::format("{}\n    {{\"name\": {}, \"count\": {}, \"null_count\": {}", i ? "," : "",
                     json_quote(c.descriptor.name), c.read ? std::to_string(c.count) : "null",
                     c.read ? std::to_string(c.null_count) : "null");
    switch (c.kind) {
      case K::integer:
        o += fmt::format(", \"min\": {}, \"max\": {}, \"sum\": {}", c.min, c.max, c.sum);
        break;
      case K::floating:
        o += fmt::format(", \"nan_count\": {}, \"min\": {}, \"max\": {}, \"sum\": {}", c.nan_count,
                         c.min, c.max, c.sum);
        break;
      case K::boolean:
        o += fmt::format(", \"min\": {}, \"max\": {}, \"true_count\": {}", c.min, c.max,
                         c.true_count);
        break;
      case K::string:
        o += fmt::format(", \"min\": {}, \"max\": {}, \"bytes\": {}", c.min, c.max, c.sum);
        break;
      case K::other:
        break;
    }
    if (c.kind != K::other) {
      o += ", \"first_values\": [";
      for (std::size_t k = 0; k < c.first_values.size(); ++k) {
        o += (k ? ", " : "") + c.first_values[k];
      }
      o += "]";
    }
    o += "}";
  }
  o += s.columns.empty() ? "],\n" : "\n  ],\n";
  o += "  \"layout\": [";
  for (std::size_t i = 0; i < s.columns.size(); ++i) {
    const ColumnSummary& c = s.columns[i];
    o +=
        fmt::format("{}\n    {{\"name\": {}, \"codecs\": {}, \"encodings\": {}}}", i ? "," : "",
                    json_quote(c.descriptor.name), string_list(c.codecs), string_list(c.encodings));
  }
  o += s.columns.empty() ? "]\n" : "\n  ]\n";
  o += "}\n";
  return o;
}

namespace {

// The counts line of a column that was read: "count N, nulls N" and its kind's figures.
std::string column_counts(const ColumnSummary& c) {
  std::string stats = fmt::format("count {}, nulls {}", c.count, c.null_count);
  const auto bare = [](const std::string& j) {  // integers and sizes without JSON quotes
    return j.size() >= 2 && j.front() == '"' && j.back() == '"' ? j.substr(1, j.size() - 2) : j;
  };
  switch (c.kind) {
    case ColumnSummary::Kind::floating:
      stats += fmt::format(", NaN {}, min {}, max {}, sum {}", c.nan_count, c.min, c.max, c.sum);
      break;
    case ColumnSummary::Kind::integer:
      stats += fmt::format(", min {}, max {}, sum {}", bare(c.min), bare(c.max), bare(c.sum));
      break;
    case ColumnSummary::Kind::boolean:
      stats += fmt::format(", true {}", c.true_count);
      break;
    case ColumnSummary::Kind::string:
      stats += fmt::format(", bytes {}", bare(c.sum));
      break;
    case ColumnSummary::Kind::other:
      break;
  }
  return stats;
}

// A metadata value as shown: "(null)" for a key without one, long values cut short.
std::string metadata_value(const std::optional<std::string>& v) {
  std::string val = v.value_or("(null)");
  if (val.size() > 200) val = val.substr(0, 200) + "…";
  return val;
}

}  // namespace

std::string to_text(const DatasetSummary& s) {
  std::string o;
  if (s.files.size() == 1) o += fmt::format("file:        {}\n", s.files[0]);
  if (s.files.size() > 1) o += fmt::format("files:       {} part files\n", s.files.size());
  o += fmt::format("rows:        {}\n", s.num_rows);
  o += fmt::format("row groups:  {}", s.row_group_rows.size());
  if (!s.row_group_rows.empty()) {
    o += " (";
    const std::size_t shown = std::min<std::size_t>(s.row_group_rows.size(), 8);
    for (std::size_t i = 0; i < shown; ++i)
      o += fmt::format("{}{}", i ? ", " : "", s.row_group_rows[i]);
    if (shown < s.row_group_rows.size()) o += ", …";
    o += " rows)";
  }
  o += "\n";
  if (s.format_version) o += fmt::format("format:      version {}\n", *s.format_version);
  if (s.created_by) o += fmt::format("created by:  {}\n", *s.created_by);
  o += fmt::format("\ncolumns ({}):\n", s.columns.size());
  std::size_t w = 4;
  for (const ColumnSummary& c : s.columns) w = std::max(w, c.descriptor.name.size());
  for (const ColumnSummary& c : s.columns) {
    std::string layout;
    if (!c.codecs.empty()) {
      layout = fmt::format("  [{}; {}]", fmt::join(c.codecs, ","), fmt::join(c.encodings, ","));
    }
    o += fmt::format("  {:<{}}  {:<9} {:<8}{}{}\n", c.descriptor.name, w, c.type,
                     c.descriptor.nullable ? "nullable" : "required", layout,
                     c.descriptor.value_type == ValueType::unsupported
                         ? fmt::format("  (not readable: {})", c.descriptor.unsupported_reason)
                         : "");
    if (c.read) o += fmt::format("  {:<{}}  {}\n", "", w, column_counts(c));
    for (const auto& [k, v] : c.key_value_metadata) {
      o += fmt::format("  {:<{}}  metadata: {} = {}\n", "", w, k, metadata_value(v));
    }
  }
  if (!s.key_value_metadata.empty()) {
    o += "\nkey-value metadata:\n";
    for (const auto& [k, v] : s.key_value_metadata)
      o += fmt::format("  {} = {}\n", k, metadata_value(v));
  }
  return o;
}

}  // namespace mountscreen::io
