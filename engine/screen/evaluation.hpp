// Applying rule sets to every row of a dataset, in one pass over the data: the
// columns all rule sets need are read once per batch (projection: nothing else is
// read), each rule set's compiled program runs over the batch. evaluate() runs a
// ScanPipeline (scan_pipeline.hpp: its stages, threads, memory bound and error rule);
// the results are the same for any thread count, and of several damaged chunks the
// first in file order is reported. A requirement that a batch's column statistics
// decide (always or never holds, no NaN possible) is not evaluated there, and a column
// that only such requirements read is not even read.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "engine/exec/executor.hpp"
#include "engine/expr/bound.hpp"
#include "engine/io/dataset.hpp"
#include "engine/screen/metric_bins.hpp"

namespace mountscreen::screen {

// A vector allocator whose resize() leaves new elements uninitialised: the per-row
// outputs are sized once and then written slice by slice by the workers, so their
// pages are first touched (faulted in, zeroed by the kernel) on every core at once
// instead of by one memset on the calling thread. Elements given a value
// (push_back, assign, initializer lists) are constructed as usual.
template <class T>
struct UninitializedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitializedAllocator<U>;
  };
  UninitializedAllocator() = default;
  template <class U>
  UninitializedAllocator(const UninitializedAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
template <class T>
using RowVector = std::vector<T, UninitializedAllocator<T>>;

inline constexpr std::uint8_t kValid = 1;
inline constexpr std::uint8_t kIncluded = 2;

// The per-row outcome of one rule set.
struct RuleSetRows {
  std::size_t n_rows = 0;           // rows evaluated
  RowVector<double> metric;         // per row, NaN when the row is invalid (empty: not kept)
  RowVector<std::uint8_t> flags;    // per row: kValid | kIncluded (empty: not kept)
  std::vector<std::int64_t> fails;  // per requirement: valid rows it fails
  std::vector<std::int64_t> alone;  // per requirement: valid rows it alone excludes
  std::vector<std::int32_t> first_failing;  // per row (when asked): requirement index or -1
  std::vector<std::int64_t> ids;  // per row (when asked): the `id` column, else the row index
  MetricBins bins;                // when asked (EvaluateOptions::metric_bins)
  GatheredBins gathered;          // when the rows are not kept (EvaluateOptions::keep_rows)
};

// Given the metric bins of batches [0, k) of every rule set (their valid rows counted per
// bin of the scan's scale, included and excluded apart), the metric key ranges whose
// valid rows the scan must keep, per rule set. Called by one thread before batch k is
// evaluated, for k = 1, then 2, 4, 8, ... while k is below the batch count: a later
// call can only narrow the earlier ones (a bin stays kept while every call's ranges
// reach it), so it should give the ranges of the larger sample it sees.
using GatherChooser =
    std::function<std::vector<std::vector<KeyRange>>(const std::vector<MetricBins>&)>;

// What a scan read and what the row-group statistics spared it.
struct ScanStats {
  std::int64_t batches = 0;
  std::int64_t chunks_read = 0;     // column chunks decoded (batches x columns read)
  std::int64_t chunks_skipped = 0;  // not read: only requirements the statistics decide use them
  std::int64_t decided = 0;         // (batch, requirement) pairs decided by statistics
};

struct EvaluateOptions {
  bool per_row_detail = false;  // fill first_failing and ids (for --explain)
  // Decodes and evaluates on its threads (not owned; null: the caller's thread only);
  // the results do not depend on their count.
  exec::Executor* executor = nullptr;
  // Decide requirements from row-group statistics where they can be (the results are
  // the same either way; see Dataset::column_ranges and expr::truth_of).
  bool use_statistics = true;
  ScanStats* stats = nullptr;  // filled when given
  // Count the valid rows per metric bin while evaluating (RuleSetRows::bins), for
  // BinnedMetric's thresholds without further passes over every row.
  bool metric_bins = false;
  // Keep every row's metric and flags (RuleSetRows::metric, flags). Without them (9 bytes
  // a row less, and nothing to pass over afterwards) the scan keeps the bins' counts and
  // the rows of the bins `gather` chooses from the first batches (RuleSetRows::gathered):
  // needs metric_bins and `gather`, and excludes per_row_detail.
  bool keep_rows = true;
  GatherChooser gather;
  // The bins' scale from the file's statistics, else the default BinScale{}, never from
  // the first batch: for ranks that each scan their own batches and add up their bins,
  // which must then share one scale (any scale is exact; one from the first batch
  // merely spreads the values better).
  bool scale_without_data = false;
  // Per rule set, the bounds of its metric to scale the bins by instead of the file's
  // statistics (empty: the file's): a rank that opened only its own parts passes
  // those of the whole dataset, so that every rank's bins share one scale.
  std::vector<std::optional<std::pair<double, double>>> metric_bounds;
};

std::vector<RuleSetRows> evaluate(const std::vector<const expr::RuleSet*>& rule_sets,
                                  const io::Dataset& data, const EvaluateOptions& options = {});

}  // namespace mountscreen::screen
