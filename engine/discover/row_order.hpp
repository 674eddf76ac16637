#pragma once
// Rows in the order of their values, for rank's order statistics and Spearman ranks:
// stable LSD radix sorts of (32-bit key << 32 | payload), then each run of equal keys
// ordered by the exact double where keys can be shared by unequal values. The keys
// never decrease as the value grows, so this is the order std::sort gives on the
// doubles (with -0.0 == +0.0). sort_rows orders the metric (float keys, row payloads)
// once per ranking; sort_positions orders each column (keys spread over the column's
// range, metric positions as payloads).

#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

#include "engine/discover/table.hpp"

namespace mountscreen::discover {

// Rows i (mask empty or mask[i] != 0, v[i] and other[i] not NaN) in ascending v[i] into
// `order`. `keys` ends holding the sorted radix keys, one per entry of `order`, of which
// only the float key (key >> 32) is meaningful: equal doubles have equal float keys, so
// runs of ties are found from them without reading v except where two keys tie. `scratch`: reused
// between calls. v, other and mask have one entry per row (mask may be empty); fewer than 2^32
// rows.
void sort_rows(const std::vector<double>& v, const std::vector<double>& other, const RowMask& mask,
               std::vector<std::uint64_t>& keys, std::vector<std::uint64_t>& scratch,
               std::vector<std::uint32_t>& order);

// No position: a row the ranking does not count.
inline constexpr std::uint32_t kNoPosition = 0xFFFFFFFFu;

// The metric's ascending order over the rows a ranking counts, as positions. A column's
// sort carries the metric position of each row instead of the row (sort_positions), so
// its Spearman ranks and whether a row is acceptable (metric <= t: position < the count
// of metric values <= t) are read off the sorted items in order, with no lookup per row.
struct MetricOrder {
  std::vector<std::uint32_t> pos;    // per row: its position, kNoPosition when not counted
  std::vector<std::uint32_t> row;    // per position: the row
  std::vector<std::uint32_t> rank2;  // per position: twice its average rank (ties share the
                                     // mean of their ranks); empty when no two values tie
  [[nodiscard]] std::size_t size() const { return row.size(); }
  [[nodiscard]] std::uint32_t twice_rank(std::uint32_t p) const {
    return rank2.empty() ? 2 * p + 2 : rank2[p];
  }
  // The positions whose metric is <= t (0 for NaN t): a prefix, by the order.
  [[nodiscard]] std::int64_t count_at_most(const std::vector<double>& metric, double t) const;
};

// The order of `metric` over the rows sort_rows(metric, other, mask) keeps (fewer than
// 2^31 rows). keys, scratch: reused between calls.
void order_metric(const std::vector<double>& metric, const std::vector<double>& other,
                  const RowMask& mask, MetricOrder& out, std::vector<std::uint64_t>& keys,
                  std::vector<std::uint64_t>& scratch);

// A 32-bit key for the doubles of [lo, hi] (neither NaN, lo <= hi), nondecreasing in
// the value: equal values get equal keys (-0.0 and +0.0 too), unequal ones may share a
// key unless `exact`. Values outside [lo, hi] get the first or the last key, so bounds
// that are only a hint (a file's statistics) cost ties, never the order. A finite span is cut into
// 2^32 equal steps, so the keys resolve the values at (hi - lo) / 2^32 wherever they lie (the
// leading bits of the double would resolve a column that crosses zero to 20 bits of mantissa); an
// infinite one falls back to those bits, the order-preserving bits of the double less those of lo,
// shifted right until the span fits (exact when no shift is needed).
struct KeyMap {
  KeyMap(double lo, double hi);
  [[nodiscard]] static std::uint64_t ordered_bits(double v) {
    const auto u = std::bit_cast<std::uint64_t>(v + 0.0);  // + 0.0: one key for both zeros
    return (u >> 63) != 0 ? ~u : (u | (std::uint64_t{1} << 63));
  }
  [[nodiscard]] std::uint32_t operator()(double v) const {
    if (linear) {
      // Each step rounds monotonically, so the key cannot decrease as v grows.
      return static_cast<std::uint32_t>(std::clamp((v - lo) * scale, 0.0, kTop));
    }
    const std::uint64_t b = std::max(ordered_bits(v), base);
    return static_cast<std::uint32_t>(std::min<std::uint64_t>((b - base) >> shift, 0xFFFFFFFFu));
  }
  static constexpr double kTop = 4294967295.0;  // 2^32 - 1
  bool linear = false;
  double lo = 0.0, scale = 0.0;  // linear: (v - lo) * scale
  std::uint64_t base = 0;        // else: (ordered_bits(v) - base) >> shift
  int shift = 0;
  bool exact = false;
};

// What the gathering pass of sort_positions saw over the rows `ord` counts.
struct SortStats {
  std::int64_t missing = 0;  // rows with NaN in v: nothing sorted then
};

// The rows `ord` counts ascending by keys(v), as items (key << 32 | metric position) in
// `items`, unless v is NaN in some of them (`missing`: the caller orders the metric
// over the rows where both have a value and asks again). A stable LSD radix sort, so
// a run of equal keys keeps the rows' order; it needs ordering by the exact values only
// when the keys are not exact. scratch: reused between calls.
SortStats sort_positions(const std::vector<double>& v, const MetricOrder& ord, const KeyMap& keys,
                         std::vector<std::uint64_t>& items, std::vector<std::uint64_t>& scratch);

}  // namespace mountscreen::discover
