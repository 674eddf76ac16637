#include "engine/screen/metric_bins.hpp"

#include <algorithm>

#include "engine/expr/vector_clones.hpp"
#include "engine/screen/evaluation.hpp"

namespace mountscreen::screen {

BinScale BinScale::covering(double min, double max) {
  BinScale s;
  s.lo = order_key(min + 0.0);
  const std::uint64_t hi = order_key(max + 0.0);
  const std::uint64_t span = hi > s.lo ? hi - s.lo : 0;
  s.shift = std::max(0, static_cast<int>(std::bit_width(span)) - kMetricBinBits);
  return s;
}

MS_VECTOR_CLONES void bin_slots(const BinScale& scale, const double* x, const std::uint8_t* f,
                                std::size_t n, std::uint32_t* slot) {
  const BinScale s = scale;  // in registers: the stores below cannot change it
  for (std::size_t i = 0; i < n; ++i) {
    // Arithmetic, not a branch: validity is as random as the data.
    const std::uint32_t valid = f[i] & kValid;
    const auto b = static_cast<std::uint32_t>(2 * s.bin(x[i])) + ((f[i] & kIncluded) >> 1);
    slot[i] = valid * b + (1 - valid) * kInvalidSlot;
  }
}

void MetricBinCounter::add(const double* metric, const std::uint8_t* flags, std::size_t n) {
  std::uint32_t* c = counts_.data();
  std::uint32_t slot[kSlotBlock];
  for (std::size_t start = 0; start < n; start += kSlotBlock) {
    const std::size_t m = std::min(kSlotBlock, n - start);
    bin_slots(scale_, metric + start, flags + start, m, slot);
    for (std::size_t i = 0; i < m; ++i) ++c[slot[i]];
  }
}

void MetricBinCounter::flush_into(MetricBins& out) {
  if (!out.built()) {
    out.scale = scale_;
    out.included.assign(kMetricBins, 0);
    out.excluded.assign(kMetricBins, 0);
  }
  for (std::size_t b = 0; b < kMetricBins; ++b) {
    out.excluded[b] += counts_[2 * b];
    out.included[b] += counts_[2 * b + 1];
  }
  std::fill(counts_.begin(), counts_.end(), 0);
}

}  // namespace mountscreen::screen
