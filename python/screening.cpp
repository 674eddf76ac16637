// screen, compare, tune, rank, suggest for Python: the Request the CLI builds from its
// options, built from keyword arguments, run by the same entry points, and the result
// rendered by the CLI's own JSON renderers (engine/report) and parsed by Python's
// json, so that a result is the dict `--format json` prints, whatever the data's form.
#include "python/screening.hpp"

#include <fmt/format.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "engine/discover/rank.hpp"
#include "engine/discover/suggest.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/report/discovery_text.hpp"
#include "engine/report/explain_table.hpp"
#include "engine/report/report.hpp"
#include "engine/report/screen_text.hpp"
#include "engine/report/tune_text.hpp"
#include "engine/screen/request.hpp"
#include "engine/screen/tune.hpp"
#include "python/arguments.hpp"
#include "python/arrays.hpp"
#include "python/errors.hpp"
#include "python/interrupt.hpp"
#include "python/temporary_directory.hpp"

namespace mountscreen::python {

namespace py = pybind11;

namespace {

py::object parse_json(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

std::optional<screen::RuleSource> optional_rules(py::handle value, std::string_view name) {
  if (value.is_none()) return std::nullopt;
  return rule_argument(value, fmt::format("<{}>", name), name);
}

// `screen --report OUT.html [--scatter X,Y]... [--report-max-points N]`, as keyword
// arguments: report= (a path; None: no report), scatter= and report_max_points=.
struct ReportArguments {
  std::string path;  // empty: none
  std::vector<std::string> scatter;
  std::size_t max_points = 20000;
};

ReportArguments report_arguments(py::handle report, std::optional<std::vector<std::string>> scatter,
                                 std::int64_t max_points) {
  ReportArguments r;
  if (!report.is_none()) r.path = path_argument(report, "report");
  r.scatter = scatter.value_or(std::vector<std::string>{});
  if (r.path.empty() && !r.scatter.empty()) {
    throw_input_error("report-bad-option", "scatter= draws in the HTML report, and none is asked",
                      "add report=\"OUT.html\"");
  }
  if (max_points < 1) {
    throw_input_error("report-bad-option",
                      fmt::format("report_max_points {} is not a positive count", max_points),
                      "e.g. report_max_points=20000 (the default)");
  }
  r.max_points = static_cast<std::size_t>(max_points);
  return r;
}

py::dict run_screening(std::vector<screen::RuleSource> rules, py::handle data_arg,
                       std::optional<double> limit, py::handle limit_from, double percentile,
                       py::handle sets, bool explain, const ReportArguments& report,
                       std::optional<int> threads) {
  apply_sets(sets, rules);
  const DataArgument data_source = data_argument(data_arg);
  screen::Request request;
  request.rules = std::move(rules);
  request.limit = limit;
  request.limit_from = optional_rules(limit_from, "limit_from");
  request.percentile = percentile;
  request.per_row_detail = explain;
  request.keep_rows = explain || !report.path.empty();  // both need every row
  Diagnostics warnings;
  std::string json;
  std::optional<io::Table> rows;
  exec::Executor executor(threads.value_or(0));
  run_interruptible(executor, [&] {
    request.executor = &executor;
    const io::Dataset data = data_source.open(&executor, &warnings);
    report::ReportOptions ro;
    if (!report.path.empty()) {
      ro.scatter = report::resolve_scatter(report.scatter, data);  // before any screening
      ro.max_points = report.max_points;
      ro.program_version = MOUNTSCREEN_VERSION;
    }
    const screen::Result result = screen::run(request, data);
    json = report::render_json(result.run.report);
    if (explain) rows.emplace(report::explain_table(result.set_pointers(), result.run, data));
    if (!report.path.empty()) {
      io::write_file_atomically(report.path,
                                report::render_html(result.run, result.set_pointers(), data, ro));
    }
  });
  warn(warnings);
  py::dict out = parse_json(json);
  if (rows) out["rows"] = table_to_python(std::move(*rows));
  return out;
}

py::dict screen_one(py::handle rules, py::handle data, std::optional<double> limit,
                    py::handle limit_from, double percentile, py::handle sets, bool explain,
                    py::handle report, std::optional<std::vector<std::string>> scatter,
                    std::int64_t report_max_points, std::optional<int> threads) {
  const ReportArguments r = report_arguments(report, std::move(scatter), report_max_points);
  return run_screening({rule_argument(rules, "<rules>", "rules")}, data, limit, limit_from,
                       percentile, sets, explain, r, threads);
}

py::dict compare(const py::sequence& rules, py::handle data, std::optional<double> limit,
                 py::handle limit_from, double percentile, py::handle sets, bool explain,
                 py::handle report, std::optional<std::vector<std::string>> scatter,
                 std::int64_t report_max_points, std::optional<int> threads) {
  const ReportArguments r = report_arguments(report, std::move(scatter), report_max_points);
  if (py::isinstance<py::str>(rules)) throw py::type_error("compare: rules is a list of rule sets");
  std::vector<screen::RuleSource> sources;
  for (std::size_t i = 0; i < rules.size(); ++i) {
    sources.push_back(rule_argument(rules[i], fmt::format("<rules {}>", i + 1), "rules"));
  }
  return run_screening(std::move(sources), data, limit, limit_from, percentile, sets, explain, r,
                       threads);
}

[[noreturn]] void bad_tune(std::string message, std::string hint) {
  throw_input_error("tune-bad-option", std::move(message), std::move(hint));
}

py::dict tune(py::handle rules, py::handle data_arg, const std::string& param, bool min_rpi,
              py::handle match_switchover, py::handle match_included,
              std::optional<std::int64_t> included, std::optional<std::pair<double, double>> range,
              std::optional<std::tuple<std::string, double, double, int>> scan, py::handle sets,
              std::optional<double> limit, py::handle limit_from, double percentile,
              std::optional<int> threads) {
  screen::TuneSpec spec;
  std::vector<screen::RuleSource> sources{rule_argument(rules, "<rules>", "rules")};
  apply_sets(sets, sources);
  spec.rules = std::move(sources.front());
  spec.param = param;
  if (range) {
    if (!(range->first <= range->second)) {
      bad_tune(
          fmt::format("range ({}, {}) is not (LO, HI) with LO <= HI", range->first, range->second),
          "e.g. range=(0, 200)");
    }
    spec.range = range;
  }
  if (scan) {
    const auto& [name, lo, hi, steps] = *scan;
    if (steps < 1) bad_tune("scan needs at least one step", "e.g. scan=(\"m\", 1000, 1500, 11)");
    spec.scan_param = name;
    spec.scan_lo = lo;
    spec.scan_hi = hi;
    spec.scan_steps = steps;
  }
  const int goals = (min_rpi ? 1 : 0) + (match_switchover.is_none() ? 0 : 1) +
                    (match_included.is_none() ? 0 : 1) + (included ? 1 : 0);
  if (goals != 1) {
    bad_tune("give exactly one goal",
             "min_rpi=True, match_switchover=REF, match_included=REF or included=N");
  }
  if (min_rpi) {
    spec.goal.kind = screen::TuneGoal::Kind::min_rpi;
  } else if (included) {
    spec.goal.included = *included;
    spec.goal.asked = fmt::format("included={}", *included);
  } else {
    const bool by_inclusion = !match_included.is_none();
    spec.goal.match = rule_argument(by_inclusion ? match_included : match_switchover, "<reference>",
                                    by_inclusion ? "match_included" : "match_switchover");
    spec.goal.asked = by_inclusion ? "match_included" : "match_switchover";
  }
  spec.limit = limit;
  spec.limit_from = optional_rules(limit_from, "limit_from");
  spec.percentile = percentile;
  const DataArgument data_source = data_argument(data_arg);
  Diagnostics warnings;
  std::string json;
  exec::Executor executor(threads.value_or(0));
  run_interruptible(executor, [&] {
    spec.executor = &executor;
    const io::Dataset data = data_source.open(&executor, &warnings);
    json = report::render_json(screen::tune(spec, data));
  });
  warn(warnings);
  return parse_json(json);
}

// The CLI's discovery options (engine/cli/discover_options.hpp), as keyword arguments.
struct DiscoverArguments {
  discover::Inclusion inclusion;
  discover::LimitChoice limit;
  std::string metric;
  discover::Objective objective = discover::Objective::switch_over;
  bool params = false;
};

DiscoverArguments discover_arguments(py::handle match_included,
                                     std::optional<std::int64_t> included,
                                     std::optional<double> fraction, std::optional<double> limit,
                                     py::handle limit_from, double percentile,
                                     const std::string& metric, const std::string& objective,
                                     bool params) {
  DiscoverArguments a;
  if (!match_included.is_none())
    a.inclusion.reference = path_argument(match_included, "match_included");
  a.inclusion.included = included;
  a.inclusion.fraction = fraction;
  a.limit.value = limit;
  if (!limit_from.is_none()) a.limit.from = path_argument(limit_from, "limit_from");
  a.limit.percentile = percentile;
  a.metric = metric;
  if (objective != "switch-over" && objective != "limit") {
    Diagnostic d;
    d.code = "discover-bad-option";
    d.message = fmt::format("objective '{}' is neither switch-over nor limit", objective);
    d.hint = "objective=\"switch-over\" (the default) or objective=\"limit\"";
    throw InputError(std::move(d));
  }
  a.objective =
      objective == "limit" ? discover::Objective::limit : discover::Objective::switch_over;
  a.params = params;
  return a;
}

// Runs `search(data, request)` without the GIL, the request's target, params, objective
// and executor filled from `a` as the CLI fills them; returns the JSON it renders, parsed.
template <class Request, class Search>
py::dict run_discovery(py::handle data_arg, const DiscoverArguments& a, std::optional<int> threads,
                       Request request, Search&& search) {
  const DataArgument data_source = data_argument(data_arg);
  std::string json;
  exec::Executor executor(threads.value_or(0));
  run_interruptible(executor, [&] {
    const io::Dataset data = data_source.open(&executor, nullptr);
    request.target = discover::resolve_target(data, a.inclusion, a.limit, a.metric);
    request.params = a.params;
    request.objective = a.objective;
    request.executor = &executor;
    json = search(data, request);
  });
  return parse_json(json);
}

py::dict rank(py::handle data_arg, py::handle match_included, std::optional<std::int64_t> included,
              std::optional<double> fraction, std::optional<double> limit, py::handle limit_from,
              double percentile, const std::string& metric, const std::string& objective,
              bool params, std::size_t top, std::optional<int> threads) {
  const DiscoverArguments a = discover_arguments(match_included, included, fraction, limit,
                                                 limit_from, percentile, metric, objective, params);
  return run_discovery(data_arg, a, threads, discover::RankRequest{},
                       [&](const io::Dataset& data, const discover::RankRequest& req) {
                         return report::render_json(discover::rank(data, req), top);
                       });
}

py::dict suggest(py::handle data_arg, py::handle match_included,
                 std::optional<std::int64_t> included, std::optional<double> limit,
                 py::handle limit_from, double percentile, const std::string& metric,
                 const std::string& objective, bool params, std::size_t top, int terms,
                 double holdout, std::uint64_t seed, int bootstrap, std::size_t candidates,
                 py::handle out, std::optional<int> threads) {
  const DiscoverArguments a = discover_arguments(match_included, included, std::nullopt, limit,
                                                 limit_from, percentile, metric, objective, params);
  if (!(holdout >= 0.0 && holdout < 1.0)) {
    Diagnostic d;
    d.code = "discover-bad-option";
    d.message = fmt::format("holdout {} is outside [0, 1)", holdout);
    d.hint = "e.g. holdout=0.3";
    throw InputError(std::move(d));
  }
  const std::string out_path = out.is_none() ? std::string() : path_argument(out, "out");
  discover::SuggestRequest request;
  request.top_k = top;
  request.terms = terms;
  request.holdout = holdout;
  request.seed = seed;
  request.bootstrap = bootstrap;
  request.candidates = candidates;
  return run_discovery(data_arg, a, threads, std::move(request),
                       [&](const io::Dataset& data, discover::SuggestRequest& req) {
                         req.command = "mountscreen.suggest(" + data.path() + ", ...)";
                         // Without out=, the winner is written where it is removed after.
                         std::optional<TemporaryDirectory> dir;
                         if (out_path.empty()) dir.emplace();
                         req.rule_path = out_path.empty() ? dir->file("suggested.req") : out_path;
                         return report::render_json(discover::suggest(data, req));
                       });
}

}  // namespace

void register_screening(py::module_& m) {
  m.def("screen", &screen_one, py::arg("rules"), py::arg("data"), py::kw_only(),
        py::arg("limit") = py::none(), py::arg("limit_from") = py::none(),
        py::arg("percentile") = 95.0, py::arg("sets") = py::none(), py::arg("explain") = false,
        py::arg("report") = py::none(), py::arg("scatter") = py::none(),
        py::arg("report_max_points") = 20000, py::arg("threads") = py::none(),
        "Screens a dataset with a rule set: the dict `screen RULES DATA --format json` prints; "
        "explain=True adds 'rows', the --explain table as arrays; report='OUT.html' also writes "
        "the HTML report (scatter=['X,Y', ...] its planes, report_max_points its points).");
  m.def("compare", &compare, py::arg("rules"), py::arg("data"), py::kw_only(),
        py::arg("limit") = py::none(), py::arg("limit_from") = py::none(),
        py::arg("percentile") = 95.0, py::arg("sets") = py::none(), py::arg("explain") = false,
        py::arg("report") = py::none(), py::arg("scatter") = py::none(),
        py::arg("report_max_points") = 20000, py::arg("threads") = py::none(),
        "Compares rule sets (a list) on one dataset: the dict `screen compare ... --format json` "
        "prints.");
  m.def("tune", &tune, py::arg("rules"), py::arg("data"), py::arg("param"), py::kw_only(),
        py::arg("min_rpi") = false, py::arg("match_switchover") = py::none(),
        py::arg("match_included") = py::none(), py::arg("included") = py::none(),
        py::arg("range") = py::none(), py::arg("scan") = py::none(), py::arg("sets") = py::none(),
        py::arg("limit") = py::none(), py::arg("limit_from") = py::none(),
        py::arg("percentile") = 95.0, py::arg("threads") = py::none(),
        "Finds the value of a param that meets one goal: the dict `screen tune --format json` "
        "prints.");
  m.def("rank", &rank, py::arg("data"), py::kw_only(), py::arg("match_included") = py::none(),
        py::arg("included") = py::none(), py::arg("fraction") = py::none(),
        py::arg("limit") = py::none(), py::arg("limit_from") = py::none(),
        py::arg("percentile") = 95.0, py::arg("metric") = "VDV",
        py::arg("objective") = "switch-over", py::arg("params") = false, py::arg("top") = 20,
        py::arg("threads") = py::none(),
        "Ranks every quantity by its best single limit: the dict `screen rank --format json` "
        "prints.");
  m.def("suggest", &suggest, py::arg("data"), py::kw_only(), py::arg("match_included") = py::none(),
        py::arg("included") = py::none(), py::arg("limit") = py::none(),
        py::arg("limit_from") = py::none(), py::arg("percentile") = 95.0, py::arg("metric") = "VDV",
        py::arg("objective") = "switch-over", py::arg("params") = false, py::arg("top") = 40,
        py::arg("terms") = 1, py::arg("holdout") = 0.3, py::arg("seed") = 1,
        py::arg("bootstrap") = 200, py::arg("candidates") = 10, py::arg("out") = py::none(),
        py::arg("threads") = py::none(),
        "Searches a line requirement over pairs of quantities, checked on held-out rows: the dict "
        "`screen suggest --format json` prints; out= also writes the winner as a rule file.");
}

}  // namespace mountscreen::python
