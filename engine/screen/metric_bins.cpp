#include "engine/screen/metric_bins.hpp"

#include <algorithm>
#include <optional>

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

KeyRange BinScale::keys_of(std::size_t b) const {
  constexpr std::uint64_t kMax = ~std::uint64_t{0};
  // The first key of bin i, or none when it lies past the largest key (the bin is empty).
  const auto first_key = [&](std::uint64_t i) -> std::optional<std::uint64_t> {
    if (i > (kMax >> shift)) return std::nullopt;
    const std::uint64_t offset = i << shift;
    if (offset > kMax - lo) return std::nullopt;
    return lo + offset;
  };
  KeyRange r;
  if (b > 0) {
    const auto first = first_key(b);
    if (!first) return {1, 0};
    r.lo = *first;
  }
  if (b + 1 < kMetricBins) {
    if (const auto next = first_key(b + 1)) r.hi = *next - 1;
  }
  return r;
}

std::vector<std::uint8_t> bins_reached(const BinScale& scale, const std::vector<KeyRange>& ranges) {
  std::vector<std::uint8_t> reached(kMetricBins + 1, 0);
  for (const KeyRange& r : ranges) {
    if (r.lo > r.hi) continue;
    const std::size_t last = scale.bin_of_key(r.hi);
    for (std::size_t b = scale.bin_of_key(r.lo); b <= last; ++b) reached[b] = 1;
  }
  return reached;
}

namespace {

// Per row of a block, 1 when its cell lies in `spans`: branch-free, vectorised.
MS_VECTOR_CLONES void hits_of(const std::uint32_t* cell, std::size_t m,
                              std::span<const CellSpan> spans, std::uint8_t* hit) {
  for (std::size_t i = 0; i < m; ++i) hit[i] = 0;
  for (const CellSpan& s : spans) {
    const std::uint32_t lo = s.lo, size = s.size;
    for (std::size_t i = 0; i < m; ++i) hit[i] |= cell[i] - lo < size ? 1 : 0;
  }
}

// The rows of one block (their cells from bin_cells) that lie in `spans`. About one row
// in twenty does (the bins near a threshold), scattered: a branch per row or per eight
// rows mispredicted often enough to make this twice the cost of the counting, so every
// row is copied and only the hits advance the output (no branch); a block without a
// hit is skipped whole.
void gather_block(const std::uint32_t* cell, const double* metric, std::size_t m,
                  std::span<const CellSpan> spans, GatheredRows& out) {
  if (spans.empty()) return;
  std::uint8_t hit[kCellBlock];
  hits_of(cell, m, spans, hit);
  std::uint8_t any = 0;
  for (std::size_t i = 0; i < m; ++i) any |= hit[i];
  if (any == 0) return;
  double values[kCellBlock];
  std::uint32_t cells[kCellBlock];
  std::size_t n = 0;
  for (std::size_t i = 0; i < m; ++i) {
    values[n] = metric[i];
    cells[n] = cell[i];
    n += hit[i];
  }
  out.values.insert(out.values.end(), values, values + n);
  out.cells.insert(out.cells.end(), cells, cells + n);
}

}  // namespace

std::vector<CellSpan> cell_spans(const std::vector<std::uint8_t>& chosen) {
  std::vector<CellSpan> spans;
  for (std::size_t b = 0; b < std::min(chosen.size(), kMetricBins); ++b) {
    if (chosen[b] == 0) continue;
    std::size_t e = b;
    while (e + 1 < std::min(chosen.size(), kMetricBins) && chosen[e + 1] != 0) ++e;
    spans.push_back(
        {static_cast<std::uint32_t>(2 * b), static_cast<std::uint32_t>(2 * (e - b + 1))});
    b = e;
  }
  return spans;
}

MS_VECTOR_CLONES void bin_cells(const BinScale& scale, const double* x, const std::uint8_t* f,
                                std::size_t n, std::uint32_t* cell) {
  const BinScale s = scale;  // in registers: the stores below cannot change it
  for (std::size_t i = 0; i < n; ++i) {
    // Arithmetic, not a branch: validity is as random as the data.
    const std::uint32_t valid = f[i] & kValid;
    const auto b = static_cast<std::uint32_t>(2 * s.bin(x[i])) + ((f[i] & kIncluded) >> 1);
    cell[i] = valid * b + (1 - valid) * kInvalidCell;
  }
}

void MetricBinCounter::add(const double* metric, const std::uint8_t* flags, std::size_t n,
                           std::span<const CellSpan> spans, GatheredRows* out) {
  std::uint32_t* c = counts_.data();
  std::uint32_t cell[kCellBlock];
  for (std::size_t start = 0; start < n; start += kCellBlock) {
    const std::size_t m = std::min(kCellBlock, n - start);
    bin_cells(scale_, metric + start, flags + start, m, cell);
    for (std::size_t i = 0; i < m; ++i) ++c[cell[i]];
    if (out != nullptr) gather_block(cell, metric + start, m, spans, *out);
  }
}

void gather_rows(const BinScale& scale, const double* metric, const std::uint8_t* flags,
                 std::size_t n, std::span<const CellSpan> spans, GatheredRows& out) {
  std::uint32_t cell[kCellBlock];
  for (std::size_t start = 0; start < n; start += kCellBlock) {
    const std::size_t m = std::min(kCellBlock, n - start);
    bin_cells(scale, metric + start, flags + start, m, cell);
    gather_block(cell, metric + start, m, spans, out);
  }
}

void MetricBinCounter::add_into(MetricBins& out) const {
  if (!out.built()) {
    out.scale = scale_;
    out.included.assign(kMetricBins, 0);
    out.excluded.assign(kMetricBins, 0);
  }
  for (std::size_t b = 0; b < kMetricBins; ++b) {
    out.excluded[b] += counts_[2 * b];
    out.included[b] += counts_[2 * b + 1];
  }
}

void MetricBinCounter::flush_into(MetricBins& out) {
  add_into(out);
  std::fill(counts_.begin(), counts_.end(), 0);
}

}  // namespace mountscreen::screen
