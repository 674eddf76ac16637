// The breakpoints of tune's exact sweep (tune.hpp), over rows that may be split across
// ranks. A row r that every other requirement passes is included at offset s exactly
// when b_r <= s (b_r = -M0_r / a in the sign-normalised offset s = sign(a) q). With the
// breakpoints sorted, bp(1) <= ... <= bp(E) (bp(0) = -inf, bp(E+1) = +inf), every s in
// the gap [bp(k), bp(k+1)) includes exactly k rows. "Usable" gaps are those that leave
// room for an s inside the search range [slo, shi]:
//   k < E:  max(bp(k), slo) < min(bp(k+1), shi)
//   k = E:  bp(E) <= shi and slo <= shi
// (ties between breakpoints make the gaps between them empty).
//
// No rank sorts every breakpoint. They are counted per bin of their order keys
// (metric_bins.hpp) and the counts summed over the ranks; an order statistic, or a
// count of the breakpoints below a value, opens the one bin it falls in: every rank's
// breakpoints of that bin are exchanged (BinnedMetric, metrics.hpp). So each question
// costs the rows of a bin or two, and the results are those of one sorted array:
// exact, whatever the bins' scale and the number of ranks. One process is the same
// code with one rank.
//
// Every member but size() is collective when a reducer is given: every rank calls the
// same members with the same arguments in the same order.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/dist/reducer.hpp"
#include "engine/exec/executor.hpp"
#include "engine/screen/evaluation.hpp"
#include "engine/screen/metrics.hpp"

namespace mountscreen::screen {

class BreakpointSweep {
 public:
  // This rank's breakpoints and, per breakpoint, 1 when its row's metric is above the
  // limit threshold (it counts against the RPI when included, for it when not). NaN
  // breakpoints (a row no offset includes) are dropped. `executor` and `reducer` are
  // not owned and may be null (the caller's thread; one process). Collective.
  BreakpointSweep(const std::vector<double>& breakpoints, const std::vector<std::uint8_t>& above,
                  exec::Executor* executor, dist::Reducer* reducer);
  BreakpointSweep(const BreakpointSweep&) = delete;
  BreakpointSweep& operator=(const BreakpointSweep&) = delete;

  // E: the breakpoints of every rank.
  [[nodiscard]] std::uint64_t size() const { return total_; }
  // {bp(k), bp(k+1)}, for k in [0, E].
  std::pair<double, double> gap(std::uint64_t k);
  // Whether gap k is usable in [slo, shi] (slo <= shi).
  bool usable(std::uint64_t k, double slo, double shi);
  // The usable gap nearest `want` (the lower of two as near), or `want` when none is.
  std::uint64_t nearest_usable(std::uint64_t want, double slo, double shi);
  // The usable gap k with the fewest misjudged rows: included above the limit plus
  // excluded below it, i.e. the least above(k) - below(k) over the first k breakpoints;
  // the lowest such k; 0 when no gap is usable.
  std::uint64_t fewest_misjudged(double slo, double shi);

 private:
  // #{b < s} and #{b <= s}.
  std::uint64_t count_below(double s);
  std::uint64_t count_at_most(double s);
  // The gaps k < E usable in [slo, shi] are the tie ends in [lo, hi]; empty when lo > hi.
  struct Window {
    std::int64_t lo = 0, hi = -1;
  };
  Window window(double slo, double shi);
  // Whether no breakpoint ties with bp(k) above it: bp(k) < bp(k+1) (k < E).
  bool tie_end(std::uint64_t k);

  // The breakpoints as the metric of valid rows ("included": above the limit), their bins
  // summed over the ranks; sets min_ and max_ (declared first, so set before it).
  static RuleSetRows binned_rows(const std::vector<double>& breakpoints,
                                 const std::vector<std::uint8_t>& above, dist::Reducer* reducer,
                                 double& min, double& max);

  double min_ = 0.0, max_ = 0.0;  // bp(1) and bp(E), over every rank (when E > 0)
  RuleSetRows rows_;
  std::uint64_t total_ = 0;
  BinnedMetric binned_;
};

}  // namespace mountscreen::screen
