// The screening workflow shared by `screen`, `compare` and `tune`: load rule files
// against a dataset, evaluate them in one pass, derive the limit threshold, and
// collect the figures of docs/screening.md into a report (rendered by engine/report).
// Most callers want screen::run (request.hpp), which does all of it from a Request.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/expr/binder.hpp"
#include "engine/io/dataset.hpp"
#include "engine/screen/evaluation.hpp"
#include "engine/screen/metrics.hpp"
#include "grammar/parser.hpp"

namespace mountscreen::screen {

// The dataset's columns as the binder sees them.
std::vector<expr::ColumnInfo> rule_columns(const io::Dataset& data);

// A rule file to load: read from `path`, or parsed from `text` when it is given (rule
// text from a notebook), `path` then being the name diagnostics and reports show.
struct RuleSource {
  std::string path;
  std::optional<std::string> text;
  std::map<std::string, double> overrides;  // param values over the file's (--set NAME=VALUE)
};

// Parses and binds a rule file against the dataset's columns. Throws InputError with
// every diagnostic (syntax and binding) and the file's text for rendering.
expr::RuleSet load_rules(const RuleSource& source, const io::Dataset& data);
expr::RuleSet load_rules(const std::string& path, const io::Dataset& data,
                         const expr::BindOptions& options = {});
// The rule file's text parsed (syntax diagnostics in the result, nothing thrown).
grammar::ParseResult parse_rules(const RuleSource& source);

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
};

// Evaluates `sets` (and the limit's reference) over `data`. The default limit is the
// percentile of the metric over the setups the first rule set includes.
ScreenRun run_screen(const std::vector<const expr::RuleSet*>& sets, const io::Dataset& data,
                     const LimitSpec& limit, const ScreenOptions& options = {});

// The limit threshold from the evaluated rows (exposed for tune).
double limit_threshold(const LimitSpec& limit, const RuleSetRows* reference_rows,
                       const RuleSetRows& own_rows, std::string* source);

}  // namespace mountscreen::screen
