// The HTML report of a screening run (`screen ... --report OUT.html`, also for
// `compare`): one self-contained file, after the figures of Longoni et al. (2022):
//   - header: rule files with their text, dataset path, rows, provenance (the Parquet
//     key-value metadata `mountscreen.*`), date, program version;
//   - the summary (for several rule sets: the paper's Table 2) and, per rule set,
//     what each requirement fails and alone excludes;
//   - VDV histograms like Figures 7-9: every setup behind, included (green) and
//     excluded (red) in front, the limit and switch-over thresholds as labelled
//     vertical lines; all rule sets on the same bins and axes;
//   - scatterplots like Figures 5-6, coloured by the metric, with the requirement
//     boundary drawn as lines.
// Histogram bins are counted here over every row; scatterplots carry a stratified
// sample (at most `max_points` setups, the band nearest the rule set's boundary kept
// densest). The charts are Vega-Lite specifications built by the page's script; the
// Vega libraries are inlined, so the file opens offline.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "engine/discover/suggest.hpp"
#include "engine/expr/bound.hpp"
#include "engine/io/dataset.hpp"
#include "engine/screen/screening.hpp"

namespace mountscreen::report {

struct ScatterPair {
  std::string x, y;  // dataset column names
};

// "X,Y" -> {X, Y} (blanks around the names dropped); InputError (bad-scatter) when
// it is not two names.
ScatterPair parse_scatter(const std::string& text);

// The --scatter options, checked against the dataset's columns as soon as it is open
// (before any screening work): each "X,Y" parsed and both names resolved to columns of
// `data` (the rule language's Gamma[5][1][5], or Gamma_RY_TX_RY, or Gamma_5_1_5).
// Throws InputError with every problem, positioned in the command line (line k = the
// k-th --scatter): bad-scatter, or report-unknown-column with the closest column as
// "did you mean".
std::vector<ScatterPair> resolve_scatter(const std::vector<std::string>& options,
                                         const io::Dataset& data);

struct ReportOptions {
  // Planes to plot for every rule set; empty: per rule set, the two columns its first
  // requirement relates (y the first named, x the second: `EA_CG_z <= m*Gamma + q`
  // plots Gamma across and EA_CG_z up, as the paper does), completed from the later
  // requirements, else against the metric.
  std::vector<ScatterPair> scatter;
  std::string program_version;
  std::string generated_at;        // shown in the header; empty: now (UTC)
  std::size_t max_points = 20000;  // per scatterplot
  int target_bins = 60;            // histogram bins (rounded to a "nice" width)
  // Discovery (`screen suggest --report`): a ranking bar chart and a section of HTML
  // before the histograms; none when `ranking` is empty.
  struct RankingBar {
    std::string label, kind;  // kind: "reference", "line" or "single limit"
    double rpi = 0.0;
  };
  std::vector<RankingBar> ranking;
  std::string ranking_title, ranking_subtitle, ranking_axis;
  std::string discovery_html;
};

// The default scatter plane of a rule set (see ReportOptions::scatter); empty names
// when it references no column but the metric.
ScatterPair default_scatter(const expr::RuleSet& rules);

// Reads `data` once more (the columns the rule sets and planes need) and renders the
// page. `sets` are the rule sets `run` was made from, in the same order. Throws
// InputError (report-unknown-column) for a `scatter` column the dataset lacks (the CLI
// has checked them with resolve_scatter before screening).
std::string render_html(const screen::ScreenRun& run, const std::vector<const expr::RuleSet*>& sets,
                        const io::Dataset& data, const ReportOptions& options);

// The report of `screen suggest --report OUT.html`: the ranking of the candidates (the
// reference, the lines, the best single limits) as a bar chart, the winner's figures on
// each part, then the page of `screen compare REF.req suggested.req DATA` (Table 2, the
// winner's histogram beside the reference's, the winner's scatterplot with its line).
// Reads the dataset once more (the rule sets are evaluated again, keeping every row).
std::string render_discovery_html(const discover::SuggestResult& result, const io::Dataset& data,
                                  ReportOptions options);

}  // namespace mountscreen::report
