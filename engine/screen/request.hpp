// The one entry point of a screening run (`screen`, `compare`): a Request carries every
// choice the run makes, so the CLI, the benchmarks and the Python module run the same
// steps: load and bind the rule files against the dataset, check they share a metric,
// evaluate them in one pass, derive the thresholds and the report.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/dist/reducer.hpp"
#include "engine/exec/executor.hpp"
#include "engine/io/dataset.hpp"
#include "engine/screen/screening.hpp"

namespace mountscreen::screen {

struct Request {
  std::vector<RuleSource> rules;  // one (screen) or several sharing a metric (compare)
  // The limit threshold: `limit` (in the metric's unit), else the `percentile` of the
  // metric over the setups `limit_from` includes, else over those the first rule set
  // includes.
  std::optional<double> limit;
  std::optional<RuleSource> limit_from;
  double percentile = 95.0;
  // Every row's metric and flags in Result::run.rows (the HTML report, --explain);
  // without them the figures are the same and memory stays bounded.
  bool keep_rows = false;
  bool per_row_detail = false;         // ids and first failing requirement per row (--explain)
  exec::Executor* executor = nullptr;  // not owned; null: the caller's thread only
  // The ranks of the run (not owned; null: one process). With several, `data` is this
  // rank's share of the row groups (io::Dataset::restrict_batches, disjoint across
  // ranks, together the whole), keep_rows and per_row_detail must be off, and run() is
  // collective: every rank returns the Result of the whole dataset (ScreenOptions::reducer).
  dist::Reducer* reducer = nullptr;
};

struct Result {
  std::vector<expr::RuleSet> sets;         // as loaded, in the Request's order
  std::optional<expr::RuleSet> reference;  // limit_from's, when given
  ScreenRun run;

  // The rule sets as the report and --explain writers take them (valid while `sets` lives).
  [[nodiscard]] std::vector<const expr::RuleSet*> set_pointers() const;
};

// One param setting a caller gives (`--set [FILE:]NAME=VALUE`; in Python
// sets={"[FILE:]NAME": VALUE}).
struct ParamSetting {
  std::string file;  // empty: every rule set that declares `name` (all when none does)
  std::string name;
  double value = 0.0;
  std::string written;  // as the caller wrote it, for messages
};

// The overrides of each of `rules`, in order: a FILE-qualified setting goes to the one
// rule set FILE names (as given, its file name or its stem; InputError bad-set for none
// or several), a plain one to every rule set that declares the param, or to all when
// none does (binding then reports unknown-param). FILE-qualified settings win.
std::vector<std::map<std::string, double>> assign_settings(
    const std::vector<ParamSetting>& settings, const std::vector<RuleSource>& rules);

// Throws InputError: every diagnostic of a rule file that does not parse or bind (with
// its text), `metric-mismatch` for rule sets with different metrics, `no-rules` for
// an empty Request.
Result run(const Request& request, const io::Dataset& data);

}  // namespace mountscreen::screen
