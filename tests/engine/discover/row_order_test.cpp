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
    EXPECT_TRUE(v[order[k]] == want[k]) << "position " << k << ": " << v[order[k]] << " vs " << want[k];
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
  const double specials[] = {-0.0, 0.0, kInf, -kInf, 1e300, -1e300, 5e-324, -5e-324, 1e-310,
                             1.0, std::nextafter(1.0, 2.0), std::nextafter(1.0, 0.0), 3.5};
  std::uniform_int_distribution<int> pick(0, 9);
  std::uniform_int_distribution<std::size_t> which(0, std::size(specials) - 1);
  std::vector<double> v(n);
  for (double& x : v) {
    const int p = pick(rng);
    if (p == 0) x = specials[which(rng)];
    else if (p == 1) x = std::round(normal(rng) * 4.0);  // many exact ties
    else if (p == 2) x = 1.0 + normal(rng) * 1e-12;      // distinct doubles, one float
    else x = normal(rng) * 100.0;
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

}  // namespace
}  // namespace mountscreen::discover
