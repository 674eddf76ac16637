// `screen convert IN OUT.parquet [--compression zstd|snappy|none] [--row-group-size N]`:
// CSV or Parquet in, Parquet out, keeping column names, types, annotations,
// nullability and every value. Parquet input is streamed one row group at a time.
#include <fmt/core.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

#include "engine/cli/commands.hpp"
#include "engine/io/csv/csv_reader.hpp"
#include "engine/io/parquet/reader.hpp"
#include "engine/io/parquet/writer.hpp"

namespace mountscreen::cli {

namespace {
struct ConvertOptions {
  std::string input, output;
  io::parquet::Compression compression = io::parquet::Compression::zstd;
  std::size_t row_group_rows = 0;  // 0: keep the input's row groups (CSV: 128 Ki)
  int threads = 0;
};

int run_convert(const ConvertOptions& o) {
  io::parquet::WriterOptions w;
  w.compression = o.compression;
  w.row_group_rows = o.row_group_rows ? o.row_group_rows : std::size_t{128 * 1024};
  exec::Executor executor(o.threads);
  w.executor = &executor;
  if (io::csv::looks_like_csv(o.input)) {
    Diagnostics warnings;
    io::csv::CsvOptions csv_options;
    csv_options.warnings = &warnings;
    const io::Table t = io::csv::read_csv(o.input, csv_options);
    std::fputs(render_text(warnings).c_str(), stderr);
    io::parquet::ParquetWriter writer(o.output, t.schema(), w);
    writer.write(t);
    writer.close();
    fmt::print(stderr, "wrote {} rows × {} columns to {}\n", t.num_rows, t.columns.size(),
               o.output);
    return kExitOk;
  }
  io::parquet::ReaderOptions ro;
  ro.executor = &executor;
  const auto reader = io::parquet::ParquetReader::open(o.input, ro);
  for (const auto& kv : reader.key_value_metadata()) {
    if (kv.value) w.key_value_metadata.emplace_back(kv.key, *kv.value);
  }
  const bool keep_groups = o.row_group_rows == 0;
  if (keep_groups) w.row_group_rows = std::size_t{1} << 40;
  io::parquet::ParquetWriter writer(o.output, reader.schema(), w);
  for (std::size_t g = 0; g < reader.num_row_groups(); ++g) {
    writer.write(reader.read_row_group(g));
    if (keep_groups) writer.end_row_group();
  }
  writer.close();
  fmt::print(stderr, "wrote {} rows × {} columns to {}\n", reader.num_rows(),
             reader.schema().size(), o.output);
  return kExitOk;
}
}  // namespace

void add_convert_command(CLI::App& app, Dispatch& dispatch) {
  auto opts = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand("convert", "Convert a CSV or Parquet dataset to Parquet");
  cmd->add_option("IN", opts->input, "CSV file, Parquet file or directory of part files")
      ->required();
  cmd->add_option("OUT", opts->output, "Parquet file to write (atomically)")->required();
  const std::map<std::string, io::parquet::Compression> codecs{
      {"zstd", io::parquet::Compression::zstd},
      {"snappy", io::parquet::Compression::snappy},
      {"none", io::parquet::Compression::none}};
  cmd->add_option("--compression", opts->compression, "Page compression (default zstd)")
      ->transform(CLI::CheckedTransformer(codecs, CLI::ignore_case));
  cmd->add_option("--row-group-size", opts->row_group_rows,
                  "Rows per row group (default: those of a Parquet input; 131072 for CSV)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 30));
  add_threads_option(cmd, opts->threads);
  cmd->callback([opts, &dispatch] { dispatch.run = [opts] { return run_convert(*opts); }; });
}

}  // namespace mountscreen::cli
