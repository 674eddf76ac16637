// Tuning a param of a rule set to the data (docs/screening.md, "tune").
//
// Exact sweep: when the param enters exactly one requirement, a single comparison,
// as an additive term with a constant coefficient (q in `EA_CG_z <= m*G + q`), every
// row's margin is M0 + a q, so each row flips at one breakpoint q_r = -M0/a. The
// breakpoints' order statistics and running counts (breakpoints.hpp: binned, a few
// bins opened) give the included count and the RPI for every q; the answer is the
// midpoint of the best gap between neighbouring breakpoints, verified by a full
// evaluation at that value.
// Otherwise: bracket and bisect on the (assumed monotone) included count, or scan
// a grid for the RPI, each step a full evaluation.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/screen/screening.hpp"

namespace mountscreen::screen {

struct TuneGoal {
  enum class Kind { included, min_rpi } kind = Kind::included;
  // For Kind::included: `included` setups, or, when `match` is given, as many as that
  // rule set includes (two rule sets share a switch-over threshold exactly when they
  // include the same number of setups).
  std::int64_t included = 0;
  std::optional<RuleSource> match;
  // How the goal was asked for (e.g. "--included 5000", "--match-switchover"), for
  // the message when no value of the param can meet it.
  std::string asked;
};

struct TuneSpec {
  RuleSource rules;  // the rule set tuned; rules.overrides fix its other params
  std::string param;
  std::optional<std::pair<double, double>> range;  // --range LO:HI
  TuneGoal goal;
  // The limit threshold for the RPI, held fixed while tuning: `limit`, else the
  // `percentile` of the metric over the setups `limit_from` includes, else over those
  // the rule set as written includes.
  std::optional<double> limit;
  std::optional<RuleSource> limit_from;
  double percentile = 95.0;
  // A second param scanned on a grid, the first solved at each grid point.
  std::optional<std::string> scan_param;
  double scan_lo = 0.0, scan_hi = 0.0;
  int scan_steps = 0;
  exec::Executor* executor =
      nullptr;  // runs every evaluation (not owned; null: the caller's thread)
  // The ranks of the run (not owned; null: one process). With several, the dataset is
  // this rank's share of the row groups (io::Dataset::restrict_batches, disjoint, in
  // rank order, together the whole) and tune() is collective: every rank returns the
  // result of the whole dataset (breakpoints.hpp, ScreenOptions::reducer).
  dist::Reducer* reducer = nullptr;
};

struct TunePoint {
  std::map<std::string, double> params;  // the tuned value(s)
  double lo = 0.0, hi = 0.0;             // the interval of equally good values of `param`
  std::int64_t included = 0;             // from the verifying evaluation
  double rpi = 0.0;                      // at the limit threshold
  double limit = 0.0;
  bool achieved = true;  // the goal could be met exactly
};

struct TuneResult {
  std::string param;
  std::string method;        // "exact sweep over N breakpoints" or "bisection" / "grid scan"
  std::string limit_source;  // how the limit threshold was chosen, in words
  TunePoint best;
  std::vector<TunePoint> scan;  // one per grid point when a second param is scanned
};

// Throws InputError `tune-impossible-goal` for an included count no value can give
// (below 1, above the valid rows, or above the rows the other requirements pass).
TuneResult tune(const TuneSpec& spec, const io::Dataset& data);

// Rewrites the values of the named `param` statements of a rule file in place,
// keeping everything else (comments, layout) byte for byte; atomic.
void write_params(const std::string& rules_path, const std::map<std::string, double>& values);

}  // namespace mountscreen::screen
