#include "engine/io/csv/csv_writer.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace mountscreen::io::csv {

namespace {

constexpr std::string_view kLineEnd = "\r\n";
constexpr std::size_t kFlushBytes = std::size_t{1} << 20;

void append_header(std::string& out, const std::vector<ColumnDescriptor>& schema) {
  for (std::size_t c = 0; c < schema.size(); ++c) {
    if (c) out += ',';
    append_field(out, schema[c].name);
  }
  out += kLineEnd;
}

void append_cell(std::string& out, const Column& col, std::size_t row) {
  if (!col.is_valid(row)) return;  // NULL: the empty field
  std::visit(
      [&](const auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, StringVector>) {
          if (v[row].empty()) {
            out += "\"\"";
          } else {
            append_field(out, v[row]);
          }
        } else if constexpr (std::is_same_v<V, std::vector<std::uint8_t>>) {
          out += v[row] ? "true" : "false";
        } else if constexpr (std::is_same_v<V, std::vector<float>>) {
          const float x = v[row];
          if (std::isfinite(x)) {
            fmt::format_to(std::back_inserter(out), "{}", x);
          } else {
            append_number(out, static_cast<double>(x));  // NaN and the infinities
          }
        } else if constexpr (std::is_same_v<V, std::vector<double>>) {
          append_number(out, v[row]);
        } else {
          fmt::format_to(std::back_inserter(out), "{}", v[row]);
        }
      },
      col.values);
}

void append_rows(std::string& out, const Table& t) {
  for (std::size_t r = 0; r < t.num_rows; ++r) {
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      if (c) out += ',';
      append_cell(out, t.columns[c], r);
    }
    out += kLineEnd;
  }
}

}  // namespace

void append_field(std::string& out, std::string_view text) {
  const bool quote = text.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!text.empty() && (text.front() == ' ' || text.back() == ' ' ||
                                        text.front() == '\t' || text.back() == '\t'));
  if (!quote) {
    out += text;
    return;
  }
  out += '"';
  for (const char ch : text) {
    if (ch == '"') out += '"';
    out += ch;
  }
  out += '"';
}

void append_number(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "NaN";
  } else if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
  } else {
    // fmt's default for a double is the shortest round-trip form.
    fmt::format_to(std::back_inserter(out), "{}", v);
  }
}

bool is_csv_path(std::string_view path) {
  if (path.size() < 4) return false;
  const std::string_view ext = path.substr(path.size() - 4);
  return ext[0] == '.' && (ext[1] | 0x20) == 'c' && (ext[2] | 0x20) == 's' &&
         (ext[3] | 0x20) == 'v';
}

std::string to_csv(const Table& t) {
  std::string out;
  append_header(out, t.schema());
  append_rows(out, t);
  return out;
}

// The file is put into place whole by an AtomicFile (engine/io/atomic_file.hpp).
CsvWriter::CsvWriter(std::string path, const std::vector<ColumnDescriptor>& schema)
    : file_(std::make_unique<AtomicFile>(std::move(path))), columns_(schema.size()) {
  append_header(buffer_, schema);
}

CsvWriter::~CsvWriter() = default;  // an unclosed file's temporary is removed

void CsvWriter::write(const Table& t) {
  if (!file_) throw std::logic_error("CsvWriter::write after close");
  if (t.columns.size() != columns_) {
    throw std::logic_error(fmt::format("CsvWriter: a table of {} columns for a schema of {}",
                                       t.columns.size(), columns_));
  }
  append_rows(buffer_, t);
  rows_ += t.num_rows;
  if (buffer_.size() >= kFlushBytes) flush();
}

void CsvWriter::flush() {
  file_->write(buffer_);
  buffer_.clear();
}

void CsvWriter::close() {
  if (!file_) throw std::logic_error("CsvWriter::close twice");
  flush();
  file_->commit();
  file_.reset();
}

}  // namespace mountscreen::io::csv
