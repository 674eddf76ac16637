#include "engine/report/tune_text.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/report/json_number.hpp"

namespace mountscreen::report {

namespace {

// The interval of equally good values, its ends with as many digits as it takes to
// tell them apart (10 at least), so that a narrow interval never reads as [a, a).
// A search that ends on one value (lo == hi) says so instead.
std::string interval_text(const std::string& param, double lo, double hi) {
  if (lo == hi) return fmt::format("{} = {:.10g} (a search result, not an interval)", param, lo);
  auto end = [](double v, int digits) {
    return std::isinf(v) ? std::string(v > 0 ? "inf" : "-inf") : fmt::format("{:.{}g}", v, digits);
  };
  int digits = 10;
  while (digits < 17 && end(lo, digits) == end(hi, digits)) ++digits;
  return fmt::format("{} in [{}, {}) gives the same result", param, end(lo, digits),
                     end(hi, digits));
}

}  // namespace

std::string render_text(const screen::TuneResult& r) {
  std::string out;
  auto params = [](const screen::TunePoint& p) {
    std::string s;
    for (const auto& [k, v] : p.params) s += fmt::format("{}{} = {}", s.empty() ? "" : ", ", k, v);
    return s;
  };
  if (!r.scan.empty()) {
    out += fmt::format("{:<40} {:>10} {:>10}\n", "params", "included", "RPI");
    for (const auto& p : r.scan) {
      out += fmt::format("{:<40} {:>10} {:>10.6g}{}\n", params(p), p.included, p.rpi,
                         p.achieved ? "" : "  (goal not met)");
    }
    out += "\n";
  }
  out += fmt::format("best: {}\n", params(r.best));
  out += "  " + interval_text(r.param, r.best.lo, r.best.hi) + fmt::format(" ({})\n", r.method);
  out += fmt::format("  included {}   RPI at limit {:.6g} = {:.6g}{}\n", r.best.included,
                     r.best.limit, r.best.rpi,
                     r.best.achieved ? ""
                                     : "   (the goal cannot be met exactly: setups tied on the "
                                       "requirement flip together; this is the nearest count)");
  return out;
}

std::string render_json(const screen::TuneResult& r) {
  auto point = [&r](const screen::TunePoint& p) {
    nlohmann::ordered_json j;
    j["params"] = p.params;
    j["interval"] = {json_number(p.lo), json_number(p.hi)};
    j["included"] = p.included;
    const auto rpi = json_number(p.rpi);
    // As `screen --format json` gives it: {value, RPI, source}.
    j["limit"] = {{"value", json_number(p.limit)}, {"RPI", rpi}, {"source", r.limit_source}};
    j["RPI"] = rpi;
    j["achieved"] = p.achieved;
    return j;
  };
  nlohmann::ordered_json j;
  j["param"] = r.param;
  j["method"] = r.method;
  j["best"] = point(r.best);
  if (!r.scan.empty()) {
    j["scan"] = nlohmann::ordered_json::array();
    for (const auto& p : r.scan) j["scan"].push_back(point(p));
  }
  return j.dump(2) + "\n";
}

}  // namespace mountscreen::report
