// Writing a table file whose format follows its extension: .parquet or .csv (any
// case). Shared by every writer of tables (`screen convert`, `--explain`,
// `generate -o`, the Python module's write and generate).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/io/csv/csv_writer.hpp"
#include "engine/io/parquet/writer.hpp"

namespace mountscreen::io {

enum class TableFormat { parquet, csv };

// InputError `unknown-output-format` (exit 2) for any other extension; `option`
// names where the path was given (e.g. "--explain"), for the message.
TableFormat table_format(const std::string& path, const std::string& option);

// One output table file of either format, fed batch by batch; written whole or not
// at all (close() puts it into place; destroyed before that, it leaves nothing).
class TableOutput {
 public:
  TableOutput(const std::string& path, TableFormat format,
              const std::vector<ColumnDescriptor>& schema,
              const parquet::WriterOptions& parquet_options = {});
  // `end_group`: the batch is a row group of its own (Parquet; CSV has none).
  void write(const Table& t, bool end_group = false);
  void close();

 private:
  std::optional<csv::CsvWriter> csv_;
  std::optional<parquet::ParquetWriter> parquet_;
};

// Copies the Parquet file `from` into the CSV file `to` (atomically), one row group at
// a time, and removes `from` (also when the copy fails): how a dataset generated as
// Parquet becomes the CSV file asked for.
void copy_parquet_as_csv(const std::string& from, const std::string& to);

}  // namespace mountscreen::io
