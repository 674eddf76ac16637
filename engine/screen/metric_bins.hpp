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
    const std::uint64_t k = order_key(v + 0.0);
    const std::uint64_t d = (k >= lo ? k - lo : 0) >> shift;
    return d < kMetricBins ? static_cast<std::size_t>(d) : kMetricBins - 1;
  }
  bool operator==(const BinScale&) const = default;
};

// Counts per bin of the valid rows, included and excluded apart.
struct MetricBins {
  BinScale scale;
  std::vector<std::int64_t> included, excluded;  // kMetricBins each (empty: not built)

  [[nodiscard]] bool built() const { return !included.empty(); }
};

// Per row: 2 * bin + included for a valid row, kInvalidSlot for another; rows a block
// (at most kSlotBlock) at a time, vectorised.
inline constexpr std::uint32_t kInvalidSlot = 2 * kMetricBins;
inline constexpr std::size_t kSlotBlock = 256;
void bin_slots(const BinScale& scale, const double* metric, const std::uint8_t* flags,
               std::size_t n, std::uint32_t* slot);

// A worker's counts while it evaluates: 32-bit, interleaved [2 * bin + included], one
// more slot for the invalid rows (so the loop has no branch); added into MetricBins
// after each read.
class MetricBinCounter {
 public:
  explicit MetricBinCounter(BinScale scale) : scale_(scale), counts_(2 * kMetricBins + 1, 0) {}
  // `metric` per row (any value where the row is invalid), `flags` kValid | kIncluded.
  void add(const double* metric, const std::uint8_t* flags, std::size_t n);
  // Adds the counts into `out` (sized on first use) and clears them.
  void flush_into(MetricBins& out);

 private:
  BinScale scale_;
  std::vector<std::uint32_t> counts_;
};

}  // namespace mountscreen::screen
