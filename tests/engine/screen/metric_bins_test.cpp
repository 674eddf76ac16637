#include "engine/screen/metric_bins.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "engine/screen/evaluation.hpp"

namespace mountscreen::screen {
namespace {

TEST(OrderKey, OrdersLikeTheDoubles) {
  const double inf = std::numeric_limits<double>::infinity();
  const double v[] = {-inf,
                      -1e300,
                      -2.5,
                      -std::numeric_limits<double>::denorm_min(),
                      -0.0,
                      0.0,
                      std::numeric_limits<double>::denorm_min(),
                      1e-300,
                      0.41,
                      11.9,
                      1e300,
                      inf};
  for (std::size_t i = 0; i + 1 < std::size(v); ++i)
    EXPECT_LT(order_key(v[i]), order_key(v[i + 1])) << v[i];
  EXPECT_GT(order_key(std::nan("")), order_key(inf));
}

TEST(BinScale, IsMonotoneAndSpreadsTheCoveredRange) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (const auto& [lo, hi] :
       std::vector<std::pair<double, double>>{{0.41, 11.9}, {-5, 5}, {3, 3}, {-1e300, 1e-300}}) {
    const BinScale s = BinScale::covering(lo, hi);
    EXPECT_EQ(s.bin(lo), 0u);
    EXPECT_LT(s.bin(hi), kMetricBins);
    std::vector<double> xs(2000);
    for (double& x : xs) x = u(rng);
    std::sort(xs.begin(), xs.end());
    for (std::size_t i = 0; i + 1 < xs.size(); ++i) ASSERT_LE(s.bin(xs[i]), s.bin(xs[i + 1]));
    EXPECT_EQ(s.bin(-0.0), s.bin(0.0));  // equal values share a bin
  }
  // [0.41, 11.9] (the VDV range of the nominal dataset) uses thousands of bins, so a
  // bin opened for a threshold holds a few hundred of a million rows, not all of them.
  const BinScale s = BinScale::covering(0.41, 11.9);
  EXPECT_GT(s.bin(11.9) - s.bin(0.41), kMetricBins / 4);
  // Without a range the bins are the keys' top bits: still monotone.
  EXPECT_LE(BinScale{}.bin(-1.0), BinScale{}.bin(1.0));
}

TEST(MetricBinCounter, CountsValidRowsPerBinIncludedAndExcludedApart) {
  const BinScale s = BinScale::covering(0.0, 100.0);
  MetricBinCounter c(s);
  const double m[] = {1.0, 1.0, 50.0, 99.0, std::nan(""), 1.0};
  const std::uint8_t f[] = {kValid, kValid | kIncluded, kValid | kIncluded, kValid,
                            0,      kValid | kIncluded};
  c.add(m, f, 6);
  MetricBins bins;
  c.flush_into(bins);
  ASSERT_TRUE(bins.built());
  EXPECT_EQ(bins.included[s.bin(1.0)], 2);
  EXPECT_EQ(bins.excluded[s.bin(1.0)], 1);
  EXPECT_EQ(bins.included[s.bin(50.0)], 1);
  EXPECT_EQ(bins.excluded[s.bin(99.0)], 1);
  std::int64_t all = 0;
  for (std::size_t b = 0; b < kMetricBins; ++b) all += bins.included[b] + bins.excluded[b];
  EXPECT_EQ(all, 5);  // the invalid row is not counted
  // Flushing clears the counter and adds up.
  c.add(m, f, 2);
  c.flush_into(bins);
  EXPECT_EQ(bins.included[s.bin(1.0)], 3);
  EXPECT_EQ(bins.excluded[s.bin(1.0)], 2);
}

}  // namespace
}  // namespace mountscreen::screen
