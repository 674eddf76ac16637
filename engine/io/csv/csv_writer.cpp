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

[[noreturn]] void write_failed(const std::string& path, int err) {
  throw std::runtime_error(fmt::format("cannot write '{}': {}", path, std::strerror(err)));
}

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
            append_number(out, x);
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

// The one place a CSV file is created and put into place: a temporary beside the
// target (named after the process, as io::write_file_atomically names its own),
// renamed over it by close().
CsvWriter::CsvWriter(std::string path, const std::vector<ColumnDescriptor>& schema)
    : path_(std::move(path)),
      tmp_path_(fmt::format("{}.tmp-{}", path_, ::getpid())),
      columns_(schema.size()) {
  file_ = std::fopen(tmp_path_.c_str(), "wb");
  if (file_ == nullptr) write_failed(path_, errno);
  append_header(buffer_, schema);
}

CsvWriter::~CsvWriter() {
  if (file_ != nullptr) {
    std::fclose(file_);
    std::remove(tmp_path_.c_str());
  }
}

void CsvWriter::write(const Table& t) {
  if (file_ == nullptr) throw std::logic_error("CsvWriter::write after close");
  if (t.columns.size() != columns_) {
    throw std::logic_error(fmt::format("CsvWriter: a table of {} columns for a schema of {}",
                                       t.columns.size(), columns_));
  }
  append_rows(buffer_, t);
  rows_ += t.num_rows;
  if (buffer_.size() >= kFlushBytes) flush();
}

void CsvWriter::flush() {
  if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    write_failed(path_, errno);
  }
  buffer_.clear();
}

void CsvWriter::close() {
  if (file_ == nullptr) throw std::logic_error("CsvWriter::close twice");
  flush();
  std::FILE* f = file_;
  file_ = nullptr;
  const bool closed = std::fclose(f) == 0;
  if (!closed || std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp_path_.c_str());
    write_failed(path_, err);
  }
}

}  // namespace mountscreen::io::csv
