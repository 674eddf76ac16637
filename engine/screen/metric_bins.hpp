// The valid rows' metric values (VDV, m/s^1.75) counted per bin, included and
// excluded apart, in the same pass that evaluates the rules; thresholds and order
// statistics then need one more pass over the rows of the few bins involved instead
// of several passes over every row (one per count, selection level and threshold):
// BinnedMetric in metrics.hpp.
//
// Exactness does not depend on the bins: a bin is only ever used whole (every value
// in it is below, or above, a threshold) or opened (its values gathered and compared
// one by one). The binning only has to be monotone; its scale decides how many values
// a bin holds, so how much a gather costs.
#pragma once
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace mountscreen::screen {

// An order-preserving key of a double: key(a) < key(b) when a < b (-0.0 sorts just
// below +0.0, which compare equal; NaN above +inf).
inline std::uint64_t order_key(double v) {
  // Branch-free: negatives flip every bit, non-negatives only the sign bit.
  const auto u = std::bit_cast<std::uint64_t>(v);
  const std::uint64_t negative = std::uint64_t{0} - (u >> 63);
  return u ^ (negative | (std::uint64_t{1} << 63));
}

inline constexpr int kMetricBinBits = 14;
inline constexpr std::size_t kMetricBins = std::size_t{1} << kMetricBinBits;

// An interval of order keys, both ends included.
struct KeyRange {
  std::uint64_t lo = 0, hi = ~std::uint64_t{0};
  bool operator==(const KeyRange&) const = default;
};

// bin(v) = (key(v) - lo) >> shift, clamped to [0, kMetricBins): monotone in v for
// every scale, so any scale is correct; one that spans the data's range spreads the
// values (the order keys are roughly logarithmic in |v|).
struct BinScale {
  std::uint64_t lo = 0;
  int shift = 64 - kMetricBinBits;  // without a range: the keys' top bits

  // A scale whose bins span [min, max] (finite or not, min <= max).
  static BinScale covering(double min, double max);
  [[nodiscard]] std::size_t bin(double v) const {
    // + 0.0: -0.0 and +0.0 compare equal, so they must share a bin.
    return bin_of_key(order_key(v + 0.0));
  }
  [[nodiscard]] std::size_t bin_of_key(std::uint64_t k) const {
    const std::uint64_t d = (k >= lo ? k - lo : 0) >> shift;
    return d < kMetricBins ? static_cast<std::size_t>(d) : kMetricBins - 1;
  }
  // The order keys bin `b` holds, both ends included (the edge bins reach 0 and 2^64 - 1).
  [[nodiscard]] KeyRange keys_of(std::size_t b) const;
  bool operator==(const BinScale&) const = default;
};

// Counts per bin of the valid rows, included and excluded apart.
struct MetricBins {
  BinScale scale;
  std::vector<std::int64_t> included, excluded;  // kMetricBins each (empty: not built)

  [[nodiscard]] bool built() const { return !included.empty(); }
};

// A row's counter cell: 2 * bin + included for a valid row, kInvalidCell for another
// (MetricBinCounter counts per cell; a gathered row carries its cell).
//
// Rows of chosen bins, as one thread gathered them: each row's value and cell.
struct GatheredRows {
  std::vector<double> values;
  std::vector<std::uint32_t> cells;
};

// The valid rows of chosen bins, kept by a scan that keeps no per-row metric (see
// EvaluateOptions::keep_rows), in the parts its threads gathered (not merged: the
// order inside a bin changes no result, and a merged copy would be fresh memory).
struct GatheredBins {
  // Per bin (kMetricBins, + 1 for the invalid cell): 1 when every valid row of the bin
  // is in `parts`.
  std::vector<std::uint8_t> complete;
  std::vector<GatheredRows> parts;

  [[nodiscard]] bool has(std::size_t bin) const { return !complete.empty() && complete[bin] != 0; }
};

// Per bin, whether any of `ranges` (read in `scale`) reaches it; kMetricBins + 1 entries,
// the last (the invalid cell's, see bin_cells) always 0.
std::vector<std::uint8_t> bins_reached(const BinScale& scale, const std::vector<KeyRange>& ranges);

// Per row its cell (2 * bin + included for a valid row, kInvalidCell for another); rows
// a block (at most kCellBlock) at a time, vectorised.
inline constexpr std::uint32_t kInvalidCell = 2 * kMetricBins;
inline constexpr std::size_t kCellBlock = 256;
void bin_cells(const BinScale& scale, const double* metric, const std::uint8_t* flags,
               std::size_t n, std::uint32_t* cell);

// A run of chosen bins as the cells of their rows: cell c is in it when c - lo < size
// (unsigned; the invalid cell never is).
struct CellSpan {
  std::uint32_t lo = 0, size = 0;
};
// The maximal runs of the bins `chosen` (bins_reached) marks.
std::vector<CellSpan> cell_spans(const std::vector<std::uint8_t>& chosen);

// Appends to `out` the valid rows of `n` whose bins lie in `spans`.
void gather_rows(const BinScale& scale, const double* metric, const std::uint8_t* flags,
                 std::size_t n, std::span<const CellSpan> spans, GatheredRows& out);

// A worker's counts while it evaluates: 32-bit, per cell (interleaved [2 * bin +
// included], one more cell for the invalid rows, so the loop has no branch); added into MetricBins
// after each read.
class MetricBinCounter {
 public:
  explicit MetricBinCounter(BinScale scale) : scale_(scale), counts_(2 * kMetricBins + 1, 0) {}
  // `metric` per row (any value where the row is invalid), `flags` kValid | kIncluded.
  // With `spans`, the valid rows of their bins are also appended to `out`.
  void add(const double* metric, const std::uint8_t* flags, std::size_t n,
           std::span<const CellSpan> spans = {}, GatheredRows* out = nullptr);
  [[nodiscard]] const BinScale& scale() const { return scale_; }
  // Adds the counts into `out` (sized on first use) and clears them.
  void flush_into(MetricBins& out);
  // Adds the counts into `out` (sized on first use), keeping them.
  void add_into(MetricBins& out) const;

 private:
  BinScale scale_;
  std::vector<std::uint32_t> counts_;
};

}  // namespace mountscreen::screen
