#include "engine/cli/one_setup.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "engine/analysis/analysis.hpp"
#include "engine/cli/commands.hpp"
#include "engine/expr/binder.hpp"
#include "engine/expr/reference.hpp"
#include "engine/model/setup_file.hpp"
#include "grammar/parser.hpp"

namespace mountscreen::cli {

namespace {

struct Verdict {
  std::string label;
  bool passed = false;
  double margin = 0.0;  // NaN when the requirement cannot be judged
};

nlohmann::ordered_json jnum(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

std::string num(double v) {
  if (std::isnan(v)) return "undefined";
  return fmt::format("{:.6g}", v + 0.0);  // + 0.0: -0 prints as 0
}

}  // namespace

bool is_setup_file(const std::string& path) {
  return path.size() >= 5 && path.compare(path.size() - 5, 5, ".toml") == 0;
}

int screen_one_setup(const std::string& rules_path, const std::string& setup_path,
                     const std::map<std::string, double>& overrides, bool json) {
  const Setup setup = load_setup_file(setup_path);
  const Analysis a = analyze(Model(setup));

  grammar::ParseResult parsed = grammar::parse_rule_file(rules_path);
  if (!parsed.ok()) throw InputError(std::move(parsed.diagnostics), parsed.file.text);
  const auto& quantities = quantity::columns();
  std::vector<expr::ColumnInfo> columns;
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < quantities.size(); ++i) {
    columns.push_back({quantities[i].name, true});
    index[quantities[i].name] = i;
  }
  expr::BindOptions bo;
  bo.overrides = overrides;
  expr::BindResult bound = expr::bind(parsed.file, columns, bo);
  if (!bound.rules) throw InputError(std::move(bound.diagnostics), parsed.file.text);
  const expr::RuleSet& rs = *bound.rules;

  std::vector<double> row(rs.columns.size());
  for (std::size_t s = 0; s < row.size(); ++s) row[s] = a.values[index.at(rs.columns[s])];
  const double metric = row[static_cast<std::size_t>(rs.metric_slot)];
  // Valid as a dataset row is (docs/screening.md, "Invalid rows"): the metric and every
  // comparison's operands are numbers.
  bool valid = !std::isnan(metric);
  bool included = true;
  std::vector<Verdict> verdicts;
  for (const auto& q : rs.requirements) {
    Verdict v;
    v.label = q.label;
    if (expr::has_nan_comparison(q.condition, row)) {
      valid = false;
      v.margin = std::nan("");
    } else {
      v.passed = expr::evaluate(q.condition, row) != 0.0;
      v.margin = expr::margin(q.condition, row);
    }
    included = included && v.passed;
    verdicts.push_back(std::move(v));
  }
  included = included && valid;

  std::string out;
  if (json) {
    nlohmann::ordered_json j;
    j["rules"] = rs.path;
    j["setup"] = setup_path;
    j["status"] = std::string(to_string(a.status));
    j["params"] = nlohmann::ordered_json::object();
    for (const auto& p : rs.params) j["params"][p.name] = p.value;
    j["metric"] = {{"name", rs.metric}, {"value", jnum(metric)}};
    j["valid"] = valid;
    j["included"] = included;
    j["requirements"] = nlohmann::ordered_json::array();
    for (const auto& v : verdicts) {
      j["requirements"].push_back({{"label", v.label}, {"passed", v.passed}, {"margin", jnum(v.margin)}});
    }
    out = j.dump(2) + "\n";
  } else {
    out += fmt::format("Rule set  {}   (metric {}, lower is better)\n", rs.path, rs.metric);
    out += fmt::format("Setup     {}   (status {})\n", setup_path, to_string(a.status));
    if (!rs.params.empty()) {
      out += "Params   ";
      for (const auto& p : rs.params)
        out += fmt::format(" {} = {:g}{}", p.name, p.value, p.overridden ? " (--set)" : "");
      out += "\n";
    }
    out += "\nRequirement            result   margin\n";
    for (const auto& v : verdicts) {
      out += fmt::format("  {:<20} {:<8} {}\n", v.label,
                         std::isnan(v.margin) ? "invalid" : v.passed ? "pass" : "FAIL", num(v.margin));
    }
    out += fmt::format("\nMetric    {} = {}\n", rs.metric, num(metric));
    out += fmt::format("Included  {}\n",
                       !valid ? "no: the setup is invalid for this rule set (a NaN quantity)"
                       : included ? "yes"
                                  : "no");
  }
  std::fputs(out.c_str(), stdout);
  return kExitOk;
}

}  // namespace mountscreen::cli
