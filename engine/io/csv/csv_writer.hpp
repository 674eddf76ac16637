// CSV output (RFC 4180), for spreadsheets, pandas and DuckDB.
//
// Format: a header row of the column names, then one line per row; fields separated
// by ',', lines ended by CRLF. A field is quoted ("...", with '"' doubled) when it
// holds ',', '"', CR or LF, or starts or ends with a blank; an empty string is
// written "" so that it stays apart from NULL, which is the empty field.
// Values: booleans `true`/`false`; integers in decimal (annotated integers — dates,
// timestamps, decimals — as their stored integer); floating-point numbers in the
// shortest form that reads back to the same value (`0.1`, `1e-300`,
// `-0`), NaN as `NaN`, infinities as `inf` / `-inf` (what pandas.read_csv, DuckDB's
// read_csv and csv_reader.hpp read back as those values; Excel reads them as text).
//
// The file is written whole or not at all (an AtomicFile): rows stream into a
// temporary beside the target, which close() renames over it. A writer destroyed
// before close() (an exception) removes the temporary. Errors writing it are
// RunError write-failed (exit 1).
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/io/atomic_file.hpp"
#include "engine/io/table.hpp"

namespace mountscreen::io::csv {

class CsvWriter {
 public:
  // Writes the header at once. `schema` fixes the columns every table passed to
  // write() holds, in this order (matched by position).
  CsvWriter(std::string path, const std::vector<ColumnDescriptor>& schema);
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  ~CsvWriter();

  void write(const Table& t);
  // Flushes and renames the file into place. Nothing may be written after it.
  void close();

  [[nodiscard]] std::size_t rows_written() const { return rows_; }

 private:
  void flush();

  std::unique_ptr<AtomicFile> file_;  // null once closed
  std::size_t columns_ = 0;
  std::size_t rows_ = 0;
  std::string buffer_;
};

// `t` as the text CsvWriter writes for it (header included).
std::string to_csv(const Table& t);

// One field, quoted when it must be (see above), appended to `out`.
void append_field(std::string& out, std::string_view text);
// The shortest text that reads back to `v` (NaN, inf, -inf as above).
void append_number(std::string& out, double v);

// True when `path` ends in .csv (case-insensitive): the output format of every
// command that writes a table (convert, --explain, generate -o).
bool is_csv_path(std::string_view path);

}  // namespace mountscreen::io::csv
