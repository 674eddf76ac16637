// `screen rank DATA (--match-included REF.req | --included N | --fraction F)
//        [--limit V | --limit-from REF.req [--percentile P]] [--objective switch-over|limit]
//        [--params] [--top K] [--format text|json]`
// and `screen suggest DATA ...` (suggest_command.cpp): requirement discovery
// (docs/discovery.md).
#include <fmt/format.h>

#include <cstdio>
#include <memory>

#include "engine/cli/commands.hpp"
#include "engine/cli/discover_options.hpp"
#include "engine/discover/rank.hpp"
#include "engine/report/discovery_text.hpp"

namespace mountscreen::cli {

void add_discover_options(CLI::App* sub, DiscoverCliOptions& o) {
  sub->add_option("data", o.data, "Dataset: Parquet file, directory of parts, or CSV")->required();
  sub->add_option("--match-included", o.inclusion.reference, "Include as many setups as REF.req");
  sub->add_option("--included", o.inclusion.included, "Include exactly N setups");
  sub->add_option("--limit", o.limit.value, "Limit threshold of the metric (e.g. 424)");
  sub->add_option("--limit-from", o.limit.from,
                  "Limit = percentile of the metric over the setups REF.req includes (default: the "
                  "--match-included reference)");
  sub->add_option("--percentile", o.limit.percentile, "Percentile for the limit (default 95)")
      ->check(CLI::Range(0.0, 100.0));
  sub->add_option("--metric", o.metric, "Metric column when no rule file names one (default VDV)");
  sub->add_option("--objective", o.objective,
                  "switch-over (default) or limit: the RPI that is minimised")
      ->check(CLI::IsMember({"switch-over", "limit"}));
  sub->add_flag("--params", o.params,
                "Also search the varied mount parameters (stiffness, damping, position)");
  add_threads_option(sub, o.threads);
  sub->add_option("--format", o.format, "text (default) or json")
      ->check(CLI::IsMember({"text", "json"}));
}

discover::Target resolve(const io::Dataset& data, const DiscoverCliOptions& o) {
  if (o.limit.value && !o.limit.from.empty()) {
    Diagnostic d;
    d.code = "discover-bad-option";
    d.message = "--limit and --limit-from both given";
    d.hint = "give one of them";
    throw InputError(std::move(d));
  }
  return discover::resolve_target(data, o.inclusion, o.limit, o.metric);
}

discover::Objective objective(const DiscoverCliOptions& o) {
  return o.objective == "limit" ? discover::Objective::limit : discover::Objective::switch_over;
}

namespace {

struct RankCliOptions : DiscoverCliOptions {
  std::size_t top = 20;
};

int run(const RankCliOptions& opt) {
  exec::Executor executor(opt.threads);
  const io::Dataset data = io::Dataset::open(opt.data, &executor);
  discover::RankRequest req;
  req.target = resolve(data, opt);
  req.params = opt.params;
  req.objective = objective(opt);
  req.executor = &executor;
  if (req.objective == discover::Objective::limit && std::isnan(req.target.limit)) {
    Diagnostic d;
    d.code = "discover-bad-option";
    d.message = "--objective limit needs a limit threshold";
    d.hint = "give --limit V or --limit-from REF.req (or --match-included REF.req)";
    throw InputError(std::move(d));
  }
  const discover::RankResult r = discover::rank(data, req);
  const std::string text =
      opt.format == "json" ? report::render_json(r, opt.top) : report::render_text(r, opt.top);
  std::fputs(text.c_str(), stdout);
  return kExitOk;
}

}  // namespace

void add_rank_command(CLI::App& app, Dispatch& dispatch) {
  auto opt = std::make_shared<RankCliOptions>();
  CLI::App* sub = app.add_subcommand("rank",
                                     "Rank every quantity by the RPI of its best single limit at "
                                     "one inclusion (docs/discovery.md)");
  add_discover_options(sub, *opt);
  sub->add_option("--fraction", opt->inclusion.fraction,
                  "Include this fraction F of the valid setups");
  sub->add_option("--top", opt->top, "Rows of the table (default 20; JSON: entries)")
      ->check(CLI::PositiveNumber);
  sub->callback([opt, &dispatch] { dispatch.run = [opt] { return run(*opt); }; });
}

}  // namespace mountscreen::cli
