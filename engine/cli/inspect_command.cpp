// `screen inspect DATA [--json]`: what a dataset holds — schema, rows, row groups,
// codecs and encodings, a per-column summary and the key-value metadata. With
// --json, exactly the `summary_format: 1` object (docs/parquet.md). A partitioned
// dataset's parts are checked against its manifest's CRC-32s (every byte read).
#include <fmt/core.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "engine/cli/commands.hpp"
#include "engine/io/csv/csv_reader.hpp"
#include "engine/io/manifest.hpp"
#include "engine/io/parquet/reader.hpp"
#include "engine/io/summary.hpp"

namespace mountscreen::cli {

namespace {
struct InspectOptions {
  std::string data;
  bool json = false;
  int threads = 0;
};
}  // namespace

void add_inspect_command(CLI::App& app, Dispatch& dispatch) {
  auto opts = std::make_shared<InspectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "inspect", "Show a dataset's schema, row groups, codecs, column summary and metadata");
  cmd->add_option("DATA", opts->data, "Parquet file, directory of Parquet part files, or CSV file")
      ->required();
  cmd->add_flag("--json", opts->json, "Print the summary as JSON (summary_format 1)");
  add_threads_option(cmd, opts->threads);
  cmd->callback([opts, &dispatch] {
    dispatch.run = [opts] {
      io::DatasetSummary s;
      if (io::csv::looks_like_csv(opts->data)) {
        Diagnostics warnings;
        io::csv::CsvOptions csv_options;
        csv_options.warnings = &warnings;
        s = io::summarize(io::csv::read_csv(opts->data, csv_options));
        std::fputs(render_text(warnings).c_str(), stderr);
        s.files = {opts->data};
      } else {
        exec::Executor executor(opts->threads);
        io::parquet::ReaderOptions ro;
        ro.executor = &executor;
        s = io::summarize(io::parquet::ParquetReader::open(opts->data, ro));
      }
      std::string out = opts->json ? io::to_json(s) : io::to_text(s);
      std::error_code ec;
      if (std::filesystem::is_directory(opts->data, ec)) {
        // A partitioned dataset's parts against its manifest, every byte.
        if (const std::optional<io::Manifest> m = io::read_manifest(opts->data)) {
          io::verify_checksums(opts->data, *m);
          if (!opts->json) {
            out += fmt::format(
                "\nmanifest:    {} parts, rows [{}, {}), every part's CRC-32 verified\n",
                m->parts.size(), m->begin, m->end);
          }
        }
      }
      std::fwrite(out.data(), 1, out.size(), stdout);
      return kExitOk;
    };
  });
}

}  // namespace mountscreen::cli
