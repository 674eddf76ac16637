#include "engine/io/table_output.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

#include "engine/diag/diagnostic.hpp"
#include "engine/io/csv/csv_writer.hpp"
#include "engine/io/parquet/reader.hpp"

namespace mountscreen::io {

TableFormat table_format(const std::string& path, const std::string& option) {
  if (csv::is_csv_path(path)) return TableFormat::csv;
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(c | (c >= 'A' && c <= 'Z' ? 0x20 : 0));
  if (ext == ".parquet") return TableFormat::parquet;
  Diagnostic d;
  d.code = "unknown-output-format";
  d.message = ext.empty()
                  ? fmt::format("{} '{}' has no extension to choose the format by", option, path)
                  : fmt::format("{} '{}': '{}' is no table format", option, path, ext);
  d.hint = "end the file name in .parquet or .csv";
  throw InputError(std::move(d));
}

TableOutput::TableOutput(const std::string& path, TableFormat format,
                         const std::vector<ColumnDescriptor>& schema,
                         const parquet::WriterOptions& parquet_options) {
  if (format == TableFormat::csv) {
    csv_.emplace(path, schema);
  } else {
    parquet_.emplace(path, schema, parquet_options);
  }
}

void TableOutput::write(const Table& t, bool end_group) {
  if (csv_) return csv_->write(t);
  parquet_->write(t);
  if (end_group) parquet_->end_row_group();
}

void TableOutput::close() { csv_ ? csv_->close() : parquet_->close(); }

void copy_parquet_as_csv(const std::string& from, const std::string& to) {
  struct Remove {
    const std::string& path;
    ~Remove() { std::remove(path.c_str()); }
  } remove{from};
  const auto reader = parquet::ParquetReader::open(from);
  TableOutput csv(to, TableFormat::csv, reader.schema());
  for (std::size_t g = 0; g < reader.num_row_groups(); ++g) csv.write(reader.read_row_group(g));
  csv.close();
}

}  // namespace mountscreen::io
