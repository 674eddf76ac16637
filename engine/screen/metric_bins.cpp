#include "engine/screen/metric_bins.hpp"

#include <algorithm>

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

void MetricBinCounter::add(const double* metric, const std::uint8_t* flags, std::size_t n) {
  std::uint32_t* c = counts_.data();
  constexpr std::size_t kInvalid = 2 * kMetricBins;
  for (std::size_t i = 0; i < n; ++i) {
    // Arithmetic, not a branch: validity is as random as the data.
    const std::size_t valid = flags[i] & kValid;
    const std::size_t slot = 2 * scale_.bin(metric[i]) + ((flags[i] & kIncluded) >> 1);
    ++c[valid * slot + (1 - valid) * kInvalid];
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
