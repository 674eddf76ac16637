#include "engine/discover/row_order.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>

namespace mountscreen::discover {

namespace {
constexpr int kDigitBits = 11;  // 2048 buckets: the counts and the write heads stay in L1
constexpr std::uint64_t kDigitMask = (std::uint64_t{1} << kDigitBits) - 1;
constexpr int kPasses = 3;  // 33 bits cover the 32-bit float key above the row
constexpr int kKeyShift = 32;

using Counts = std::array<std::array<std::uint32_t, kDigitMask + 1>, kPasses>;

void count_digits(Counts& count, std::uint64_t x) {
  for (int p = 0; p < kPasses; ++p)
    ++count[static_cast<std::size_t>(p)][(x >> (kKeyShift + p * kDigitBits)) & kDigitMask];
}

// The radix passes over the keys above bit 32 of `a` (stable), from the digit counts
// of every pass (a digit's count does not depend on the order, so the passes need no
// counting reads of their own). The result ends in `a`; `b` is scratch.
void scatter(Counts& count, std::vector<std::uint64_t>& a, std::vector<std::uint64_t>& b) {
  const std::size_t n = a.size();
  b.resize(n);
  for (int p = 0; p < kPasses && n > 0; ++p) {
    const int shift = kKeyShift + p * kDigitBits;
    auto& c = count[static_cast<std::size_t>(p)];
    if (c[(a[0] >> shift) & kDigitMask] == n) continue;  // one digit: nothing to move
    std::uint32_t sum = 0;
    for (auto& d : c) {
      const std::uint32_t k = d;
      d = sum;
      sum += k;
    }
    for (const std::uint64_t x : a) b[c[(x >> shift) & kDigitMask]++] = x;
    a.swap(b);
  }
}
}  // namespace

void sort_rows(const std::vector<double>& v, const std::vector<double>& other, const RowMask& mask,
               std::vector<std::uint64_t>& keys, std::vector<std::uint64_t>& scratch,
               std::vector<std::uint32_t>& order) {
  std::vector<std::uint64_t>& a = keys;
  std::vector<std::uint64_t>& b = scratch;
  Counts count{};
  a.resize(v.size());
  std::size_t n = 0;
  const bool masked = !mask.empty();
  for (std::size_t i = 0; i < v.size(); ++i) {
    if ((masked && !mask[i]) || std::isnan(v[i]) || std::isnan(other[i])) continue;
    // + 0.0: -0.0 and +0.0 get one key.
    const auto f = std::bit_cast<std::uint32_t>(static_cast<float>(v[i] + 0.0));
    const std::uint32_t key = (f & 0x80000000u) ? ~f : (f | 0x80000000u);
    const std::uint64_t x = (std::uint64_t{key} << kKeyShift) | i;
    a[n++] = x;
    count_digits(count, x);
  }
  a.resize(n);
  scatter(count, a, b);
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(a[i]);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && (a[j] >> kKeyShift) == (a[i] >> kKeyShift)) ++j;
    // A run keeps the rows ascending (the sort is stable): reading v along it is
    // sequential, and a run of one double (a value repeated in many rows) needs no sort.
    const auto differs = [&](std::size_t k) { return v[order[k]] != v[order[i]]; };
    bool mixed = false;
    for (std::size_t k = i + 1; k < j && !mixed; ++k) mixed = differs(k);
    if (mixed)
      std::sort(order.begin() + static_cast<std::ptrdiff_t>(i),
                order.begin() + static_cast<std::ptrdiff_t>(j),
                [&](std::uint32_t x, std::uint32_t y) { return v[x] < v[y]; });
    i = j;
  }
}

std::int64_t MetricOrder::count_at_most(const std::vector<double>& metric, double t) const {
  std::size_t lo = 0, hi = row.size();
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (metric[row[mid]] <= t)
      lo = mid + 1;
    else
      hi = mid;
  }
  return static_cast<std::int64_t>(lo);
}

void order_metric(const std::vector<double>& metric, const std::vector<double>& other,
                  const RowMask& mask, MetricOrder& out, std::vector<std::uint64_t>& keys,
                  std::vector<std::uint64_t>& scratch) {
  sort_rows(metric, other, mask, keys, scratch, out.row);
  out.pos.assign(metric.size(), kNoPosition);
  const std::size_t n = out.row.size();
  for (std::size_t k = 0; k < n; ++k) out.pos[out.row[k]] = static_cast<std::uint32_t>(k);
  out.rank2.clear();
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && metric[out.row[j]] == metric[out.row[i]]) ++j;
    if (j - i > 1 && out.rank2.empty()) {  // the first tie: from here on, a table
      out.rank2.resize(n);
      for (std::size_t k = 0; k < i; ++k) out.rank2[k] = static_cast<std::uint32_t>(2 * k + 2);
    }
    if (!out.rank2.empty())
      for (std::size_t k = i; k < j; ++k) out.rank2[k] = static_cast<std::uint32_t>(i + 1 + j);
    i = j;
  }
}

KeyMap::KeyMap(double lo_value, double hi_value) {
  const double span = hi_value - lo_value;
  if (std::isfinite(span) && span > 0) {
    linear = true;
    lo = lo_value;
    scale = kTop / span;
    return;
  }
  base = ordered_bits(lo_value);
  const std::uint64_t bits = ordered_bits(hi_value) - base;
  shift = std::max(0, static_cast<int>(std::bit_width(bits)) - 32);
  exact = shift == 0;
}

SortStats sort_positions(const std::vector<double>& v, const MetricOrder& ord, const KeyMap& keys,
                         std::vector<std::uint64_t>& items, std::vector<std::uint64_t>& scratch) {
  Counts count{};
  SortStats st;
  items.resize(ord.size());
  std::size_t n = 0;
  const std::uint32_t* pos = ord.pos.data();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::uint32_t p = pos[i];
    if (p == kNoPosition) continue;
    const double d = v[i];
    if (std::isnan(d)) {
      ++st.missing;
      continue;
    }
    const std::uint64_t x = (std::uint64_t{keys(d)} << kKeyShift) | p;
    items[n++] = x;
    count_digits(count, x);
  }
  items.resize(n);
  if (st.missing > 0) return st;
  scatter(count, items, scratch);
  return st;
}

}  // namespace mountscreen::discover
