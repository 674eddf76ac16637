// `screen suggest DATA`: the line requirement `y <= m*x + q` (or `>=`) over a pair of
// the top-ranked columns that includes the target number of setups with the lowest
// RPI (docs/discovery.md).
//
// At a fixed direction theta of the line (in the pair's standardised coordinates,
// x' = (x - mean) / sd), the line that includes n setups keeps the n rows with the
// smallest s = cos(theta) y' - sin(theta) x', found by selection in O(rows). At equal
// inclusion the switch-over threshold T* (the metric's n-th smallest value) and
// BT(T*) do not depend on the rule, and RPI = (n + BT - 2 G) / BT with G the included
// rows with metric <= T* (the same holds at a fixed limit), so the search maximises G.
// It sweeps theta over the whole circle (every direction, both signs of the slope):
//   1. on a sample of at most 12,000 rows of the search part, every pair at 4 degree
//      steps, then 0.5 degree steps around each pair's best;
//   2. the 12 best pairs on the whole search part at 0.1 then 0.01 degree steps.
// The winner is chosen on the search part; m is rounded to 5 significant digits and
// q solved on the whole dataset so that the rule includes exactly n setups (the
// shortest decimal in the gap between the n-th and (n+1)-th offsets). Its figures
// come from screen::run_screen beside the reference: what `screen compare` prints.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/discover/rank.hpp"
#include "engine/exec/executor.hpp"
#include "engine/screen/screening.hpp"

namespace mountscreen::discover {

struct Line {
  std::string y, x;       // y direction m * x + q (y: the dependent column)
  std::string direction;  // "<=" or ">="
  double m = 0.0, q = 0.0;
};

struct ExtraLimit {  // --terms 2: `column direction threshold` beside the line
  std::string column, direction;
  double threshold = 0.0;
};

struct Candidate {
  Line line;
  std::optional<ExtraLimit> extra;
  double theta = 0.0;  // rad, the direction the search found (standardised plane)
  Figures search;      // on the search part, at its inclusion
};

struct PartFigures {
  std::string part;  // "search", "check", "whole"
  std::int64_t rows = 0;
  Figures rule;
  std::optional<Figures> reference;
};

struct Interval {
  double lo = 0.0, hi = 0.0;  // 2.5th and 97.5th percentiles of the bootstrap
};

struct Bootstrap {
  int resamples = 0;
  std::optional<Interval> switch_over_rpi, limit_rpi;      // of the rule
  std::optional<Interval> switch_over_delta, limit_delta;  // rule - reference, paired
};

struct SuggestRequest {
  Target target;
  bool params = false;
  Objective objective = Objective::switch_over;
  std::size_t top_k = 40;
  int terms = 1;
  double holdout = 0.3;
  std::uint64_t seed = 1;
  int bootstrap = 200;
  std::size_t candidates = 10;         // listed
  exec::Executor* executor = nullptr;  // the search's threads (not owned; null: the caller's)
  std::string rule_path;  // where the winner is written (its figures are measured from it)
  std::string command;    // the command line, for the file's comments
};

struct SuggestResult {
  std::string dataset;
  std::int64_t n_rows = 0;
  Target target;
  Objective objective = Objective::switch_over;
  std::int64_t search_n = 0;  // the inclusion on the search part
  int terms = 1;
  RankResult ranking;                 // on the search part: the columns searched are its top K
  std::size_t pairs = 0;              // pairs searched
  std::size_t columns = 0;            // columns paired
  std::vector<std::string> searched;  // their names, in rank order
  std::vector<Candidate> candidates;  // best first; [0] is the winner
  std::string rule_text;              // the winner as a .req file
  screen::ScreenReport compare;       // the reference (if any) and the written rule
  std::vector<PartFigures> parts;     // search, check (when holdout > 0), whole
  Bootstrap bootstrap;
};

// Searches, writes request.rule_path and measures it. Throws InputError as rank does.
SuggestResult suggest(const io::Dataset& data, const SuggestRequest& request);

// The included set's score G (rows with good[i] among the n smallest s_i), the search's
// inner step, exposed for the tests: s[i] of the rows, good[i] in {0, 1}; s is reordered.
std::int64_t included_good(std::vector<double>& s, std::size_t n);
// s with `good` carried in its lowest mantissa bit (moves it by at most one ulp).
double with_flag(double s, bool good);

// The rule text: `metric`, `param m`, `param q` and the `require` line(s), after
// `comments` (each line prefixed with "# ").
std::string rule_text(const std::string& metric, const Line& line,
                      const std::optional<ExtraLimit>& extra,
                      const std::vector<std::string>& comments, const std::string& unit_y,
                      const std::string& unit_x);

// `y <= m * x + q` with q's sign folded in (`- 0.1`, not `+ -0.1`).
std::string line_text(const Line& l);

// The candidate's rule: its line, and its single limit when it has one.
std::string candidate_text(const Candidate& c);
// The switch-over (limit = false) or limit RPI to 4 decimals, "-" when undefined.
std::string rpi_text(const Figures& f, bool limit);

}  // namespace mountscreen::discover
