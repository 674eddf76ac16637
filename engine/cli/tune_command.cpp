// `screen tune RULES DATA --param q (--min-rpi | --match-switchover REF.req |
//        --match-included REF.req | --included N) [--range LO:HI]
//        [--param m=LO:HI:STEPS] [--set NAME=VALUE]... [--limit V | --limit-from REF.req]`
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <optional>

#include "engine/cli/commands.hpp"
#include "engine/cli/screen_options.hpp"
#include "engine/report/tune_text.hpp"
#include "engine/screen/screening.hpp"
#include "engine/screen/tune.hpp"

namespace mountscreen::cli {

namespace {

struct TuneCliOptions {
  std::string rules, data;
  std::vector<std::string> params;
  bool min_rpi = false;
  std::string match_switchover, match_included;
  std::optional<std::int64_t> included;
  std::string range;
  std::vector<std::string> sets;
  LimitOptions limit;
  std::string format = "text";
  bool write = false;
  int threads = 0;
};

[[noreturn]] void bad(std::string message, std::string hint) {
  throw_input_error("tune-bad-option", std::move(message), std::move(hint));
}

std::vector<double> numbers(const std::string& s, char sep, const std::string& what) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const auto end = s.find(sep, start);
    const std::string part =
        s.substr(start, end == std::string::npos ? std::string::npos : end - start);
    try {
      std::size_t used = 0;
      out.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      bad(fmt::format("{}: '{}' is not a number", what, part),
          "e.g. --range 0:200 or --param m=1000:1500:11");
    }
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

// The tune's settings from the options; InputError tune-bad-option.
screen::TuneSpec tune_spec(const TuneCliOptions& opt) {
  screen::TuneSpec spec;
  spec.rules = {opt.rules, std::nullopt, parse_sets(opt.sets, {opt.rules}).front()};
  for (const auto& p : opt.params) {
    const auto eq = p.find('=');
    if (eq == std::string::npos) {
      if (!spec.param.empty())
        bad("two params to solve", "scan one of them: --param m=LO:HI:STEPS --param q");
      spec.param = p;
      continue;
    }
    const auto v = numbers(p.substr(eq + 1), ':', "--param " + p);
    if (v.size() != 3 || v[2] < 1)
      bad(fmt::format("--param '{}' is not NAME=LO:HI:STEPS", p), "e.g. --param m=1000:1500:11");
    if (spec.scan_param) bad("only one param can be scanned", "give one --param NAME=LO:HI:STEPS");
    spec.scan_param = p.substr(0, eq);
    spec.scan_lo = v[0];
    spec.scan_hi = v[1];
    spec.scan_steps = static_cast<int>(v[2]);
  }
  if (spec.param.empty()) bad("no param to solve", "name it: --param q");
  if (!opt.range.empty()) {
    const auto v = numbers(opt.range, ':', "--range");
    if (v.size() != 2 || !(v[0] <= v[1]))
      bad(fmt::format("--range '{}' is not LO:HI with LO <= HI", opt.range), "e.g. --range 0:200");
    spec.range = std::pair{v[0], v[1]};
  }
  const int goals = (opt.min_rpi ? 1 : 0) + (!opt.match_switchover.empty() ? 1 : 0) +
                    (!opt.match_included.empty() ? 1 : 0) + (opt.included ? 1 : 0);
  if (goals != 1) {
    bad("give exactly one goal",
        "--min-rpi, --match-switchover REF.req, --match-included REF.req or --included N");
  }
  if (opt.min_rpi) {
    spec.goal.kind = screen::TuneGoal::Kind::min_rpi;
  } else if (opt.included) {
    spec.goal.included = *opt.included;
    spec.goal.asked = fmt::format("--included {}", *opt.included);
  } else {
    const bool included = !opt.match_included.empty();
    spec.goal.match =
        screen::RuleSource{included ? opt.match_included : opt.match_switchover, {}, {}};
    spec.goal.asked = included ? "--match-included" : "--match-switchover";
  }
  spec.limit = opt.limit.limit;
  spec.percentile = opt.limit.percentile;
  if (!opt.limit.limit_from.empty())
    spec.limit_from = screen::RuleSource{opt.limit.limit_from, {}, {}};
  return spec;
}

// Under mpirun every rank tunes on its share of the row groups (TuneSpec::reducer);
// rank 0 prints the result and writes the rule file.
int run(const TuneCliOptions& opt, dist::Reducer& reducer) {
  exec::Executor executor(opt.threads);
  Diagnostics warnings;
  std::optional<io::Dataset> dataset;
  screen::TuneSpec spec;
  // Bad input is bad on every rank alike: settled, so that rank 0 alone prints it.
  reducer.settled([&] {
    spec = tune_spec(opt);
    dataset = open_rank_share(opt.data, &executor, &warnings, reducer);
  });
  if (reducer.rank() == 0) std::fputs(render_text(warnings).c_str(), stderr);
  io::Dataset& data = *dataset;
  spec.executor = &executor;
  spec.reducer = &reducer;
  screen::TuneResult r;
  reducer.settled([&] { r = screen::tune(spec, data); });
  if (reducer.rank() != 0) return r.best.achieved ? kExitOk : kExitFailure;
  if (opt.write && r.best.achieved) {
    std::map<std::string, double> values = {{spec.param, r.best.params.at(spec.param)}};
    if (spec.scan_param) values[*spec.scan_param] = r.best.params.at(*spec.scan_param);
    screen::write_params(opt.rules, values);
  }
  const std::string text = opt.format == "json" ? report::render_json(r) : report::render_text(r);
  std::fputs(text.c_str(), stdout);
  return r.best.achieved ? kExitOk : kExitFailure;
}

}  // namespace

void add_tune_command(CLI::App& app, Dispatch& dispatch) {
  auto opt = std::make_shared<TuneCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "tune", "Find the value of a param (e.g. q) that meets a goal, exactly on the data");
  sub->add_option("rules", opt->rules, "Rule file (.req)")->required();
  sub->add_option("data", opt->data, "Dataset (Parquet or CSV)")->required();
  sub->add_option("--param", opt->params, "Param to solve (q), or to scan (m=LO:HI:STEPS)")
      ->required();
  sub->add_flag("--min-rpi", opt->min_rpi, "Minimise the RPI at the limit threshold");
  sub->add_option("--match-switchover", opt->match_switchover,
                  "Share REF.req's switch-over threshold");
  sub->add_option("--match-included", opt->match_included, "Include as many setups as REF.req");
  sub->add_option("--included", opt->included, "Include exactly N setups");
  sub->add_option("--range", opt->range, "Search the param in LO:HI");
  sub->add_option("--set", opt->sets, "Override another param: NAME=VALUE (repeatable)");
  add_limit_options(sub, opt->limit);
  sub->add_option("--format", opt->format, "text (default) or json")
      ->check(CLI::IsMember({"text", "json"}));
  sub->add_flag("--write", opt->write,
                "Write the tuned value(s) into the rule file's param lines, keeping comments");
  add_threads_option(sub, opt->threads);
  sub->callback([opt, &dispatch] {
    dispatch.run = [opt, &dispatch] { return run(*opt, *dispatch.reducer); };
  });
}

}  // namespace mountscreen::cli
