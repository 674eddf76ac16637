// CSV input, for tables exported from spreadsheets and MATLAB.
//
// Accepted: UTF-8 text (a BOM is skipped), a header row of column names, fields
// separated by ',' or ';' (whichever occurs more often outside quotes in the header
// line), RFC 4180 quoting ("a ""quoted"" field", embedded separators and newlines),
// LF or CRLF line ends. Every row must have as many fields as the header.
//
// Column types are inferred from all rows: a column whose non-empty fields are all
// integers within int64 becomes INT64; all numbers (decimal point or exponent, "NaN",
// "Inf"/"Infinity" with sign) DOUBLE; "true"/"false" BOOLEAN; anything else STRING.
// An empty field, or "NaN"/"NA"/"null" (case-insensitive) in a numeric column, is
// NULL: the column becomes nullable. (In a STRING column only the empty field is NULL.)
// Spreadsheet error cells (#N/A, #DIV/0!, #VALUE!, #NUM!, #REF!, #NAME?, #NULL!) are
// NULL too, with one warning `csv-error-cell` per column naming its first such cell.
// A column that is mostly numbers (more than half of its other cells) with a cell that
// is not a number is the error `csv-not-a-number` at that cell, rather than a column
// of text that no requirement could use.
//
// A header may carry a unit after the name, "EA_CG_z [mm]" or "EA_CG_z (mm)": the
// column is named "EA_CG_z" (the unit is not converted).
//
// Errors are InputError `csv-…` with the file's line and column.
#pragma once

#include <string>
#include <string_view>

#include "engine/diag/diagnostic.hpp"
#include "engine/io/table.hpp"

namespace mountscreen::io::csv {

struct CsvOptions {
  char separator = 0;  // 0 = detect from the header line
  // Receives the warnings (not owned; may be null: warnings are dropped).
  Diagnostics* warnings = nullptr;
};

Table read_csv(const std::string& path, CsvOptions options = {});
// `text` is the file's content; `name` labels diagnostics.
Table parse_csv(std::string_view text, const std::string& name, CsvOptions options = {});

// True when `path` ends in .csv or .txt (case-insensitive).
bool looks_like_csv(std::string_view path);

}  // namespace mountscreen::io::csv
