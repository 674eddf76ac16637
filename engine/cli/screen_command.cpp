// `screen RULES DATA [--limit VALUE | --limit-from REF.req [--percentile P]]
//        [--set [FILE:]NAME=VALUE]... [--format text|json] [--explain OUT.parquet|csv]
//        [--report OUT.html [--scatter X,Y]...]`
// (also `screen run RULES DATA ...`), and
// `screen compare A.req B.req ... DATA [--limit VALUE | --limit-from REF.req] ...`.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "engine/cli/commands.hpp"
#include "engine/cli/one_setup.hpp"
#include "engine/cli/screen_options.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/io/manifest.hpp"
#include "engine/io/table_output.hpp"
#include "engine/report/explain_table.hpp"
#include "engine/report/report.hpp"
#include "engine/report/screen_text.hpp"
#include "engine/screen/request.hpp"

namespace mountscreen::cli {

std::vector<std::map<std::string, double>> parse_sets(const std::vector<std::string>& sets,
                                                      const std::vector<std::string>& files) {
  std::vector<screen::ParamSetting> settings;
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    Diagnostic d;
    d.code = "bad-set";
    d.message = fmt::format("--set '{}' is not NAME=VALUE or FILE:NAME=VALUE", s);
    d.hint = "e.g. --set q=67.3, or --set new.req:q=67.3 for one rule file";
    if (eq == std::string::npos || eq == 0) throw InputError(d);
    double v = 0.0;
    try {
      std::size_t used = 0;
      v = std::stod(s.substr(eq + 1), &used);
      if (used != s.size() - eq - 1) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      d.message = fmt::format("--set '{}': '{}' is not a number", s, s.substr(eq + 1));
      throw InputError(d);
    }
    const std::string lhs = s.substr(0, eq);
    screen::ParamSetting setting{{}, lhs, v, s};
    if (const auto colon = lhs.rfind(':'); colon != std::string::npos) {
      if (colon == 0 || colon + 1 == lhs.size()) throw InputError(d);
      setting.file = lhs.substr(0, colon);
      setting.name = lhs.substr(colon + 1);
    }
    settings.push_back(std::move(setting));
  }
  std::vector<screen::RuleSource> rules;
  for (const auto& f : files) rules.push_back({f, std::nullopt, {}});
  return screen::assign_settings(settings, rules);
}

void add_limit_options(CLI::App* sub, LimitOptions& o) {
  auto* limit = sub->add_option("--limit", o.limit, "Limit threshold of the metric (e.g. 424)");
  sub->add_option("--limit-from", o.limit_from,
                  "Limit = percentile of the metric over the setups REF.req includes")
      ->excludes(limit);
  sub->add_option("--percentile", o.percentile, "Percentile for the limit (default 95)")
      ->check(CLI::Range(0.0, 100.0));
}

io::Dataset open_rank_share(const std::string& path, exec::Executor* executor,
                            Diagnostics* warnings, const dist::Reducer& reducer) {
  if (reducer.size() == 1) return io::Dataset::open(path, executor, warnings);
  const auto ranks = static_cast<std::uint64_t>(reducer.size());
  const auto rank = static_cast<std::uint64_t>(reducer.rank());
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    if (const std::optional<io::Manifest> m = io::read_manifest(path);
        m && m->parts.size() >= ranks) {
      const dist::Range r = dist::part_range(m->parts.size(), ranks, rank);
      return io::Dataset::open(
          path, executor, warnings,
          std::pair{static_cast<std::size_t>(r.begin), static_cast<std::size_t>(r.end)});
    }
  }
  io::Dataset data = io::Dataset::open(path, executor, warnings);
  const dist::Range mine = dist::part_range(data.num_batches(), ranks, rank);
  data.restrict_batches(mine.begin, mine.end - mine.begin);
  return data;
}

namespace {

struct ScreenCliOptions {
  std::vector<std::string> rule_files;  // compare: several; screen: one
  std::string data;
  LimitOptions limit;
  std::vector<std::string> sets;
  std::string format = "text";
  std::string explain;
  std::string report;                // --report OUT.html
  std::vector<std::string> scatter;  // --scatter X,Y (repeatable)
  std::size_t report_max_points = 20000;
  int threads = 0;
};

// `screen RULES SETUP.toml`: the options that need a whole dataset (and compare, whose
// figures are all over a dataset) have nothing to act on.
int run_one_setup(const ScreenCliOptions& opt) {
  std::vector<std::string> unusable;
  if (opt.rule_files.size() > 1) unusable.emplace_back("compare");
  if (opt.limit.limit) unusable.emplace_back("--limit");
  if (!opt.limit.limit_from.empty()) unusable.emplace_back("--limit-from");
  if (!opt.explain.empty()) unusable.emplace_back("--explain");
  if (!opt.report.empty()) unusable.emplace_back("--report");
  if (!opt.scatter.empty()) unusable.emplace_back("--scatter");
  if (!unusable.empty()) {
    Diagnostic d;
    d.code = "needs-dataset";
    d.message =
        fmt::format("{} needs a dataset, and {} is one setup", fmt::join(unusable, ", "), opt.data);
    d.hint = fmt::format("generate one first: screen generate {} -o DATA.parquet{}", opt.data,
                         opt.rule_files.size() > 1
                             ? "; or judge the setup by each rule file: screen RULES SETUP.toml"
                             : "");
    throw InputError(d);
  }
  return screen_one_setup(opt.rule_files.front(), opt.data,
                          parse_sets(opt.sets, opt.rule_files).front(), opt.format == "json");
}

// Under mpirun: the options that need every row in one process.
void refuse_across_ranks(const ScreenCliOptions& opt) {
  std::vector<std::string> unusable;
  if (!opt.explain.empty()) unusable.emplace_back("--explain");
  if (!opt.report.empty()) unusable.emplace_back("--report");
  if (is_setup_file(opt.data)) unusable.emplace_back("a setup file");
  if (unusable.empty()) return;
  Diagnostic d;
  d.code = "mpi-unsupported";
  d.message = fmt::format("{} needs every row in one process, and this run has several ranks",
                          fmt::join(unusable, ", "));
  d.hint = "run the command without mpirun (the counts and thresholds are the same)";
  throw InputError(d);
}

int run(const ScreenCliOptions& opt, bool compare, dist::Reducer& reducer) {
  if (reducer.size() == 1 && is_setup_file(opt.data)) return run_one_setup(opt);
  const bool ranks = reducer.size() > 1;
  exec::Executor executor(opt.threads);
  Diagnostics warnings;
  std::optional<io::Dataset> dataset;
  report::ReportOptions ro;
  screen::Request request;
  // Bad input is bad on every rank alike: settled, so that rank 0 alone prints it.
  reducer.settled([&] {
    if (ranks) refuse_across_ranks(opt);
    if (!opt.explain.empty()) io::table_format(opt.explain, "--explain");  // before any work
    dataset = open_rank_share(opt.data, &executor, &warnings, reducer);
    ro.scatter = report::resolve_scatter(opt.scatter, *dataset);  // before any screening work
    ro.max_points = opt.report_max_points;
    const auto overrides = parse_sets(opt.sets, opt.rule_files);
    for (std::size_t i = 0; i < opt.rule_files.size(); ++i) {
      request.rules.push_back({opt.rule_files[i], std::nullopt, overrides[i]});
    }
  });
  if (reducer.rank() == 0) std::fputs(render_text(warnings).c_str(), stderr);
  io::Dataset& data = *dataset;
  request.reducer = ranks ? &reducer : nullptr;  // one process: exactly the path without MPI
  request.limit = opt.limit.limit;
  if (!opt.limit.limit_from.empty())
    request.limit_from = screen::RuleSource{opt.limit.limit_from, {}, {}};
  request.percentile = opt.limit.percentile;
  request.per_row_detail = !opt.explain.empty();
  request.keep_rows = !opt.explain.empty() || !opt.report.empty();  // both read every row
  request.executor = &executor;
  const screen::Result result = screen::run(request, data);
  const screen::ScreenRun& run = result.run;
  const std::vector<const expr::RuleSet*> ptrs = result.set_pointers();
  if (reducer.rank() != 0) return kExitOk;
  if (!opt.explain.empty()) report::write_explain(opt.explain, ptrs, run, data);
  if (!opt.report.empty()) {
    ro.program_version = MOUNTSCREEN_VERSION;
    io::write_file_atomically(opt.report, report::render_html(run, ptrs, data, ro));
  }
  std::string text;
  if (opt.format == "json")
    text = report::render_json(run.report);
  else
    text = compare ? report::render_compare_text(run.report) : report::render_text(run.report);
  std::fputs(text.c_str(), stdout);
  return kExitOk;
}

void add_common(CLI::App* sub, ScreenCliOptions& o) {
  add_limit_options(sub, o.limit);
  sub->add_option("--explain", o.explain,
                  "Write one row per setup (id, metric, acceptable at the limit and switch-over, "
                  "included, first failing requirement, margins; compare: one column group per "
                  "rule set) to OUT.parquet or OUT.csv");
  sub->add_option("--set", o.sets,
                  "Override a param: NAME=VALUE (every rule file that declares it) or "
                  "FILE:NAME=VALUE (one rule file); repeatable");
  sub->add_option("--format", o.format, "text (default) or json")
      ->check(CLI::IsMember({"text", "json"}));
  sub->add_option("--report", o.report,
                  "Also write a self-contained HTML report (histograms, scatterplots) to OUT.html");
  sub->add_option("--scatter", o.scatter,
                  "Report scatterplot of columns X,Y (repeatable; default: the first requirement's "
                  "two quantities)")
      ->type_name("X,Y")
      ->allow_extra_args(false);
  sub->add_option("--report-max-points", o.report_max_points,
                  "Points per report scatterplot (default 20000)")
      ->check(CLI::PositiveNumber);
  add_threads_option(sub, o.threads);
}

}  // namespace

void add_screen_command(CLI::App& app, Dispatch& dispatch) {
  auto opt = std::make_shared<ScreenCliOptions>();
  opt->rule_files.resize(1);
  CLI::App* sub = app.add_subcommand("run",
                                     "Screen a dataset with a rule file (the default: `screen "
                                     "RULES DATA` = `screen run RULES DATA`)");
  sub->add_option("rules", opt->rule_files[0], "Rule file (.req, see docs/rule-language.md)")
      ->required();
  sub->add_option("data", opt->data,
                  "Dataset (Parquet file, directory of parts, or CSV), or one setup file (.toml)")
      ->required();
  add_common(sub, *opt);
  sub->callback([opt, &dispatch] {
    dispatch.run = [opt, &dispatch] { return run(*opt, false, *dispatch.reducer); };
  });
}

void add_compare_command(CLI::App& app, Dispatch& dispatch) {
  auto opt = std::make_shared<ScreenCliOptions>();
  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* sub = app.add_subcommand(
      "compare", "Compare rule sets on one dataset at one limit threshold (the paper's Table 2)");
  sub->add_option("files", *files, "A.req B.req ... DATA (the last argument is the dataset)")
      ->required()
      ->expected(-3);
  add_common(sub, *opt);
  sub->callback([opt, files, &dispatch] {
    dispatch.run = [opt, files, &dispatch] {
      opt->rule_files.assign(files->begin(), files->end() - 1);
      opt->data = files->back();
      return run(*opt, true, *dispatch.reducer);
    };
  });
}

}  // namespace mountscreen::cli
