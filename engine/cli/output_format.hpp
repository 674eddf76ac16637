// The format of a table a command writes (convert OUT, --explain OUT, generate -o OUT)
// follows the file's extension: .parquet or .csv (any case).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/io/csv/csv_writer.hpp"
#include "engine/io/parquet/writer.hpp"

namespace mountscreen::cli {

enum class TableFormat { parquet, csv };

// InputError `unknown-output-format` (exit 2) for any other extension; `option`
// names where the path was given (e.g. "--explain"), for the message.
TableFormat table_format(const std::string& path, const std::string& option);

// One output table file of either format, fed batch by batch; written whole or not
// at all (close() puts it into place; destroyed before that, it leaves nothing).
class TableOutput {
 public:
  TableOutput(const std::string& path, TableFormat format,
              const std::vector<io::ColumnDescriptor>& schema,
              const io::parquet::WriterOptions& parquet_options = {});
  // `end_group`: the batch is a row group of its own (Parquet; CSV has none).
  void write(const io::Table& t, bool end_group = false);
  void close();

 private:
  std::optional<io::csv::CsvWriter> csv_;
  std::optional<io::parquet::ParquetWriter> parquet_;
};

}  // namespace mountscreen::cli
