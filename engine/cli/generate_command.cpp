// `screen generate SETUP.toml [-n N] [--seed S] [--method M] [-o OUT.parquet|OUT.csv|OUT/]
//                  [--parts K] [--threads T] [--rows B:E] [--compression C]
//                  [--row-group-size R] [--quiet]`
// With --parts, under mpirun/srun, or when OUT ends in '/' or is a directory, OUT is
// the directory of a partitioned dataset (engine/generate/parts.hpp).
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "engine/cli/commands.hpp"
#include "engine/dist/launch.hpp"
#include "engine/generate/generator.hpp"
#include "engine/generate/parts.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/io/table_output.hpp"
#include "engine/model/setup_file.hpp"

namespace mountscreen::cli {

namespace {

struct GenerateCliOptions {
  std::string setup_path;
  std::string output;
  std::optional<std::uint64_t> n;
  std::optional<std::uint64_t> seed;
  std::string method;
  std::string rows;
  std::uint64_t parts = 0;  // 0: one file, or one part per rank under mpirun
  int threads = 0;
  std::string compression = "zstd";
  std::size_t row_group_rows = 32 * 1024;
  bool quiet = false;
};

Diagnostic usage_error(std::string message, std::string hint) {
  Diagnostic d;
  d.code = "generate-bad-option";
  d.message = std::move(message);
  d.hint = std::move(hint);
  return d;
}

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled), start_(Clock::now()), last_(start_) {}
  void update(std::uint64_t done, std::uint64_t total) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    constexpr int kWidth = 30;
    const int filled =
        static_cast<int>(kWidth * static_cast<double>(done) / static_cast<double>(total));
    fmt::print(stderr, "\r[{:=<{}}{:<{}}] {}/{}  {:.0f} setups/s  ETA {:.1f} s   ", "", filled, "",
               kWidth - filled, done, total, rate, eta);
    if (done == total) fmt::print(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_;
  Clock::time_point start_, last_;
};

// Defined below `run`, which hands partitioned output to it.
int run_parts(const GenerateCliOptions& opt, const Setup& setup, const SamplingSpec& spec,
              const generate::Options& g, const std::string& out, dist::Reducer& reducer);

void print_counts(const generate::Summary& s) {
  for (int st = 0; st < kStatusCount; ++st) {
    if (s.rows_by_status[st] > 0 || st == 0) {
      fmt::print("  {:<16} {}\n", to_string(static_cast<Status>(st)), s.rows_by_status[st]);
    }
  }
  fmt::print("  time {:.2f} s, {:.0f} setups/s\n", s.seconds,
             s.seconds > 0 ? static_cast<double>(s.rows) / s.seconds : 0.0);
}

int run(const GenerateCliOptions& opt, dist::Reducer& reducer) {
  const bool first_rank = reducer.rank() == 0;
  Setup setup;
  SamplingSpec spec;
  generate::Options g;
  // Bad input fails on every rank alike: settled, so that rank 0 alone prints it.
  reducer.settled([&] {
    setup = load_setup_file(opt.setup_path);
    spec = generate::with_overrides(setup.sampling, {opt.n, opt.seed, opt.method});
    g.end = spec.n;
    if (!opt.rows.empty()) {
      const auto colon = opt.rows.find(':');
      try {
        if (colon == std::string::npos) throw std::invalid_argument("no colon");
        g.begin = std::stoull(opt.rows.substr(0, colon));
        g.end = std::stoull(opt.rows.substr(colon + 1));
      } catch (const std::exception&) {
        throw InputError(
            usage_error(fmt::format("--rows '{}' is not BEGIN:END", opt.rows),
                        "e.g. --rows 0:50000 writes the first 50000 setups of the design"));
      }
    }
  });
  if (!opt.quiet && first_rank) {
    std::fputs(mountscreen::render_text(setup.warnings, setup.source_text).c_str(), stderr);
  }
  exec::Executor executor(opt.threads);
  g.executor = &executor;
  g.row_group_rows = opt.row_group_rows;
  g.compression = opt.compression == "snappy" ? io::parquet::Compression::snappy
                  : opt.compression == "none" ? io::parquet::Compression::none
                                              : io::parquet::Compression::zstd;
  g.program_version = MOUNTSCREEN_VERSION;
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  ProgressBar bar(tty && !opt.quiet && first_rank);
  g.progress = [&](std::uint64_t done, std::uint64_t total) { bar.update(done, total); };

  std::string out = opt.output;
  if (out.empty())
    out = std::filesystem::path(opt.setup_path).replace_extension(".parquet").string();
  if (spec.method == SamplingMethod::sobol && (spec.n & (spec.n - 1)) != 0 && !opt.quiet &&
      first_rank) {
    std::uint64_t p = 1;
    while (p < spec.n) p <<= 1;
    fmt::print(stderr,
               "warning: Sobol points keep their balance properties only for n a power of two "
               "(n = {}; try {} or {})\n",
               spec.n, p >> 1, p);
  }
  // Partitioned: asked for, run by a launcher (even one rank), or into a directory.
  std::error_code ec;
  if (opt.parts > 0 || reducer.size() > 1 || dist::launcher_size() || out.ends_with('/') ||
      std::filesystem::is_directory(out, ec)) {
    return run_parts(opt, setup, spec, g, out, reducer);
  }
  // CSV: the Parquet dataset is generated beside the target, then copied into it.
  const bool csv = io::table_format(out, "-o") == io::TableFormat::csv;
  const std::string dataset = csv ? io::intermediate_path(out, "generated.parquet") : out;

  // Ctrl-C, SIGTERM and SIGHUP end the program and remove the temporary (main.cpp).
  const generate::Summary s = generate::generate(setup, spec, dataset, g);
  if (csv) io::copy_parquet_as_csv(dataset, out);

  if (!opt.quiet) {
    fmt::print("wrote {} ({} [{}, {}) of {} {} setups, seed {}; {})\n", out,
               count_of(s.rows, "row"), g.begin, g.end, spec.n, to_string(spec.method), spec.seed,
               count_of(static_cast<std::uint64_t>(s.threads), "thread"));
    print_counts(s);
  }
  return kExitOk;
}

int run_parts(const GenerateCliOptions& opt, const Setup& setup, const SamplingSpec& spec,
              const generate::Options& g, const std::string& out, dist::Reducer& reducer) {
  reducer.settled([&] {
    if (out.ends_with(".csv")) {
      throw InputError(usage_error(
          fmt::format(
              "a partitioned dataset is a directory of Parquet parts, not the CSV file '{}'", out),
          "give -o DIRECTORY (convert the dataset to CSV afterwards with `screen convert DIRECTORY "
          "OUT.csv`)"));
    }
    std::error_code ec;
    if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec)) {
      throw InputError(
          usage_error(fmt::format("'{}' is a file; a partitioned dataset is a directory", out),
                      "give -o a directory that does not exist yet or holds a dataset"));
    }
  });
  generate::PartsOptions p;
  p.parts = opt.parts;
  p.provenance = {{"version", MOUNTSCREEN_VERSION}};
  const generate::PartsSummary s = generate::generate_parts(setup, spec, out, g, p, reducer);
  if (!opt.quiet && reducer.rank() == 0) {
    fmt::print("wrote {} ({}, {} [{}, {}) of {} {} setups, seed {}; {})\n", out,
               count_of(s.parts, "part"), count_of(s.total.rows, "row"), g.begin,
               g.end == 0 ? spec.n : g.end, spec.n, to_string(spec.method), spec.seed,
               reducer.size() > 1
                   ? count_of(static_cast<std::uint64_t>(reducer.size()), "rank")
                   : count_of(static_cast<std::uint64_t>(s.total.threads), "thread"));
    print_counts(s.total);
  }
  return kExitOk;
}

}  // namespace

void add_generate_command(CLI::App& app, Dispatch& dispatch) {
  auto opt = std::make_shared<GenerateCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "generate", "Sample setups around a nominal design, analyse each, write a Parquet dataset");
  sub->add_option("setup", opt->setup_path, "Setup file with an optional [sampling] table")
      ->required();
  sub->add_option("-o,--output", opt->output,
                  "Output file, OUT.parquet or OUT.csv, or with --parts the directory OUT "
                  "(default: SETUP with .parquet)");
  sub->add_option("-n", opt->n, "Number of setups in the design (overrides [sampling] n)");
  sub->add_option("--seed", opt->seed, "Seed (overrides [sampling] seed)");
  sub->add_option("--method", opt->method, "mc, lhs or sobol (overrides [sampling] method)")
      ->check(CLI::IsMember({"mc", "lhs", "sobol"}));
  sub->add_option("--rows", opt->rows, "Write only rows BEGIN:END of the design (for pieces)");
  sub->add_option("--parts", opt->parts,
                  "Write a partitioned dataset: OUT is a directory of K part files and a manifest "
                  "(default under mpirun: one part per rank)")
      ->check(CLI::PositiveNumber);
  add_threads_option(sub, opt->threads);
  sub->add_option("--compression", opt->compression, "zstd (default), snappy or none")
      ->check(CLI::IsMember({"zstd", "snappy", "none"}));
  sub->add_option("--row-group-size", opt->row_group_rows,
                  "Rows per Parquet row group (default 32768)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("-q,--quiet", opt->quiet, "No progress bar, warnings or summary");
  sub->callback([opt, &dispatch] {
    dispatch.run = [opt, &dispatch] { return run(*opt, *dispatch.reducer); };
  });
}

}  // namespace mountscreen::cli
