// The report of `screen suggest --report OUT.html` (report.hpp).
#include <fmt/format.h>

#include <cmath>

#include "engine/report/report.hpp"
#include "engine/report/report_page.hpp"

namespace mountscreen::report {

namespace {

double objective_rpi(const discover::Figures& f, discover::Objective o) {
  if (o == discover::Objective::limit) return f.limit ? f.limit->rpi : std::nan("");
  return f.switch_over.defined ? f.switch_over.at.rpi : std::nan("");
}

}  // namespace

std::string render_discovery_html(const discover::SuggestResult& r, const io::Dataset& data,
                                  ReportOptions options) {
  const discover::Objective o = r.objective;
  const std::string what = o == discover::Objective::limit ? "limit" : "switch-over";
  // The bars: the reference (on the search part), every line candidate, the top single limits.
  std::size_t reference_part = 0;
  for (std::size_t i = 0; i < r.parts.size(); ++i)
    reference_part = r.parts[i].part == "search" ? i : reference_part;
  if (!r.parts.empty() && r.parts[reference_part].reference) {
    options.ranking.push_back(
        {r.target.reference, "reference", objective_rpi(*r.parts[reference_part].reference, o)});
  }
  for (const auto& c : r.candidates)
    options.ranking.push_back({discover::candidate_text(c), "line", objective_rpi(c.search, o)});
  for (std::size_t i = 0; i < r.ranking.columns.size() && i < 15; ++i) {
    const auto& e = r.ranking.columns[i];
    options.ranking.push_back({fmt::format("{} {} {:.6g}", e.column, e.direction, e.threshold),
                               "single limit", e.objective(o)});
  }
  std::stable_sort(options.ranking.begin(), options.ranking.end(),
                   [](const auto& a, const auto& b) {
                     return !std::isnan(a.rpi) && (std::isnan(b.rpi) || a.rpi < b.rpi);
                   });
  options.ranking_title = fmt::format("Candidates by {} RPI on the search part", what);
  options.ranking_subtitle = fmt::format("{} pairs searched; {} included on the search part ({})",
                                         r.pairs, r.search_n, r.target.n_source);
  options.ranking_axis = fmt::format("RPI at the {} threshold (lower is better)", what);

  std::string h = "<h2>Suggested requirement</h2>\n";
  h += fmt::format("<p><code>{}</code></p>\n",
                   html_escape(discover::candidate_text(r.candidates.front())));
  h += "<table id=\"parts\"><thead><tr><th>part</th><th>rows</th><th>included</th><th>RPI at "
       "switch-over</th>"
       "<th>RPI at limit</th><th>reference included</th><th>reference RPI at switch-over</th>"
       "<th>reference RPI at limit</th></tr></thead><tbody>\n";
  for (const auto& p : r.parts) {
    h += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td data-key=\"{}.switch_over.RPI\">{}</td>"
        "<td data-key=\"{}.limit.RPI\">{}</td>",
        p.part, p.rows, p.rule.counts.included, p.part, discover::rpi_text(p.rule, false), p.part,
        discover::rpi_text(p.rule, true));
    if (p.reference)
      h += fmt::format("<td>{}</td><td>{}</td><td>{}</td>", p.reference->counts.included,
                       discover::rpi_text(*p.reference, false),
                       discover::rpi_text(*p.reference, true));
    else
      h += "<td>-</td><td>-</td><td>-</td>";
    h += "</tr>\n";
  }
  h += "</tbody></table>\n";
  if (r.bootstrap.switch_over_rpi) {
    h += fmt::format(
        "<p class=\"note\">Bootstrap ({} resamples of the whole dataset): 95 % interval of the "
        "switch-over RPI [{:.4f}, {:.4f}]",
        r.bootstrap.resamples, r.bootstrap.switch_over_rpi->lo, r.bootstrap.switch_over_rpi->hi);
    if (r.bootstrap.switch_over_delta)
      h += fmt::format("; minus the reference's [{:+.4f}, {:+.4f}]",
                       r.bootstrap.switch_over_delta->lo, r.bootstrap.switch_over_delta->hi);
    h += ".</p>\n";
  }
  h += "<p class=\"note\">The winner is chosen on the search part; the check part is rows it never "
       "saw "
       "(split by id). Below: the written rule beside the reference on the whole dataset, as "
       "<code>screen compare</code> shows it (docs/discovery.md).</p>\n";
  options.discovery_html = h;

  // The written rule beside the reference, every row kept for the charts.
  std::vector<expr::RuleSet> sets;
  if (!r.target.reference.empty()) sets.push_back(screen::load_rules(r.target.reference, data));
  sets.push_back(screen::load_rules(r.compare.rule_sets.back().path, data));
  std::vector<const expr::RuleSet*> ptrs;
  for (const auto& s : sets) ptrs.push_back(&s);
  screen::LimitSpec ls;
  std::optional<expr::RuleSet> limit_ref;
  if (!r.target.limit_reference.empty()) {
    limit_ref = screen::load_rules(r.target.limit_reference, data);
    ls.reference = &*limit_ref;
    ls.percentile = r.target.percentile;
  } else if (!std::isnan(r.target.limit)) {
    ls.value = r.target.limit;
  }
  const screen::ScreenRun run = screen::run_screen(ptrs, data, ls);
  return render_html(run, ptrs, data, options);
}

}  // namespace mountscreen::report
