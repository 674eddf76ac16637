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

TEST(BinScale, KeysOfABinAreExactlyTheKeysThatBinHolds) {
  // keys_of(b) against bin_of_key: every key lies in the range of its own bin, the
  // ranges of the non-empty bins touch, the first starts at 0 and the last ends at
  // 2^64 - 1 (the edge bins take everything beyond the covered range), for scales whose
  // top bins lie past the largest key (empty) too.
  constexpr std::uint64_t kMax = ~std::uint64_t{0};
  std::mt19937_64 rng(11);
  for (const BinScale s :
       {BinScale::covering(0.41, 11.9), BinScale::covering(-5, 5), BinScale::covering(3, 3),
        BinScale{}, BinScale{kMax - 1000, 0}, BinScale{kMax - (std::uint64_t{1} << 40), 30}}) {
    EXPECT_EQ(s.keys_of(0).lo, 0u);
    std::uint64_t next = 0;  // the first key of the next non-empty bin
    for (std::size_t b = 0; b < kMetricBins; ++b) {
      const KeyRange r = s.keys_of(b);
      if (r.lo > r.hi) continue;  // past the largest key: no key maps there
      EXPECT_EQ(r.lo, next) << b;
      EXPECT_EQ(s.bin_of_key(r.lo), b);
      EXPECT_EQ(s.bin_of_key(r.hi), b);
      next = r.hi + 1;  // wraps to 0 after the last
    }
    EXPECT_EQ(next, 0u);
    for (int i = 0; i < 2000; ++i) {
      const std::uint64_t k = rng();
      const KeyRange r = s.keys_of(s.bin_of_key(k));
      EXPECT_LE(r.lo, k);
      EXPECT_GE(r.hi, k);
    }
  }
}

TEST(GatherRows, KeepsTheValidRowsOfTheReachedBinsAndNothingElse) {
  const BinScale s = BinScale::covering(0.0, 100.0);
  // Bins reached by [2, 3] and by the single key of 50; the invalid rows' cell never.
  const std::vector<std::uint8_t> reached =
      bins_reached(s, {{order_key(2.0), order_key(3.0)}, {order_key(50.0), order_key(50.0)}});
  ASSERT_EQ(reached.size(), kMetricBins + 1);
  EXPECT_EQ(reached[kMetricBins], 0);
  EXPECT_EQ(reached[s.bin(2.0)], 1);
  EXPECT_EQ(reached[s.bin(2.5)], 1);
  EXPECT_EQ(reached[s.bin(3.0)], 1);
  EXPECT_EQ(reached[s.bin(50.0)], 1);
  EXPECT_EQ(reached[s.bin(1.0)], 0);
  ASSERT_NE(s.bin(60.0), s.bin(50.0));  // the bins are roughly logarithmic
  EXPECT_EQ(reached[s.bin(60.0)], 0);
  // More rows than one block, so the block-wise test is crossed.
  std::vector<double> m;
  std::vector<std::uint8_t> f;
  std::vector<std::pair<double, std::uint32_t>> want;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  for (int i = 0; i < 3000; ++i) {
    const double v = i % 7 == 0 ? 2.5 : (i % 11 == 0 ? 50.0 : u(rng));
    const auto flags =
        static_cast<std::uint8_t>(i % 13 == 0 ? 0 : (kValid | (i % 2 ? kIncluded : 0)));
    m.push_back(flags == 0 ? std::nan("") : v);
    f.push_back(flags);
    if (flags != 0 && reached[s.bin(v)] != 0) {
      want.emplace_back(v, static_cast<std::uint32_t>(2 * s.bin(v) + (i % 2)));
    }
  }
  GatheredRows g;
  gather_rows(s, m.data(), f.data(), m.size(), cell_spans(reached), g);
  ASSERT_EQ(g.values.size(), g.cells.size());
  std::vector<std::pair<double, std::uint32_t>> got;
  for (std::size_t i = 0; i < g.values.size(); ++i) got.emplace_back(g.values[i], g.cells[i]);
  EXPECT_EQ(got, want);  // in row order
  EXPECT_GT(want.size(), 400u);
  // Counting while gathering gives the same rows and the plain counts.
  MetricBinCounter plain(s), gathering(s);
  plain.add(m.data(), f.data(), m.size());
  GatheredRows g2;
  gathering.add(m.data(), f.data(), m.size(), cell_spans(reached), &g2);
  MetricBins a, b;
  plain.flush_into(a);
  gathering.flush_into(b);
  EXPECT_EQ(a.included, b.included);
  EXPECT_EQ(a.excluded, b.excluded);
  EXPECT_EQ(g2.values, g.values);
  EXPECT_EQ(g2.cells, g.cells);
}

}  // namespace
}  // namespace mountscreen::screen
