#include "engine/discover/row_order.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace mountscreen::discover {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The reference: the kept rows' values by std::sort, compared with ==, so -0.0 and
// +0.0 are one value, as they are to the screen's comparisons.
void expect_sorted_like_std_sort(const std::vector<double>& v, const std::vector<double>& other,
                                 const RowMask& mask) {
  std::vector<double> want;
  std::vector<std::uint8_t> kept(v.size(), 0);
  for (std::size_t i = 0; i < v.size(); ++i)
    if ((mask.empty() || mask[i]) && !std::isnan(v[i]) && !std::isnan(other[i])) {
      want.push_back(v[i]);
      kept[i] = 1;
    }
  std::sort(want.begin(), want.end());
  std::vector<std::uint64_t> keys, scratch;
  std::vector<std::uint32_t> order;
  sort_rows(v, other, mask, keys, scratch, order);
  ASSERT_EQ(order.size(), want.size());
  ASSERT_EQ(keys.size(), want.size());
  std::vector<std::uint8_t> seen(v.size(), 0);
  for (std::size_t k = 0; k < order.size(); ++k) {
    ASSERT_LT(order[k], v.size());
    EXPECT_TRUE(kept[order[k]]) << "row " << order[k] << " should have been left out";
    EXPECT_FALSE(seen[order[k]]) << "row " << order[k] << " twice";
    seen[order[k]] = 1;
    EXPECT_TRUE(v[order[k]] == want[k])
        << "position " << k << ": " << v[order[k]] << " vs " << want[k];
    if (k > 0) {
      EXPECT_LE(keys[k - 1] >> 32, keys[k] >> 32) << "position " << k;
    }
    if (k > 0 && v[order[k]] == v[order[k - 1]]) {
      EXPECT_EQ(keys[k] >> 32, keys[k - 1] >> 32) << "tie at " << k;
    }
  }
}

// Values that are awkward for a float key: both zeros, denormals (0 as floats),
// magnitudes beyond float's range (infinite as floats), neighbours that round to one
// float, and infinities.
std::vector<double> awkward_values(std::size_t n, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double specials[] = {-0.0,
                             0.0,
                             kInf,
                             -kInf,
                             1e300,
                             -1e300,
                             5e-324,
                             -5e-324,
                             1e-310,
                             1.0,
                             std::nextafter(1.0, 2.0),
                             std::nextafter(1.0, 0.0),
                             3.5};
  std::uniform_int_distribution<int> pick(0, 9);
  std::uniform_int_distribution<std::size_t> which(0, std::size(specials) - 1);
  std::vector<double> v(n);
  for (double& x : v) {
    const int p = pick(rng);
    if (p == 0)
      x = specials[which(rng)];
    else if (p == 1)
      x = std::round(normal(rng) * 4.0);  // many exact ties
    else if (p == 2)
      x = 1.0 + normal(rng) * 1e-12;  // distinct doubles, one float
    else
      x = normal(rng) * 100.0;
  }
  return v;
}

TEST(RowOrderTest, MatchesStdSortOnRandomDoublesWithZerosTiesAndInfinities) {
  for (const std::size_t n : {0u, 1u, 2u, 17u, 1000u, 100000u}) {
    const auto v = awkward_values(n, static_cast<std::uint32_t>(n) + 3);
    const std::vector<double> other(n, 1.0);
    expect_sorted_like_std_sort(v, other, {});
  }
}

TEST(RowOrderTest, LeavesOutNanInEitherColumnAndMaskedRows) {
  const std::size_t n = 20000;
  auto v = awkward_values(n, 11);
  std::vector<double> other(n, 2.0);
  RowMask mask(n, 1);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> pick(0, 9);
  for (std::size_t i = 0; i < n; ++i) {
    const int p = pick(rng);
    if (p == 0) v[i] = kNaN;
    if (p == 1) v[i] = -kNaN;
    if (p == 2) other[i] = kNaN;
    if (p == 3) mask[i] = 0;
  }
  expect_sorted_like_std_sort(v, other, mask);
  expect_sorted_like_std_sort(v, other, {});
}

TEST(RowOrderTest, ConstantAndNarrowColumnsWhoseHighDigitsNeverChange) {
  // Digits that are equal across all keys are skipped: the result must not depend on it.
  const std::vector<double> constant(5000, 42.0);
  expect_sorted_like_std_sort(constant, constant, {});
  std::vector<double> narrow(5000);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(1000.0, 1000.001);
  for (double& x : narrow) x = u(rng);
  expect_sorted_like_std_sort(narrow, constant, {});
}

// The metric order: positions ascending by value over the kept rows, and twice the
// average rank per position counted directly (rows below, rows equal).
void expect_metric_order(const std::vector<double>& m, const std::vector<double>& other,
                         const RowMask& mask) {
  std::vector<std::uint64_t> keys, scratch;
  MetricOrder ord;
  order_metric(m, other, mask, ord, keys, scratch);
  std::vector<double> kept;
  for (std::size_t i = 0; i < m.size(); ++i)
    if ((mask.empty() || mask[i]) && !std::isnan(m[i]) && !std::isnan(other[i]))
      kept.push_back(m[i]);
  ASSERT_EQ(ord.size(), kept.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    const bool counted = (mask.empty() || mask[i]) && !std::isnan(m[i]) && !std::isnan(other[i]);
    if (!counted) {
      EXPECT_EQ(ord.pos[i], kNoPosition) << "row " << i;
      continue;
    }
    ASSERT_NE(ord.pos[i], kNoPosition) << "row " << i;
    EXPECT_EQ(ord.row[ord.pos[i]], i);
    const auto below = std::count_if(kept.begin(), kept.end(), [&](double x) { return x < m[i]; });
    const auto equal = std::count_if(kept.begin(), kept.end(), [&](double x) { return x == m[i]; });
    // Average rank of a tie group: below + (equal + 1) / 2, doubled.
    EXPECT_EQ(ord.twice_rank(ord.pos[i]), static_cast<std::uint32_t>(2 * below + equal + 1))
        << "row " << i;
  }
  for (const double t : {-1.0, 0.0, 0.5, 3.0, kInf, kNaN}) {
    const auto want = std::count_if(kept.begin(), kept.end(), [&](double x) { return x <= t; });
    EXPECT_EQ(ord.count_at_most(m, t), want) << "t = " << t;
  }
}

TEST(MetricOrderTest, PositionsRanksAndCountsWithAndWithoutTies) {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> z(0.0, 1.0);
  std::vector<double> distinct(3000), tied(3000), other(3000, 1.0);
  RowMask mask(3000, 1);
  for (std::size_t i = 0; i < distinct.size(); ++i) {
    distinct[i] = z(rng);
    tied[i] = std::round(z(rng) * 2.0) / 2.0;
    if (i % 7 == 0) other[i] = kNaN;
    if (i % 5 == 0) mask[i] = 0;
  }
  expect_metric_order(distinct, other, {});
  expect_metric_order(distinct, other, mask);
  expect_metric_order(tied, other, mask);
  expect_metric_order(tied, tied, {});
}

// sort_positions gives the kept rows in the order of std::sort, whatever the bounds
// it is told (exact, wider, narrower or infinite) and whatever the values.
void expect_positions_sorted(const std::vector<double>& v, double lo, double hi) {
  std::vector<double> keep(v.size(), 1.0);
  std::vector<std::uint64_t> keys, scratch, items;
  MetricOrder ord;
  order_metric(keep, keep, {}, ord, keys, scratch);  // every row, in row order
  const KeyMap map(lo, hi);
  const SortStats st = sort_positions(v, ord, map, items, scratch);
  std::vector<double> want;
  for (const double x : v)
    if (!std::isnan(x)) want.push_back(x);
  EXPECT_EQ(st.missing, static_cast<std::int64_t>(v.size() - want.size()));
  if (st.missing > 0) return;
  std::sort(want.begin(), want.end());
  ASSERT_EQ(items.size(), want.size());
  if (want.empty()) return;
  std::vector<double> got;
  for (const std::uint64_t x : items) got.push_back(v[ord.row[static_cast<std::uint32_t>(x)]]);
  // Keys never decrease with the value, and equal values share their key.
  for (std::size_t k = 1; k < items.size(); ++k) {
    ASSERT_LE(items[k - 1] >> 32, items[k] >> 32);
    const double a = v[ord.row[static_cast<std::uint32_t>(items[k - 1])]];
    const double b = v[ord.row[static_cast<std::uint32_t>(items[k])]];
    if ((items[k - 1] >> 32) < (items[k] >> 32)) {
      EXPECT_LT(a, b) << "position " << k;
    }
    if (a == b) {
      EXPECT_EQ(items[k - 1] >> 32, items[k] >> 32) << "position " << k;
    }
  }
  // Within a run of one key the values may be in any order: sorted runs match std::sort.
  for (std::size_t i = 0; i < items.size();) {
    std::size_t j = i + 1;
    while (j < items.size() && (items[j] >> 32) == (items[i] >> 32)) ++j;
    std::sort(got.begin() + static_cast<std::ptrdiff_t>(i),
              got.begin() + static_cast<std::ptrdiff_t>(j));
    if (map.exact) {
      for (std::size_t k = i; k < j; ++k)
        EXPECT_TRUE(got[k] == got[i]) << "an exact key shared by two values";
    }
    i = j;
  }
  for (std::size_t k = 0; k < got.size(); ++k) EXPECT_TRUE(got[k] == want[k]) << "position " << k;
}

TEST(SortPositionsTest, MatchesStdSortForAnyBoundsHint) {
  auto v = awkward_values(20000, 17);
  std::vector<double> finite;
  for (const double x : v)
    if (std::isfinite(x)) finite.push_back(x);
  const auto [lo, hi] = std::minmax_element(finite.begin(), finite.end());
  expect_positions_sorted(finite, *lo, *hi);              // exact bounds, linear keys
  expect_positions_sorted(finite, *lo * 2.0, *hi * 2.0);  // wider
  expect_positions_sorted(finite, -1.0, 1.0);             // narrower: clamped keys
  expect_positions_sorted(v, -kInf, kInf);                // infinite: the double's bits
  expect_positions_sorted(v, -1.0, 1.0);
  std::vector<double> narrow(5000);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(1000.0, 1000.0 + 1e-9);
  for (double& x : narrow) x = u(rng);
  expect_positions_sorted(narrow, 1000.0, 1000.0 + 1e-9);
  const std::vector<double> constant(3000, -0.0);
  expect_positions_sorted(constant, 0.0, 0.0);  // exact: one key
  EXPECT_TRUE(KeyMap(0.0, 0.0).exact);
  auto with_nan = finite;
  with_nan[10] = kNaN;
  expect_positions_sorted(with_nan, *lo, *hi);  // reported missing, nothing sorted
}

}  // namespace
}  // namespace mountscreen::discover
