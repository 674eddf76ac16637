// `screen RULES DATA [--limit VALUE | --limit-from REF.req [--percentile P]]
//        [--set NAME=VALUE]... [--format text|json] [--explain OUT.parquet|csv]
//        [--report OUT.html [--scatter X,Y]...]`
// (also `screen run RULES DATA ...`), and
// `screen compare A.req B.req ... DATA [--limit VALUE | --limit-from REF.req] ...`.
#include <fmt/format.h>

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/cli/commands.hpp"
#include "engine/cli/screen_options.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/report/report.hpp"
#include "engine/screen/screening.hpp"

namespace mountscreen::cli {

std::map<std::string, double> parse_sets(const std::vector<std::string>& sets) {
  std::map<std::string, double> out;
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    Diagnostic d;
    d.code = "bad-set";
    d.message = fmt::format("--set '{}' is not NAME=VALUE", s);
    d.hint = "e.g. --set q=67.3";
    if (eq == std::string::npos || eq == 0) throw InputError(d);
    try {
      std::size_t used = 0;
      const double v = std::stod(s.substr(eq + 1), &used);
      if (used != s.size() - eq - 1) throw std::invalid_argument("trailing");
      out[s.substr(0, eq)] = v;
    } catch (const std::exception&) {
      d.message = fmt::format("--set '{}': '{}' is not a number", s, s.substr(eq + 1));
      throw InputError(d);
    }
  }
  return out;
}

void add_limit_options(CLI::App* sub, LimitOptions& o) {
  auto* limit = sub->add_option("--limit", o.limit, "Limit threshold of the metric (e.g. 424)");
  sub->add_option("--limit-from", o.limit_from,
                  "Limit = percentile of the metric over the setups REF.req includes")
      ->excludes(limit);
  sub->add_option("--percentile", o.percentile, "Percentile for the limit (default 95)")
      ->check(CLI::Range(0.0, 100.0));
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

int run(const ScreenCliOptions& opt, bool compare) {
  exec::Executor executor(opt.threads);
  const screen::Dataset data = screen::Dataset::open(opt.data, &executor);
  report::ReportOptions ro;  // --scatter is checked against the columns before any screening work
  ro.scatter = report::resolve_scatter(opt.scatter, data);
  ro.max_points = opt.report_max_points;
  expr::BindOptions bo;
  bo.overrides = parse_sets(opt.sets);
  std::vector<expr::RuleSet> sets;
  for (const auto& f : opt.rule_files) sets.push_back(screen::load_rules(f, data, bo));
  std::optional<expr::RuleSet> ref;
  if (!opt.limit.limit_from.empty()) ref = screen::load_rules(opt.limit.limit_from, data);
  for (const auto& s : sets) {
    if (s.metric != sets.front().metric) {
      Diagnostic d;
      d.code = "metric-mismatch";
      d.span.file = s.path;
      d.message = fmt::format("{} uses metric {}, {} uses {}", s.path, s.metric, sets.front().path,
                              sets.front().metric);
      d.hint = "rule sets compared together must share one metric";
      throw InputError(d);
    }
  }
  screen::LimitSpec ls;
  ls.value = opt.limit.limit;
  ls.reference = ref ? &*ref : nullptr;
  ls.percentile = opt.limit.percentile;
  std::vector<const expr::RuleSet*> ptrs;
  for (const auto& s : sets) ptrs.push_back(&s);
  screen::ScreenOptions so;
  so.per_row_detail = !opt.explain.empty();
  so.executor = &executor;
  so.keep_rows = !opt.explain.empty() || !opt.report.empty();  // both read every row
  const screen::ScreenRun run = screen::run_screen(ptrs, data, ls, so);
  if (!opt.explain.empty())
    screen::write_explain(opt.explain, sets.front(), run.rows.front(), data);
  if (!opt.report.empty()) {
    ro.program_version = MOUNTSCREEN_VERSION;
    io::write_file_atomically(opt.report, report::render_html(run, ptrs, data, ro));
  }
  std::string text;
  if (opt.format == "json")
    text = screen::render_json(run.report);
  else
    text = compare ? screen::render_compare_text(run.report) : screen::render_text(run.report);
  std::fputs(text.c_str(), stdout);
  return kExitOk;
}

void add_common(CLI::App* sub, ScreenCliOptions& o) {
  add_limit_options(sub, o.limit);
  sub->add_option("--set", o.sets, "Override a param: NAME=VALUE (repeatable)");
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
  sub->add_option("data", opt->data, "Dataset: Parquet file, directory of parts, or CSV")
      ->required();
  add_common(sub, *opt);
  sub->add_option("--explain", opt->explain,
                  "Write one row per setup (id, included, first failing requirement, margins) to "
                  "OUT.parquet or OUT.csv");
  sub->callback([opt, &dispatch] { dispatch.run = [opt] { return run(*opt, false); }; });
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
    dispatch.run = [opt, files] {
      opt->rule_files.assign(files->begin(), files->end() - 1);
      opt->data = files->back();
      return run(*opt, true);
    };
  });
}

}  // namespace mountscreen::cli
