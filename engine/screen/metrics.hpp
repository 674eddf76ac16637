// Screening metrics (docs/screening.md, after Longoni et al. 2022). For one rule
// set over the valid rows of a dataset, with metric m (VDV) and a threshold T:
//   acceptable <=> m <= T
//   BT(T)   = #acceptable
//   AT-I(T) = #{included, m > T}      (above threshold but included)
//   BT-E(T) = #{excluded, m <= T}     (below threshold but excluded)
//   RPI(T)  = (AT-I + BT-E) / BT      (undefined when BT = 0; 0 is perfect)
// Switch-over threshold T*: the smallest metric value in the data with
// BT-E(T) >= AT-I(T). Since BT-E - AT-I = BT - #included, T* is the order statistic
// of rank #included; undefined when nothing or everything is included.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/dist/reducer.hpp"
#include "engine/exec/executor.hpp"
#include "engine/screen/evaluation.hpp"

namespace mountscreen::screen {

struct Counts {
  std::int64_t total = 0, valid = 0, invalid = 0, included = 0, excluded = 0;
};

struct AtThreshold {
  double threshold = 0.0;
  std::int64_t bt = 0, at_i = 0, bt_e = 0;
  double rpi = 0.0;        // NaN when bt == 0
  double precision = 0.0;  // #(included and acceptable) / #included (NaN when none)
  double recall = 0.0;     // #(included and acceptable) / #acceptable (NaN when none)
};

struct Switchover {
  bool defined = false;
  std::string reason;  // why not, when undefined
  AtThreshold at;
};

Counts count(const RuleSetRows& rows);
// The figures at threshold t from its counts: bt acceptable rows (valid, metric <= t),
// `included` rows included, `included_ok` of them acceptable (for callers that count
// the rows themselves, e.g. discovery's fused passes over many candidates).
AtThreshold at_from_counts(double t, std::int64_t bt, std::int64_t included,
                           std::int64_t included_ok);
AtThreshold at_threshold(const RuleSetRows& rows, double threshold);
Switchover switchover(const RuleSetRows& rows);

// The p-th percentile (0..100) with linear interpolation between order statistics
// (numpy's default, DuckDB's quantile_cont). NaN for no values.
double percentile(std::vector<double> values, double p);

// The metric values of the valid rows a rule set includes.
std::vector<double> included_metric(const RuleSetRows& rows);

// percentile(included_metric(rows), p), without copying the values out.
double included_percentile(const RuleSetRows& rows, double p);

// The k-th smallest (0-based) metric value over the rows whose flags hold every bit of
// `need`, and the (k+1)-th (the k-th again when there is none); k < that row count.
// By bucketing between the minimum and the maximum and selecting inside the one
// bucket that holds rank k: a few linear passes without copying every value.
std::pair<double, double> select_metric(const RuleSetRows& rows, std::uint8_t need, std::size_t k);

// Over rows evaluated without kept rows (EvaluateOptions::keep_rows), the valid rows of
// the given bins (ascending), read again from the data: for a result that needs a bin
// the scan did not gather (the first batch misled the chooser: rows sorted by the
// metric, say). The rows come back with the same bin scale.
using Regather = std::function<GatheredBins(const std::vector<std::size_t>& bins)>;

// The rows counted in bins: valid (= total), included and excluded.
Counts binned_counts(const MetricBins& bins);

// The order keys between which the whole data's value of rank `share` (0..1, of the rows
// holding every flag of `need`) lies with near certainty when the rows are in random
// order, from the bins of a sample of them (the rows scanned so far): the keys of the
// sample's bins from share - d to share + d, d eight standard errors of that rank,
// sqrt(share (1 - share) unseen / m) for m rows of the selection, `unseen` (0..1) the
// share of the whole data's rows the sample does not hold (1: unknown), the variance
// counted twice when the share is itself estimated from the sample
// (`share_from_sample`: the switch-over's). Everything when the sample holds no such row.
KeyRange estimate_rank_keys(const MetricBins& sample, std::uint8_t need, double share,
                            bool share_from_sample, double unseen);

// The same metrics from the rows' bins (RuleSetRows::bins, counted during evaluation):
// the counts come from the bins alone; an order statistic or a threshold opens the one
// or two bins it falls in with a pass over the rows (on every core), and bins
// announced beforehand are opened together in one pass. Results equal the functions
// above exactly, whatever the bins' scale.
class BinnedMetric {
 public:
  // `rows` must hold built bins (else std::logic_error) and outlive this; each
  // gathering pass is cut into parts run on `executor` (not owned; null: the caller's
  // thread; the results do not depend on it). Over rows evaluated without kept rows,
  // a bin the scan did not gather is read again through `regather` (std::logic_error
  // without one); regathers() counts those extra reads.
  // Memory: the opened bins' values, a few hundred to a few thousand per bin for a
  // scale that spans the data; all of them in the worst case (every row in one bin).
  //
  // With a `reducer` (not owned), `rows` is this rank's share of the rows with the
  // bins of all ranks (every rank calls the same members in the same order: each
  // opening of bins is collective): the rows of every opened bin come from every
  // rank (dist::Reducer::all_gather), so the results are those of all the ranks' rows
  // in one process, while the metric column itself never leaves its rank.
  explicit BinnedMetric(const RuleSetRows& rows, exec::Executor* executor = nullptr,
                        Regather regather = {}, dist::Reducer* reducer = nullptr);

  [[nodiscard]] Counts counts() const { return counts_; }
  [[nodiscard]] int regathers() const { return regathers_; }
  // Announce a select(need, k) or an at(t) to come: their bins join the next pass.
  void want_select(std::uint8_t need, std::size_t k);
  void want_at(double t);
  // As select_metric(rows, need, k).
  std::pair<double, double> select(std::uint8_t need, std::size_t k);
  // As at_threshold(rows, t).
  AtThreshold at(double t);
  // As switchover(rows) and included_percentile(rows, p).
  Switchover switchover();
  double included_percentile(double p);
  // The ranks included_percentile(p) and switchover() select (none when undefined).
  void want_included_percentile(double p);
  void want_switchover();

  // The valid rows of one opened bin (of every rank, with a reducer), in no order.
  struct BinRows {
    std::vector<double> values;
    std::vector<std::uint8_t> included;  // per value: 1 when its row is included
  };
  // Announce rows_in(bin) to come: the bin joins the next pass.
  void want_bin(std::size_t bin);
  // The valid rows of `bin`, opening it (and every wanted bin) when it is not open; valid
  // until this BinnedMetric is destroyed. Collective when the bin is not open yet.
  const BinRows& rows_in(std::size_t bin);

 private:
  struct Rank {
    std::size_t bin = 0;     // the bin holding rank k
    std::size_t within = 0;  // k's rank inside it
    std::size_t next = 0;    // the next bin holding a value of `need` (kMetricBins: none)
  };
  [[nodiscard]] std::int64_t count_in(std::size_t b, std::uint8_t need) const;
  [[nodiscard]] Rank locate(std::uint8_t need, std::size_t k) const;
  void want_rank(const Rank& r, std::uint8_t need);
  void open(std::size_t bin);  // opens `bin` and every wanted bin in one pass
  // This rank's rows of the bins `todo` (flagged in `opening`) into their open_bins_.
  void collect(const std::vector<std::size_t>& todo, const std::vector<std::uint8_t>& opening);
  // Replaces open_bins_[first, first + count) by the union of every rank's.
  void share(std::size_t first, std::size_t count);
  const BinRows& rows_of(std::size_t bin) const {
    return open_bins_[static_cast<std::size_t>(open_index_[bin])];
  }

  const RuleSetRows& rows_;
  const MetricBins& bins_;
  exec::Executor* executor_;
  Regather regather_;
  dist::Reducer* reducer_;
  int regathers_ = 0;
  Counts counts_;
  std::vector<std::size_t> wanted_;
  std::vector<std::int32_t> open_index_;  // per bin: its index in open_bins_, or -1 (not open)
  std::vector<BinRows> open_bins_;
};

}  // namespace mountscreen::screen
