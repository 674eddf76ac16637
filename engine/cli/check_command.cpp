// `screen check RULES [DATA]`: parse (and, with a dataset, bind) a rule file without
// screening; prints what the rule set reads, or its diagnostics. With a setup file
// (.toml) instead of a dataset: the rule set judged on that setup (one_setup.hpp).
#include <fmt/format.h>

#include <cstdio>
#include <memory>

#include "engine/cli/commands.hpp"
#include "engine/cli/one_setup.hpp"
#include "engine/screen/screening.hpp"
#include "grammar/parser.hpp"

namespace mountscreen::cli {

namespace {

struct CheckOptions {
  std::string rules, data;
  std::string format = "text";
  int threads = 0;
};

int run(const CheckOptions& opt) {
  grammar::ParseResult parsed = grammar::parse_rule_file(opt.rules);
  if (opt.data.empty()) {
    if (!parsed.ok()) throw InputError(std::move(parsed.diagnostics), parsed.file.text);
    std::size_t req = 0;
    for (const auto& s : parsed.file.statements) req += s.kind == grammar::StatementKind::require;
    fmt::print("{}: syntax ok, {}, {} (give a dataset to check names)\n", opt.rules,
               count_of(parsed.file.statements.size(), "statement"), count_of(req, "requirement"));
    return kExitOk;
  }
  if (is_setup_file(opt.data))
    return screen_one_setup(opt.rules, opt.data, {}, opt.format == "json");
  exec::Executor executor(opt.threads);
  const io::Dataset data = io::Dataset::open(opt.data, &executor);
  const expr::RuleSet rs = screen::load_rules(opt.rules, data);
  fmt::print("{}: ok against {}\n", opt.rules, opt.data);
  fmt::print("  metric       {}\n", rs.metric);
  for (const auto& p : rs.params) fmt::print("  param        {} = {:g}\n", p.name, p.value);
  for (const auto& q : rs.requirements) fmt::print("  require      {}\n", q.label);
  fmt::print("  reads        {}\n", fmt::join(rs.columns, ", "));
  return kExitOk;
}

}  // namespace

void add_check_command(CLI::App& app, Dispatch& dispatch) {
  auto opt = std::make_shared<CheckOptions>();
  CLI::App* sub = app.add_subcommand(
      "check", "Parse a rule file, and bind it to a dataset's columns if one is given");
  sub->add_option("rules", opt->rules, "Rule file (.req)")->required();
  sub->add_option("data", opt->data,
                  "Dataset whose columns the names must match, or a setup file (.toml) to judge "
                  "(optional)");
  sub->add_option("--format", opt->format, "text (default) or json, for a setup file")
      ->check(CLI::IsMember({"text", "json"}));
  add_threads_option(sub, opt->threads);
  sub->callback([opt, &dispatch] { dispatch.run = [opt] { return run(*opt); }; });
}

}  // namespace mountscreen::cli
