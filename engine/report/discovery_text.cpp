#include "engine/report/discovery_text.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/report/json_number.hpp"
#include "engine/report/screen_text.hpp"

namespace mountscreen::report {

namespace {

nlohmann::ordered_json at_json(const std::optional<screen::AtThreshold>& a) {
  if (!a) return {{"value", nullptr}, {"RPI", nullptr}};
  return {{"value", json_number(a->threshold)}, {"RPI", json_number(a->rpi)}};
}

std::string fixed(double v, int digits) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "-";
}

// What rank and suggest both start with: the data, the metric, the inclusion and the limit.
template <class Result>
nlohmann::ordered_json head_json(const Result& r) {
  nlohmann::ordered_json j;
  j["dataset"] = r.dataset;
  j["metric"] = r.target.metric;
  j["n_rows"] = r.n_rows;
  j["n_included"] = r.target.n;
  j["inclusion"] = r.target.n_source;
  j["limit"] = {{"value", json_number(r.target.limit)}, {"source", r.target.limit_source}};
  j["objective"] = discover::objective_name(r.objective);
  return j;
}

}  // namespace

std::string render_json(const discover::RankResult& r, std::size_t top) {
  nlohmann::ordered_json j = head_json(r);
  auto& cols = j["columns"] = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < r.columns.size() && i < top; ++i) {
    const discover::RankEntry& e = r.columns[i];
    const auto& f = e.figures;
    std::optional<screen::AtThreshold> so;
    if (f.switch_over.defined) so = f.switch_over.at;
    cols.push_back({{"column", e.column},
                    {"twins", e.twins},
                    {"direction", e.direction},
                    {"threshold", json_number(e.threshold)},
                    {"n_included", f.counts.included},
                    {"switch_over", at_json(so)},
                    {"limit", at_json(f.limit)},
                    {"spearman", json_number(e.spearman)}});
  }
  auto& sk = j["skipped"] = nlohmann::ordered_json::array();
  for (const auto& s : r.skipped) sk.push_back({{"column", s.column}, {"reason", s.reason}});
  return j.dump(2) + "\n";
}

std::string render_text(const discover::RankResult& r, std::size_t top) {
  std::string out = fmt::format(
      "rank: {} columns of {} by the {} RPI of the best single limit, at {} included ({})\n",
      r.columns.size(), r.dataset, discover::objective_name(r.objective), r.target.n,
      r.target.n_source);
  if (!std::isnan(r.target.limit))
    out += fmt::format("limit threshold {:.6g} ({})\n", r.target.limit, r.target.limit_source);
  out += fmt::format("\n{:>4}  {:<42} {:>9} {:>10} {:>8} {:>10} {:>8} {:>9}\n", "rank",
                     "requirement", "included", "switch-over", "RPI", "limit", "RPI", "spearman");
  for (std::size_t i = 0; i < r.columns.size() && i < top; ++i) {
    const discover::RankEntry& e = r.columns[i];
    const auto& f = e.figures;
    const std::string req = fmt::format("{} {} {:.6g}", e.column, e.direction, e.threshold);
    out += fmt::format(
        "{:>4}  {:<42} {:>9} {:>10} {:>8} {:>10} {:>8} {:>9}\n", i + 1, req, f.counts.included,
        f.switch_over.defined ? fmt::format("{:.6g}", f.switch_over.at.threshold) : "-",
        f.switch_over.defined ? fixed(f.switch_over.at.rpi, 4) : "-",
        f.limit ? fmt::format("{:.6g}", f.limit->threshold) : "-",
        f.limit ? fixed(f.limit->rpi, 4) : "-", fixed(e.spearman, 3));
    if (!e.twins.empty()) {
      std::string t;
      for (const auto& n : e.twins) t += (t.empty() ? "" : ", ") + n;
      out += fmt::format("      (equal row for row: {})\n", t);
    }
  }
  if (r.columns.size() > top)
    out += fmt::format("  ... {} more (--top K)\n", r.columns.size() - top);
  if (!r.skipped.empty()) {
    std::size_t constant = 0;
    for (const auto& s : r.skipped) constant += s.reason == "constant" ? 1 : 0;
    out += fmt::format("skipped: {} constant column(s), {} other(s)\n", constant,
                       r.skipped.size() - constant);
  }
  return out;
}

namespace {

nlohmann::ordered_json figures_json(const discover::Figures& f) {
  nlohmann::ordered_json j;
  j["n_valid"] = f.counts.valid;
  j["n_included"] = f.counts.included;
  if (f.switch_over.defined)
    j["switch_over"] = {{"value", json_number(f.switch_over.at.threshold)},
                        {"RPI", json_number(f.switch_over.at.rpi)}};
  else
    j["switch_over"] = {{"value", nullptr}, {"RPI", nullptr}, {"reason", f.switch_over.reason}};
  if (f.limit)
    j["limit"] = {{"value", json_number(f.limit->threshold)}, {"RPI", json_number(f.limit->rpi)}};
  else
    j["limit"] = {{"value", nullptr}, {"RPI", nullptr}};
  return j;
}

nlohmann::ordered_json interval_json(const std::optional<discover::Interval>& i) {
  if (!i) return nullptr;
  return nlohmann::ordered_json::array({json_number(i->lo), json_number(i->hi)});
}

}  // namespace

std::string render_json(const discover::SuggestResult& r) {
  nlohmann::ordered_json j = head_json(r);
  j["search_n_included"] = r.search_n;
  j["pairs"] = r.pairs;
  j["columns"] = r.searched;
  auto& cands = j["candidates"] = nlohmann::ordered_json::array();
  for (const discover::Candidate& c : r.candidates) {
    nlohmann::ordered_json e;
    e["rule"] = discover::candidate_text(c);
    e["y"] = c.line.y;
    e["x"] = c.line.x;
    e["direction"] = c.line.direction;
    e["m"] = c.line.m;
    e["q"] = c.line.q;
    if (c.extra)
      e["limit_term"] = {{"column", c.extra->column},
                         {"direction", c.extra->direction},
                         {"threshold", c.extra->threshold}};
    e["search"] = figures_json(c.search);
    cands.push_back(std::move(e));
  }
  auto& parts = j["winner"] = nlohmann::ordered_json::object();
  for (const discover::PartFigures& p : r.parts) {
    nlohmann::ordered_json e = figures_json(p.rule);
    e["n_rows"] = p.rows;
    if (p.reference) e["reference"] = figures_json(*p.reference);
    parts[p.part] = std::move(e);
  }
  j["bootstrap"] = {
      {"resamples", r.bootstrap.resamples},
      {"switch_over_RPI", interval_json(r.bootstrap.switch_over_rpi)},
      {"limit_RPI", interval_json(r.bootstrap.limit_rpi)},
      {"switch_over_RPI_minus_reference", interval_json(r.bootstrap.switch_over_delta)},
      {"limit_RPI_minus_reference", interval_json(r.bootstrap.limit_delta)}};
  j["compare"] = nlohmann::ordered_json::parse(render_json(r.compare));
  return j.dump(2) + "\n";
}

std::string render_text(const discover::SuggestResult& r) {
  std::string out = fmt::format(
      "suggest: {} pairs of the top {} columns of {}, at {} included ({}; {} on the search part), "
      "by the {} RPI\n\n",
      r.pairs, r.columns, r.dataset, r.target.n, r.target.n_source, r.search_n,
      discover::objective_name(r.objective));
  out += fmt::format("{:>4}  {:<64} {:>8} {:>8}\n", "rank", "requirement (search part)", "RPI*",
                     "limit");
  for (std::size_t k = 0; k < r.candidates.size(); ++k) {
    const discover::Candidate& c = r.candidates[k];
    out += fmt::format("{:>4}  {:<64} {:>8} {:>8}\n", k + 1, discover::candidate_text(c),
                       discover::rpi_text(c.search, false), discover::rpi_text(c.search, true));
  }
  if (r.terms >= 2 && !r.candidates.front().extra)
    out +=
        "\n--terms 2: no single limit on another of the columns improved the winner's line on the "
        "search part\n";
  out += "\nthe winner on each part (included; switch-over RPI; limit RPI):\n";
  for (const discover::PartFigures& p : r.parts) {
    out += fmt::format("  {:<6} {:>8} rows: {:>8} incl  {}  {}", p.part, p.rows,
                       p.rule.counts.included, discover::rpi_text(p.rule, false),
                       discover::rpi_text(p.rule, true));
    if (p.reference)
      out += fmt::format("    reference: {:>8} incl  {}  {}", p.reference->counts.included,
                         discover::rpi_text(*p.reference, false),
                         discover::rpi_text(*p.reference, true));
    out += "\n";
  }
  const discover::Bootstrap& b = r.bootstrap;
  if (b.switch_over_rpi) {
    out += fmt::format(
        "  bootstrap ({} resamples of the whole dataset), 95 % intervals: switch-over RPI [{:.4f}, "
        "{:.4f}]",
        b.resamples, b.switch_over_rpi->lo, b.switch_over_rpi->hi);
    if (b.limit_rpi)
      out += fmt::format(", limit RPI [{:.4f}, {:.4f}]", b.limit_rpi->lo, b.limit_rpi->hi);
    out += "\n";
    if (b.switch_over_delta)
      out += fmt::format("  minus the reference's: switch-over [{:+.4f}, {:+.4f}]",
                         b.switch_over_delta->lo, b.switch_over_delta->hi);
    if (b.limit_delta)
      out += fmt::format(", limit [{:+.4f}, {:+.4f}]", b.limit_delta->lo, b.limit_delta->hi);
    if (b.switch_over_delta) out += "\n";
  }
  out += "\nthe written rule on the whole dataset (as `screen compare` prints it):\n";
  out += render_compare_text(r.compare);
  return out;
}

}  // namespace mountscreen::report
