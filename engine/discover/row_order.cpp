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
}  // namespace

void sort_rows(const std::vector<double>& v, const std::vector<double>& other, const RowMask& mask,
               std::vector<std::uint64_t>& keys, std::vector<std::uint64_t>& scratch,
               std::vector<std::uint32_t>& order) {
  std::vector<std::uint64_t>& a = keys;
  std::vector<std::uint64_t>& b = scratch;
  // Every pass's digit counts in the gathering pass: a digit's count does not depend on
  // the order, so the passes need no counting reads of their own.
  std::vector<std::array<std::uint32_t, kDigitMask + 1>> count(kPasses);
  for (auto& c : count) c.fill(0);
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
    for (int p = 0; p < kPasses; ++p) ++count[static_cast<std::size_t>(p)][(x >> (kKeyShift + p * kDigitBits)) & kDigitMask];
  }
  a.resize(n);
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
      std::sort(order.begin() + static_cast<std::ptrdiff_t>(i), order.begin() + static_cast<std::ptrdiff_t>(j),
                [&](std::uint32_t x, std::uint32_t y) { return v[x] < v[y]; });
    i = j;
  }
}

}  // namespace mountscreen::discover
