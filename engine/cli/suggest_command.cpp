// `screen suggest DATA (--match-included REF.req | --included N) [-o suggested.req]
//        [--limit V | --limit-from REF.req] [--objective switch-over|limit] [--top K]
//        [--terms 1|2] [--holdout H] [--seed S] [--bootstrap B] [--report OUT.html]
//        [--format text|json]`
#include <fmt/format.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "engine/cli/commands.hpp"
#include "engine/cli/discover_options.hpp"
#include "engine/discover/suggest.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/report/discovery_text.hpp"
#include "engine/report/report.hpp"

namespace mountscreen::cli {

namespace {

struct SuggestCliOptions : DiscoverCliOptions {
  std::size_t top = 40;
  int terms = 1;
  double holdout = 0.3;
  std::uint64_t seed = 1;
  int bootstrap = 200;
  std::size_t candidates = 10;
  std::string out;
  std::string report;
};

[[noreturn]] void bad(std::string message, std::string hint) {
  throw_input_error("discover-bad-option", std::move(message), std::move(hint));
}

// The command as a user would retype it, for the written file's comments.
std::string command_line(const SuggestCliOptions& o) {
  std::string c = "screen suggest " + o.data;
  if (!o.inclusion.reference.empty()) c += " --match-included " + o.inclusion.reference;
  if (o.inclusion.included) c += fmt::format(" --included {}", *o.inclusion.included);
  if (o.limit.value) c += fmt::format(" --limit {}", *o.limit.value);
  if (!o.limit.from.empty()) c += " --limit-from " + o.limit.from;
  if (o.limit.percentile != 95.0) c += fmt::format(" --percentile {}", o.limit.percentile);
  if (o.objective != "switch-over") c += " --objective " + o.objective;
  if (o.params) c += " --params";
  if (o.top != 40) c += fmt::format(" --top {}", o.top);
  if (o.terms != 1) c += fmt::format(" --terms {}", o.terms);
  if (o.holdout != 0.3) c += fmt::format(" --holdout {}", o.holdout);
  if (o.seed != 1) c += fmt::format(" --seed {}", o.seed);
  if (!o.out.empty()) c += " -o " + o.out;
  return c;
}

int run(const SuggestCliOptions& opt) {
  if (!(opt.holdout >= 0.0 && opt.holdout < 1.0))
    bad(fmt::format("--holdout {} is outside [0, 1)", opt.holdout), "e.g. --holdout 0.3");
  if (opt.inclusion.fraction)
    bad("suggest takes no --fraction", "give --match-included REF.req or --included N");
  exec::Executor executor(opt.threads);
  const io::Dataset data = io::Dataset::open(opt.data, &executor);
  discover::SuggestRequest req;
  req.target = resolve(data, opt);
  req.params = opt.params;
  req.objective = objective(opt);
  if (req.objective == discover::Objective::limit && std::isnan(req.target.limit))
    bad("--objective limit needs a limit threshold",
        "give --limit V or --limit-from REF.req (or --match-included REF.req)");
  req.top_k = opt.top;
  req.terms = opt.terms;
  req.holdout = opt.holdout;
  req.seed = opt.seed;
  req.bootstrap = opt.bootstrap;
  req.candidates = opt.candidates;
  req.executor = &executor;
  req.command = command_line(opt);
  std::string tmp_dir;
  if (opt.out.empty()) {
    tmp_dir =
        (std::filesystem::temp_directory_path() / fmt::format("screen-suggest-{}", ::getpid()))
            .string();
    std::filesystem::create_directories(tmp_dir);
    req.rule_path = tmp_dir + "/suggested.req";
  } else {
    req.rule_path = opt.out;
  }
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      if (!dir.empty()) std::filesystem::remove_all(dir);
    }
  } cleanup{tmp_dir};
  const discover::SuggestResult r = discover::suggest(data, req);
  if (!opt.report.empty()) {
    report::ReportOptions ro;
    ro.program_version = MOUNTSCREEN_VERSION;
    io::write_file_atomically(opt.report, report::render_discovery_html(r, data, ro));
  }
  const std::string text = opt.format == "json" ? report::render_json(r) : report::render_text(r);
  std::fputs(text.c_str(), stdout);
  return kExitOk;
}

}  // namespace

void add_suggest_command(CLI::App& app, Dispatch& dispatch) {
  auto opt = std::make_shared<SuggestCliOptions>();
  CLI::App* sub = app.add_subcommand("suggest",
                                     "Find the line requirement over a pair of quantities with the "
                                     "lowest RPI (docs/discovery.md)");
  add_discover_options(sub, *opt);
  sub->add_option("-o,--output", opt->out, "Write the winner as a rule file (e.g. suggested.req)");
  sub->add_option("--top", opt->top, "Pair the top K ranked columns (default 40)")
      ->check(CLI::Range(2, 1000));
  sub->add_option("--terms", opt->terms, "1: a line (default); 2: a line and one single limit")
      ->check(CLI::Range(1, 2));
  sub->add_option("--holdout", opt->holdout,
                  "Share of the rows (by id) kept for the check part (default 0.3)");
  sub->add_option("--seed", opt->seed, "Seed of the split and the bootstrap (default 1)");
  sub->add_option("--bootstrap", opt->bootstrap,
                  "Bootstrap resamples for the intervals (default 200; 0: none)")
      ->check(CLI::Range(0, 100000));
  sub->add_option("--candidates", opt->candidates, "Candidates listed (default 10)")
      ->check(CLI::Range(1, 100));
  sub->add_option("--report", opt->report,
                  "Also write an HTML report (ranking, scatterplot, histograms)");
  // Not an option a user gives: its --fraction is refused with a message.
  sub->add_option("--fraction", opt->inclusion.fraction)->group("");
  sub->callback([opt, &dispatch] { dispatch.run = [opt] { return run(*opt); }; });
}

}  // namespace mountscreen::cli
