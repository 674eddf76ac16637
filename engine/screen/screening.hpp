// The screening workflow shared by `screen`, `compare` and `tune`: load rule files
// against a dataset, evaluate them in one pass, derive the limit threshold, and
// collect the figures of docs/screening.md into reports (text or JSON).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/expr/binder.hpp"
#include "engine/screen/dataset.hpp"
#include "engine/screen/evaluation.hpp"
#include "engine/screen/metrics.hpp"

namespace mountscreen::screen {

// Parses and binds a rule file against the dataset's columns. Throws InputError with
// every diagnostic (syntax and binding) and the file's text for rendering.
expr::RuleSet load_rules(const std::string& path, const Dataset& data,
                         const expr::BindOptions& options = {});

// How the limit threshold is chosen.
struct LimitSpec {
  std::optional<double> value;               // --limit VALUE
  const expr::RuleSet* reference = nullptr;  // --limit-from REF.req (evaluated with the others)
  double percentile = 95.0;                  // --percentile P
};

struct RequirementReport {
  std::string label;
  std::int64_t fails = 0;  // valid setups that fail it
  std::int64_t alone = 0;  // valid setups that it alone excludes
};

struct RuleSetReport {
  std::string path;
  std::string metric;
  std::vector<expr::Param> params;
  Counts counts;
  std::vector<RequirementReport> requirements;
  AtThreshold limit;
  Switchover switchover;
};

struct ScreenReport {
  std::string dataset;
  std::int64_t rows = 0;
  double limit = 0.0;
  std::string limit_source;  // how the limit was obtained, in words
  std::vector<RuleSetReport> rule_sets;
  ScanStats scan;  // what the pass over the data read
  // Passes over the data: 1, plus one for each rule set whose scan, keeping no rows,
  // did not gather a bin a threshold needed and read that bin again (the first row
  // group was no fair sample: rows sorted by the metric, say).
  int passes = 1;
};

struct ScreenRun {
  ScreenReport report;
  // Per rule set (the reference, if any, is not included); every row's metric and flags
  // only when ScreenOptions::keep_rows.
  std::vector<RuleSetRows> rows;
};

struct ScreenOptions {
  bool per_row_detail = false;  // RuleSetRows::first_failing and ids (for --explain)
  // Every row's metric and flags in ScreenRun::rows (for --report, --explain). Without
  // them the report is the same; the scan keeps only the rows near the thresholds.
  bool keep_rows = true;
  exec::Executor* executor =
      nullptr;  // runs the scan and the thresholds (not owned; null: the caller's thread)
  // The ranks of the run (not owned; null: one process). With several, the dataset is
  // this rank's batches (Dataset::restrict_batches), keep_rows and per_row_detail must
  // be off, and every rank gets the report of all the ranks' rows: counts and bins
  // summed, the rows of the bins that thresholds open shared (BinnedMetric), errors
  // settled (dist/reducer.hpp). Collective.
  dist::Reducer* reducer = nullptr;
};

// Evaluates `sets` (and the limit's reference) over `data`. The default limit is the
// percentile of the metric over the setups the first rule set includes.
ScreenRun run_screen(const std::vector<const expr::RuleSet*>& sets, const Dataset& data,
                     const LimitSpec& limit, const ScreenOptions& options = {});

// The limit threshold from the evaluated rows (exposed for tune).
double limit_threshold(const LimitSpec& limit, const RuleSetRows* reference_rows,
                       const RuleSetRows& own_rows, std::string* source);

std::string render_text(const ScreenReport& r);
std::string render_json(const ScreenReport& r);
// The paper's Table 2: one column per rule set.
std::string render_compare_text(const ScreenReport& r);

// Writes one row per setup of `run` (evaluated with ScreenOptions::per_row_detail):
// `id`, the metric's value (a column named like the metric; NULL when NaN or NULL),
// `acceptable_at_limit` (metric <= the limit; NULL when either is undefined), then
// per rule set: `valid`, `included`, `acceptable_at_switch_over` (metric <= its
// switch-over threshold; NULL when undefined), `first_failing` (NULL if none) and
// `margin_<label>` per requirement (NULL when it cannot be judged). With several rule
// sets (compare) each group's names start with the rule file's name without .req and
// a dot (`new.included`). CSV when the path ends in .csv, else Parquet.
void write_explain(const std::string& path, const std::vector<const expr::RuleSet*>& sets,
                   const ScreenRun& run, const Dataset& data);

}  // namespace mountscreen::screen
