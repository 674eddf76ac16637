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
// count of the breakpoints below a value, needs the one bin it falls in: a bin of at
// most `open_rows` breakpoints is opened (every rank's breakpoints of it exchanged:
// BinnedMetric, metrics.hpp), a larger one is binned again on a scale spanning its
// own values (a finer level, one more exchange of counts), and so on until the bin
// is small. So each question costs a few bins' counts and rows, and the results are
// those of one sorted array: exact, whatever the scales and the number of ranks. One
// process is the same code with one rank.
//
// Every member but size() is collective when a reducer is given: every rank calls the
// same members with the same arguments in the same order.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "engine/dist/reducer.hpp"
#include "engine/exec/executor.hpp"
#include "engine/screen/evaluation.hpp"
#include "engine/screen/metrics.hpp"

namespace mountscreen::screen {

class BreakpointSweep {
 public:
  // A bin is opened when its rows take about the bytes of a finer level's counts (9
  // bytes a row against 16 a bin).
  static constexpr std::uint64_t kOpenRows = 2 * kMetricBins;

  // This rank's breakpoints and, per breakpoint, 1 when its row's metric is above the
  // limit threshold (it counts against the RPI when included, for it when not). NaN
  // breakpoints (a row no offset includes) are dropped. `executor` and `reducer` are
  // not owned and may be null (the caller's thread; one process). Collective.
  BreakpointSweep(const std::vector<double>& breakpoints, const std::vector<std::uint8_t>& above,
                  exec::Executor* executor, dist::Reducer* reducer,
                  std::uint64_t open_rows = kOpenRows);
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
  // the lowest such k; 0 when no gap is usable. The gaps at the bins' edges are known
  // from the counts; inside a bin the count is bounded by those at its edges less its
  // rows, and only the bins whose bound can beat the best edge are searched.
  std::uint64_t fewest_misjudged(double slo, double shi);

 private:
  // This level's k-th breakpoint (0-based, k < E) and the next (+inf for the last).
  std::pair<double, double> select(std::uint64_t k);
  // #{b < s} and #{b <= s}.
  std::uint64_t count_below(double s);
  std::uint64_t count_at_most(double s);
  // The gaps k < E usable in [slo, shi] are the tie ends in [lo, hi]; empty when lo > hi.
  struct Window {
    std::int64_t lo = 0, hi = -1;
    [[nodiscard]] bool has(std::uint64_t k) const {
      return lo <= static_cast<std::int64_t>(k) && static_cast<std::int64_t>(k) <= hi;
    }
  };
  Window window(double slo, double shi);
  // Whether no breakpoint ties with bp(k) above it: bp(k) < bp(k+1) (k < E).
  bool tie_end(std::uint64_t k);

  // The search of fewest_misjudged over this level's breakpoints, which follow `before`
  // others with `d` misjudged (less BT) after them.
  struct Search;
  void search(Search& s, std::uint64_t before, std::int64_t d);

  [[nodiscard]] std::uint64_t in_bin(std::size_t b) const { return below_[b + 1] - below_[b]; }
  [[nodiscard]] bool opens(std::size_t b) const { return in_bin(b) <= open_rows_; }
  // An opened bin's breakpoints of every rank, sorted, with their "above" flags.
  const std::vector<std::pair<double, std::uint8_t>>& sorted(std::size_t b);
  // The finer level of a bin too large to open. Collective on first use.
  BreakpointSweep& finer(std::size_t b);
  // The least and the largest breakpoint of a bin that holds some.
  double least(std::size_t b);
  double largest(std::size_t b);

  // The breakpoints as the metric of valid rows ("included": above the limit), their bins
  // summed over the ranks; sets min_ and max_ (declared first, so set before it).
  static RuleSetRows binned_rows(const std::vector<double>& breakpoints,
                                 const std::vector<std::uint8_t>& above, dist::Reducer* reducer,
                                 double& min, double& max);

  exec::Executor* executor_;
  dist::Reducer* reducer_;
  std::uint64_t open_rows_;
  double min_ = 0.0, max_ = 0.0;  // bp(1) and bp(E), over every rank (when E > 0)
  RuleSetRows rows_;
  std::uint64_t total_ = 0;
  BinnedMetric binned_;
  std::vector<std::uint64_t> below_;  // per bin (and one past the last): breakpoints below it
  std::map<std::size_t, std::vector<std::pair<double, std::uint8_t>>> sorted_;
  std::map<std::size_t, std::unique_ptr<BreakpointSweep>> finer_;
};

}  // namespace mountscreen::screen
