// Tuning a param of a rule set to the data (docs/screening.md, "tune").
//
// Exact sweep: when the param enters exactly one requirement, a single comparison,
// as an additive term with a constant coefficient (q in `EA_CG_z <= m*G + q`), every
// row's margin is M0 + a q, so each row flips at one breakpoint q_r = -M0/a. Sorting
// the breakpoints gives the included count and the RPI for every q in O(N log N);
// the answer is the midpoint of the best gap between neighbouring breakpoints,
// verified by a full evaluation at that value.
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
  std::int64_t included = 0;  // for Kind::included
};

struct TuneSpec {
  std::string rules_path;
  std::string param;
  std::optional<std::pair<double, double>> range;  // --range LO:HI
  TuneGoal goal;
  LimitSpec limit;                                   // for min_rpi
  std::map<std::string, double> overrides;           // --set, for the other params
  // A second param scanned on a grid, the first solved at each grid point.
  std::optional<std::string> scan_param;
  double scan_lo = 0.0, scan_hi = 0.0;
  int scan_steps = 0;
  exec::Executor* executor = nullptr;  // runs every evaluation (not owned; null: the caller's thread)
};

struct TunePoint {
  std::map<std::string, double> params;  // the tuned value(s)
  double lo = 0.0, hi = 0.0;             // the interval of equally good values of `param`
  std::int64_t included = 0;             // from the verifying evaluation
  double rpi = 0.0;                      // at the limit threshold
  double limit = 0.0;
  bool achieved = true;                  // the goal could be met exactly
};

struct TuneResult {
  std::string param;
  std::string method;  // "exact sweep over N breakpoints" or "bisection" / "grid scan"
  TunePoint best;
  std::vector<TunePoint> scan;  // one per grid point when a second param is scanned
};

TuneResult tune(const TuneSpec& spec, const Dataset& data);

// Rewrites the values of the named `param` statements of a rule file in place,
// keeping everything else (comments, layout) byte for byte; atomic.
void write_params(const std::string& rules_path, const std::map<std::string, double>& values);

std::string render_text(const TuneResult& r);
std::string render_json(const TuneResult& r);

}  // namespace mountscreen::screen
