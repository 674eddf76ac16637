#include "engine/io/csv/csv_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "engine/diag/diagnostic.hpp"

namespace mountscreen::io::csv {

namespace {

struct Field {
  std::string text;
  bool quoted = false;
  std::uint32_t line = 0, column = 0;  // where the field starts
};

[[noreturn]] void fail(const std::string& code, const std::string& file, std::uint32_t line,
                       std::uint32_t column, std::string message, std::string hint,
                       std::string_view text) {
  Diagnostic d;
  d.code = code;
  d.span.file = file;
  d.span.line = line;
  d.span.column = column;
  d.message = std::move(message);
  d.hint = std::move(hint);
  throw InputError(std::move(d), std::string(text));
}

char detect_separator(std::string_view text) {
  std::size_t commas = 0, semis = 0;
  bool q = false;
  for (const char c : text) {
    if (c == '"') q = !q;
    if (q) continue;
    if (c == '\n') break;
    commas += c == ',';
    semis += c == ';';
  }
  return semis > commas ? ';' : ',';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

bool is_null_word(std::string_view s) {
  return s.empty() || iequals(s, "nan") || iequals(s, "na") || iequals(s, "null") ||
         iequals(s, "-nan") || iequals(s, "+nan");
}

// A spreadsheet's formula error, as Excel and LibreOffice export it.
bool is_error_cell(std::string_view s) {
  static constexpr std::string_view kErrors[] = {"#N/A",  "#DIV/0!", "#VALUE!", "#NUM!",
                                                 "#REF!", "#NAME?",  "#NULL!"};
  return std::any_of(std::begin(kErrors), std::end(kErrors),
                     [&](std::string_view e) { return iequals(s, e); });
}

// "EA_CG_z [mm]" and "EA_CG_z (mm)" name the column "EA_CG_z".
std::string_view strip_unit(std::string_view h) {
  if (h.size() < 2) return h;
  const char close = h.back();
  const char open = close == ']' ? '[' : close == ')' ? '(' : 0;
  if (open == 0) return h;
  const std::size_t at = h.rfind(open);
  if (at == std::string_view::npos || at == 0) return h;
  const std::string_view name = trim(h.substr(0, at));
  return name.empty() ? h : name;
}

bool parse_int(std::string_view s, std::int64_t& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_double(std::string_view s, char sep, double& v) {
  std::string buf;
  if (sep == ';' && s.find(',') != std::string_view::npos &&
      s.find('.') == std::string_view::npos && std::count(s.begin(), s.end(), ',') == 1) {
    buf.assign(s);
    std::replace(buf.begin(), buf.end(), ',', '.');  // decimal comma of ';' exports
    s = buf;
  }
  bool neg = false;
  if (!s.empty() && (s.front() == '+' || s.front() == '-')) {
    neg = s.front() == '-';
    s.remove_prefix(1);
  }
  if (iequals(s, "inf") || iequals(s, "infinity")) {
    v = neg ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    return true;
  }
  if (s.empty() || !(std::isdigit(static_cast<unsigned char>(s.front())) || s.front() == '.'))
    return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, std::chars_format::general);
  if (r.ptr != s.data() + s.size()) return false;
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow to ±inf or underflow to 0, as strtod would.
    v = std::strtod(std::string(s).c_str(), nullptr);
  } else if (r.ec != std::errc()) {
    return false;
  }
  if (neg) v = -v;
  return true;
}

}  // namespace

bool looks_like_csv(std::string_view path) {
  const auto ends = [&](std::string_view ext) {
    return path.size() >= ext.size() && iequals(path.substr(path.size() - ext.size()), ext);
  };
  return ends(".csv") || ends(".txt") || ends(".tsv");
}

Table read_csv(const std::string& path, CsvOptions options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Diagnostic d;
    d.code = "csv-open-failed";
    d.span.file = path;
    d.message = "cannot open the file";
    throw InputError(std::move(d));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_csv(ss.str(), path, options);
}

Table parse_csv(std::string_view text, const std::string& name, CsvOptions options) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  const char sep = options.separator ? options.separator : detect_separator(text);

  // Pass 1: split into records of fields (RFC 4180).
  std::vector<std::vector<Field>> records;
  std::vector<std::uint32_t> record_line;
  std::size_t i = 0;
  std::uint32_t line = 1;
  std::size_t line_start = 0;
  const auto col = [&](std::size_t at) { return static_cast<std::uint32_t>(at - line_start + 1); };
  while (i < text.size()) {
    std::vector<Field> rec;
    const std::uint32_t rec_line = line;
    for (;;) {
      Field f;
      f.line = line;
      f.column = col(i);
      if (i < text.size() && text[i] == '"') {
        f.quoted = true;
        const std::uint32_t qline = line, qcol = col(i);
        ++i;
        for (;;) {
          if (i >= text.size()) {
            fail("csv-unterminated-quote", name, qline, qcol, "this quoted field is never closed",
                 "close it with '\"'; write a quote inside a quoted field as '\"\"'", text);
          }
          const char c = text[i];
          if (c == '"') {
            if (i + 1 < text.size() && text[i + 1] == '"') {
              f.text.push_back('"');
              i += 2;
              continue;
            }
            ++i;
            break;
          }
          if (c == '\n') {
            ++line;
            line_start = i + 1;
          }
          f.text.push_back(c);
          ++i;
        }
        while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
        if (i < text.size() && text[i] != sep && text[i] != '\n' && text[i] != '\r') {
          fail("csv-text-after-quote", name, line, col(i),
               "text follows the closing quote of a field",
               fmt::format("quote the whole field, or separate fields with '{}'", sep), text);
        }
      } else {
        const std::size_t start = i;
        while (i < text.size() && text[i] != sep && text[i] != '\n' && text[i] != '\r') ++i;
        f.text.assign(text.substr(start, i - start));
      }
      rec.push_back(std::move(f));
      if (i < text.size() && text[i] == sep) {
        ++i;
        continue;
      }
      break;
    }
    if (i < text.size() && text[i] == '\r') ++i;
    if (i < text.size() && text[i] == '\n') {
      ++i;
      ++line;
      line_start = i;
    }
    // Skip blank lines (a lone empty unquoted field).
    if (rec.size() == 1 && !rec[0].quoted && rec[0].text.empty()) continue;
    records.push_back(std::move(rec));
    record_line.push_back(rec_line);
  }
  if (records.empty()) {
    fail("csv-empty", name, 1, 1, "the file has no header row",
         "the first line must name the columns", text);
  }
  const std::vector<Field>& header = records[0];
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string h(strip_unit(trim(header[c].text)));
    names.push_back(h);
    if (h.empty()) {
      fail("csv-empty-header", name, record_line[0], 1,
           fmt::format("column {} of the header has no name", c + 1), "name every column", text);
    }
    if (!seen.insert(h).second) {
      fail("csv-duplicate-column", name, record_line[0], 1,
           fmt::format("the header names column '{}' twice", h), "column names must be unique",
           text);
    }
  }
  const std::size_t ncols = header.size();
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != ncols) {
      fail("csv-field-count", name, record_line[r], 1,
           fmt::format("this row has {} fields, the header has {}", records[r].size(), ncols),
           fmt::format("every row needs {} fields separated by '{}'", ncols, sep), text);
    }
  }
  const std::size_t nrows = records.size() - 1;

  // Pass 2: infer each column's type, then convert.
  Table t;
  t.num_rows = nrows;
  for (std::size_t c = 0; c < ncols; ++c) {
    bool all_int = true, all_num = true, all_bool = true, any_null = false, any_value = false;
    bool any_empty = false;
    std::size_t numbers = 0, others = 0, error_cells = 0;
    const Field* first_other = nullptr;
    const Field* first_error = nullptr;
    for (std::size_t r = 1; r <= nrows; ++r) {
      const Field& f = records[r][c];
      const std::string_view s = trim(f.text);
      if (s.empty()) {
        any_empty = true;
        continue;
      }
      if (is_null_word(s)) {
        any_null = true;
        all_bool = false;
        continue;
      }
      if (is_error_cell(s)) {
        if (error_cells++ == 0) first_error = &f;
        continue;
      }
      any_value = true;
      std::int64_t iv;
      double dv;
      if (all_int && !parse_int(s, iv)) all_int = false;
      if (parse_double(s, sep, dv)) {
        ++numbers;
      } else {
        all_num = false;
        if (others++ == 0) first_other = &f;
      }
      if (all_bool && !(iequals(s, "true") || iequals(s, "false"))) all_bool = false;
    }
    // Rows are counted as a spreadsheet does: the header is row 1.
    if (others > 0 && numbers > others) {
      fail("csv-not-a-number", name, first_other->line, first_other->column,
           fmt::format("'{}' at row {}, column {} ('{}') is not a number, while {} other cells "
                       "of the column are",
                       trim(first_other->text), first_other->line, c + 1, names[c], numbers),
           "write a number, or leave the cell empty (or NaN) for a missing value", text);
    }
    // Error cells are missing numbers (or booleans); in a text column they stay text.
    const bool text_column = any_value && !all_num && !all_bool;
    if (error_cells > 0 && !text_column) {
      if (options.warnings != nullptr) {
        Diagnostic d;
        d.code = "csv-error-cell";
        d.severity = Severity::warning;
        d.span.file = name;
        d.span.line = first_error->line;
        d.span.column = first_error->column;
        d.message = fmt::format(
            "column '{}' has {} spreadsheet error cell{} ({} at row {}, column {} is the first), "
            "read as NULL",
            names[c], error_cells, error_cells == 1 ? "" : "s", trim(first_error->text),
            first_error->line, c + 1);
        d.hint = "a formula failed in the spreadsheet; its rows count as invalid in screening";
        options.warnings->add(std::move(d));
      }
    }
    ValueType type = ValueType::string;
    if (any_value && all_int) {
      type = ValueType::int64;
    } else if (any_value && all_num) {
      type = ValueType::float64;
    } else if (any_value && all_bool && !any_null) {
      type = ValueType::boolean;
    } else if (!any_value) {
      type = any_null || any_empty || nrows == 0 ? ValueType::float64 : ValueType::string;
    }
    // In a string column, only an empty field is NULL ("NA" may be a real value).
    const bool nullable = any_empty || (type != ValueType::string && (any_null || error_cells > 0));
    Column col_out;
    col_out.descriptor = make_descriptor(names[c], type, nullable);
    col_out.values = make_values(type);
    if (nullable) col_out.validity.assign(nrows, 1);
    std::visit(
        [&](auto& v) {
          using V = std::decay_t<decltype(v)>;
          for (std::size_t r = 1; r <= nrows; ++r) {
            const Field& f = records[r][c];
            const std::string_view s =
                type == ValueType::string ? std::string_view(f.text) : trim(f.text);
            const bool is_null =
                type == ValueType::string ? s.empty() : is_null_word(s) || is_error_cell(s);
            if (is_null) col_out.validity[r - 1] = 0;
            if constexpr (std::is_same_v<V, StringVector>) {
              v.push_back(is_null ? std::string_view{} : s);
            } else if constexpr (std::is_same_v<V, std::vector<std::int64_t>>) {
              std::int64_t x = 0;
              if (!is_null) parse_int(s, x);
              v.push_back(x);
            } else if constexpr (std::is_same_v<V, std::vector<double>>) {
              double x = std::numeric_limits<double>::quiet_NaN();
              if (!is_null) parse_double(s, sep, x);
              v.push_back(x);
            } else if constexpr (std::is_same_v<V, std::vector<std::uint8_t>>) {
              v.push_back(!is_null && iequals(s, "true") ? 1 : 0);
            }
          }
        },
        col_out.values);
    if (nullable && col_out.null_count() == 0) col_out.validity.clear();
    t.columns.push_back(std::move(col_out));
  }
  return t;
}

}  // namespace mountscreen::io::csv
