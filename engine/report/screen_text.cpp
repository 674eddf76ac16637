#include "engine/report/screen_text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/report/json_number.hpp"

namespace mountscreen::report {

namespace {

std::string num(double v) {
  if (std::isnan(v)) return "undefined";
  return fmt::format("{:.6g}", v + 0.0);  // + 0.0: -0 prints as 0
}

std::string pct(double v) {
  if (std::isnan(v)) return "undefined";
  return fmt::format("{:.1f} %", 100.0 * v);
}

nlohmann::ordered_json threshold_json(const screen::AtThreshold& a) {
  return {{"value", json_number(a.threshold)},
          {"BT", a.bt},
          {"AT_I", a.at_i},
          {"BT_E", a.bt_e},
          {"RPI", json_number(a.rpi)},
          {"precision", json_number(a.precision)},
          {"recall", json_number(a.recall)}};
}

}  // namespace

namespace {

// "1 row", "2 rows": the count and the noun in the number it needs.
std::string count_of(std::int64_t n, const std::string& singular, const std::string& plural = {}) {
  return fmt::format("{} {}", n, n == 1 ? singular : plural.empty() ? singular + "s" : plural);
}

std::string scan_text(const screen::ScanStats& s, int passes) {
  std::string out;
  if (passes > 1) {
    out += fmt::format(
        "Scan      {} passes: the first row group was no fair sample of the metric (sorted rows?), "
        "so the data were read again for the bins it missed\n",
        passes);
  }
  if (s.chunks_skipped == 0 && s.decided == 0) return out;
  return out + fmt::format(
                   "Scan      {}; {} read, {} skipped; {} decided by row-group statistics\n",
                   count_of(s.batches, "batch", "batches"), count_of(s.chunks_read, "column chunk"),
                   s.chunks_skipped, count_of(s.decided, "(batch, requirement) pair"));
}

nlohmann::ordered_json scan_json(const screen::ScanStats& s, int passes) {
  return {{"passes", passes},
          {"batches", s.batches},
          {"column_chunks_read", s.chunks_read},
          {"column_chunks_skipped", s.chunks_skipped},
          {"decided_by_statistics", s.decided}};
}

}  // namespace

std::string render_text(const screen::ScreenReport& r) {
  std::string out;
  for (const auto& s : r.rule_sets) {
    out += fmt::format("Rule set  {}   (metric {}, lower is better)\n", s.path, s.metric);
    out += fmt::format("Dataset   {}   ({})\n", r.dataset, count_of(r.rows, "row"));
    if (!s.params.empty()) {
      out += "Params   ";
      for (const auto& p : s.params)
        out += fmt::format(" {} = {:g}{}", p.name, p.value, p.overridden ? " (--set)" : "");
      out += "\n";
    }
    const screen::Counts& c = s.counts;
    out += fmt::format(
        "\nRows      {} total: {} valid, {} invalid (NaN or NULL in a referenced value)\n", c.total,
        c.valid, c.invalid);
    out += fmt::format("Included  {}    Excluded  {}\n", c.included, c.excluded);
    out += "\nRequirement            fails   alone excludes\n";
    for (const auto& q : s.requirements)
      out += fmt::format("  {:<20} {:>7} {:>16}\n", q.label, q.fails, q.alone);
    out +=
        fmt::format("\nLimit threshold  {} = {}   ({})\n", s.metric, num(r.limit), r.limit_source);
    out += fmt::format("  BT {}   AT-I {}   BT-E {}   RPI {}\n", s.limit.bt, s.limit.at_i,
                       s.limit.bt_e, num(s.limit.rpi));
    out += fmt::format("  precision {}   recall {}   (included vs acceptable, {} <= {})\n",
                       pct(s.limit.precision), pct(s.limit.recall), s.metric, num(r.limit));
    if (s.switchover.defined) {
      const screen::AtThreshold& a = s.switchover.at;
      out += fmt::format("Switch-over      {} = {}\n", s.metric, num(a.threshold));
      out +=
          fmt::format("  BT {}   AT-I {}   BT-E {}   RPI {}\n", a.bt, a.at_i, a.bt_e, num(a.rpi));
    } else {
      out += fmt::format("Switch-over      undefined: {}\n", s.switchover.reason);
    }
    out += "\n";
  }
  out += scan_text(r.scan, r.passes);
  return out;
}

static nlohmann::ordered_json rule_set_json(const screen::ScreenReport& r,
                                            const screen::RuleSetReport& s) {
  nlohmann::ordered_json js;
  js["rules"] = s.path;
  js["dataset"] = r.dataset;
  js["metric"] = s.metric;
  js["params"] = nlohmann::ordered_json::object();
  for (const auto& p : s.params) js["params"][p.name] = p.value;
  js["n_total"] = s.counts.total;
  js["n_valid"] = s.counts.valid;
  js["n_invalid"] = s.counts.invalid;
  js["n_included"] = s.counts.included;
  js["n_excluded"] = s.counts.excluded;
  js["requirements"] = nlohmann::ordered_json::array();
  for (const auto& q : s.requirements) {
    js["requirements"].push_back(
        {{"label", q.label}, {"n_fails", q.fails}, {"n_alone_excludes", q.alone}});
  }
  nlohmann::ordered_json limit = threshold_json(s.limit);
  limit["source"] = r.limit_source;
  js["limit"] = std::move(limit);
  if (s.switchover.defined) {
    js["switch_over"] = threshold_json(s.switchover.at);
  } else {
    js["switch_over"] = {{"value", nullptr}, {"reason", s.switchover.reason}};
  }
  js["scan"] = scan_json(r.scan, r.passes);
  return js;
}

std::string render_json(const screen::ScreenReport& r) {
  // One rule set: its object; several (compare): {"limit", "rule_sets": [...]}.
  if (r.rule_sets.size() == 1) return rule_set_json(r, r.rule_sets.front()).dump(2) + "\n";
  nlohmann::ordered_json j;
  j["dataset"] = r.dataset;
  j["n_total"] = r.rows;
  j["limit"] = {{"value", json_number(r.limit)}, {"source", r.limit_source}};
  j["rule_sets"] = nlohmann::ordered_json::array();
  for (const auto& s : r.rule_sets) j["rule_sets"].push_back(rule_set_json(r, s));
  j["scan"] = scan_json(r.scan, r.passes);
  return j.dump(2) + "\n";
}

std::string render_compare_text(const screen::ScreenReport& r) {
  std::string out;
  out += fmt::format("Dataset {} ({}); limit threshold {} ({})\n\n", r.dataset,
                     count_of(r.rows, "row"), num(r.limit), r.limit_source);
  constexpr int kLabel = 28, kCol = 22;
  auto row = [&](const std::string& label, auto&& cell) {
    out += fmt::format("{:<{}}", label, kLabel);
    for (const auto& s : r.rule_sets) out += fmt::format("{:>{}}", cell(s), kCol);
    out += "\n";
  };
  row("", [](const screen::RuleSetReport& s) {
    const auto slash = s.path.find_last_of('/');
    return slash == std::string::npos ? s.path : s.path.substr(slash + 1);
  });
  row("valid setups",
      [](const screen::RuleSetReport& s) { return std::to_string(s.counts.valid); });
  row("included", [](const screen::RuleSetReport& s) { return std::to_string(s.counts.included); });
  row("AT-I at limit", [](const screen::RuleSetReport& s) { return std::to_string(s.limit.at_i); });
  row("BT-E at limit", [](const screen::RuleSetReport& s) { return std::to_string(s.limit.bt_e); });
  row("limit requirement index", [](const screen::RuleSetReport& s) { return num(s.limit.rpi); });
  row("switch-over threshold", [](const screen::RuleSetReport& s) {
    return s.switchover.defined ? num(s.switchover.at.threshold) : std::string("undefined");
  });
  row("switch-over req. index", [](const screen::RuleSetReport& s) {
    return s.switchover.defined ? num(s.switchover.at.rpi) : std::string("undefined");
  });
  out += '\n';
  out += scan_text(r.scan, r.passes);
  return out;
}

}  // namespace mountscreen::report
