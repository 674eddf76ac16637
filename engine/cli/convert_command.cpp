// `screen convert IN OUT.parquet|OUT.csv [--columns A,B,...] [--compression zstd|snappy|none]
//                  [--row-group-size N]`: CSV or Parquet in, Parquet or CSV out (by OUT's
// extension). Parquet out keeps column names, types, annotations, nullability and every
// value; CSV out is RFC 4180 (engine/io/csv/csv_writer.hpp). Parquet input is streamed
// one row group at a time.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <string>

#include "engine/cli/commands.hpp"
#include "engine/diag/diagnostic.hpp"
#include "engine/io/csv/csv_reader.hpp"
#include "engine/io/csv/csv_writer.hpp"
#include "engine/io/parquet/reader.hpp"
#include "engine/io/parquet/writer.hpp"
#include "engine/io/table_output.hpp"

namespace mountscreen::cli {

namespace {
struct ConvertOptions {
  std::string input, output;
  std::vector<std::string> columns;  // empty: every column
  io::parquet::Compression compression = io::parquet::Compression::zstd;
  std::size_t row_group_rows = 0;  // 0: keep the input's row groups (CSV: 128 Ki)
  int threads = 0;
};

int run_convert(const ConvertOptions& o) {
  const io::TableFormat format = io::table_format(o.output, "OUT");
  io::parquet::WriterOptions w;
  w.compression = o.compression;
  w.row_group_rows = o.row_group_rows ? o.row_group_rows : std::size_t{128 * 1024};
  exec::Executor executor(o.threads);
  w.executor = &executor;
  std::size_t rows = 0, columns = 0;
  if (io::csv::looks_like_csv(o.input)) {
    Diagnostics warnings;
    io::csv::CsvOptions csv_options;
    csv_options.warnings = &warnings;
    io::Table t = io::csv::read_csv(o.input, csv_options);
    std::fputs(render_text(warnings).c_str(), stderr);
    const auto picked = io::pick_columns(o.columns, t.schema(), o.input, "--columns");
    t = io::project(std::move(t), picked);
    io::TableOutput out(o.output, format, t.schema(), w);
    out.write(t, false);
    out.close();
    rows = t.num_rows;
    columns = t.columns.size();
  } else {
    io::parquet::ReaderOptions ro;
    ro.executor = &executor;
    const auto reader = io::parquet::ParquetReader::open(o.input, ro);
    const auto picked = io::pick_columns(o.columns, reader.schema(), o.input, "--columns");
    for (const auto& kv : reader.key_value_metadata()) {
      if (kv.value) w.key_value_metadata.emplace_back(kv.key, *kv.value);
    }
    const bool keep_groups = o.row_group_rows == 0;
    if (keep_groups) w.row_group_rows = std::size_t{1} << 40;
    io::TableOutput out(o.output, format, io::project(reader.schema(), picked), w);
    for (std::size_t g = 0; g < reader.num_row_groups(); ++g) {
      out.write(reader.read_row_group(g, picked), keep_groups);
    }
    out.close();
    rows = static_cast<std::size_t>(reader.num_rows());
    columns = picked.size();
  }
  fmt::print(stderr, "wrote {} × {} to {}\n", count_of(rows, "row"), count_of(columns, "column"),
             o.output);
  return kExitOk;
}
}  // namespace

void add_convert_command(CLI::App& app, Dispatch& dispatch) {
  auto opts = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand(
      "convert", "Convert a CSV or Parquet dataset to Parquet or CSV (by OUT's extension)");
  cmd->add_option("IN", opts->input, "CSV file, Parquet file or directory of part files")
      ->required();
  cmd->add_option("OUT", opts->output, "File to write (atomically): OUT.parquet or OUT.csv")
      ->required();
  cmd->add_option("--columns", opts->columns, "Write only these columns, in this order: A,B,...")
      ->delimiter(',')
      ->type_name("A,B,...");
  const std::map<std::string, io::parquet::Compression> codecs{
      {"zstd", io::parquet::Compression::zstd},
      {"snappy", io::parquet::Compression::snappy},
      {"none", io::parquet::Compression::none}};
  cmd->add_option("--compression", opts->compression, "Parquet page compression (default zstd)")
      ->transform(CLI::CheckedTransformer(codecs, CLI::ignore_case));
  cmd->add_option("--row-group-size", opts->row_group_rows,
                  "Parquet rows per row group (default: those of a Parquet input; 131072 for CSV)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 30));
  add_threads_option(cmd, opts->threads);
  cmd->callback([opts, &dispatch] { dispatch.run = [opts] { return run_convert(*opts); }; });
}

}  // namespace mountscreen::cli
