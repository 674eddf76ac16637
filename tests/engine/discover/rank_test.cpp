#include "engine/discover/rank.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "tests/engine/discover/discover_fixture.hpp"

namespace mountscreen::discover {
namespace {

struct Direct {
  double rpi_switch = 0, rpi_limit = 0;
};

// The figures of "the n smallest (or largest) values of c included", counted directly
// from the definitions of docs/screening.md (no selection, no screen code).
Direct direct(const std::vector<double>& c, const std::vector<double>& m, std::size_t n,
              bool smallest, double limit) {
  std::vector<std::size_t> order(c.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return c[x] < c[y]; });
  std::vector<bool> inc(c.size(), false);
  for (std::size_t k = 0; k < n; ++k) inc[smallest ? order[k] : order[c.size() - 1 - k]] = true;
  std::vector<double> sorted_m = m;
  std::sort(sorted_m.begin(), sorted_m.end());
  auto rpi = [&](double t) {
    double bt = 0, at_i = 0, bt_e = 0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      bt += m[i] <= t;
      at_i += inc[i] && m[i] > t;
      bt_e += !inc[i] && m[i] <= t;
    }
    return (at_i + bt_e) / bt;
  };
  return {rpi(sorted_m[n - 1]), rpi(limit)};
}

using RankTest = fixtures::DiscoverTest;

RankResult rank_at(const std::string& path, std::int64_t n, double limit, Objective o,
                   int threads = 2, bool stopped = false) {
  const auto data = io::Dataset::open(path);
  RankRequest req;
  req.target.metric = "VDV";
  req.target.n = n;
  req.target.limit = limit;
  req.objective = o;
  exec::Executor executor(threads);
  if (stopped) executor.request_stop();
  req.executor = &executor;
  return rank(data, req);
}

TEST_F(RankTest, EachColumnsBestLimitMatchesADirectCountAndTheOrderIsByRpi) {
  const auto s = fixtures::small_data(dir.string(), 700, 3);
  const RankResult r = rank_at(s.path, 230, 105.0, Objective::switch_over);
  ASSERT_EQ(r.columns.size(), 4u);  // a (with its twin), b, c, d; flat skipped
  for (std::size_t i = 0; i + 1 < r.columns.size(); ++i)
    EXPECT_LE(r.columns[i].figures.switch_over.at.rpi, r.columns[i + 1].figures.switch_over.at.rpi);
  for (const RankEntry& e : r.columns) {
    const auto k = static_cast<std::size_t>(std::find(s.names.begin(), s.names.end(), e.column) -
                                            s.names.begin());
    const Direct le = direct(s.cols[k], s.cols[6], 230, true, 105.0);
    const Direct ge = direct(s.cols[k], s.cols[6], 230, false, 105.0);
    const Direct& want = le.rpi_switch <= ge.rpi_switch ? le : ge;
    EXPECT_EQ(e.direction, le.rpi_switch <= ge.rpi_switch ? "<=" : ">=") << e.column;
    EXPECT_EQ(e.figures.counts.included, 230) << e.column;
    EXPECT_NEAR(e.figures.switch_over.at.rpi, want.rpi_switch, 1e-12) << e.column;
    ASSERT_TRUE(e.figures.limit.has_value());
    EXPECT_NEAR(e.figures.limit->rpi, want.rpi_limit, 1e-12) << e.column;
    // The threshold really includes n rows.
    std::size_t in = 0;
    for (const double v : s.cols[k])
      in += e.direction == "<=" ? v <= e.threshold : v >= e.threshold;
    EXPECT_EQ(in, 230u) << e.column;
  }
  const auto a = std::find_if(r.columns.begin(), r.columns.end(),
                              [](const RankEntry& e) { return e.column == "a"; });
  ASSERT_NE(a, r.columns.end());
  EXPECT_EQ(a->twins, std::vector<std::string>{"a_twin"});
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_EQ(r.skipped[0].column, "flat");
  EXPECT_EQ(r.skipped[0].reason, "constant");
}

TEST_F(RankTest, AStoppedExecutorEndsTheRankingWithCancelled) {
  const auto s = fixtures::small_data(dir.string(), 300, 3);
  EXPECT_THROW(rank_at(s.path, 100, 2.0, Objective::switch_over, 2, true), exec::Cancelled);
}

TEST_F(RankTest, LimitObjectiveSortsByTheLimitsRpi) {
  const auto s = fixtures::small_data(dir.string(), 500, 5);
  const RankResult r = rank_at(s.path, 150, 110.0, Objective::limit);
  for (std::size_t i = 0; i + 1 < r.columns.size(); ++i)
    EXPECT_LE(r.columns[i].figures.limit->rpi, r.columns[i + 1].figures.limit->rpi);
}

TEST(Spearman, ClosedFormWithoutTiesAndOneForMonotoneMaps) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> a(300), b(300);
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = u(rng);
    b[i] = a[i] + 0.5 * u(rng);
  }
  // rho = 1 - 6 sum d^2 / (n (n^2 - 1)) over the ranks' differences d (no ties).
  auto ranks = [](const std::vector<double>& v) {
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      r[i] = 1.0 + static_cast<double>(
                       std::count_if(v.begin(), v.end(), [&](double x) { return x < v[i]; }));
    return r;
  };
  const auto ra = ranks(a), rb = ranks(b);
  double d2 = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d2 += (ra[i] - rb[i]) * (ra[i] - rb[i]);
  const double n = static_cast<double>(a.size());
  EXPECT_NEAR(spearman(a, b, {}), 1.0 - 6.0 * d2 / (n * (n * n - 1.0)), 1e-12);
  std::vector<double> e(a.size()), neg(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) e[i] = std::exp(5 * a[i]), neg[i] = -a[i];
  EXPECT_NEAR(spearman(a, e, {}), 1.0, 1e-12);
  EXPECT_NEAR(spearman(a, neg, {}), -1.0, 1e-12);
  // Ties share their mean rank: a two-valued column against itself is perfectly correlated.
  std::vector<double> t(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) t[i] = a[i] < 0.5 ? 0.0 : 1.0;
  EXPECT_NEAR(spearman(t, t, {}), 1.0, 1e-12);
  // A mask keeps the rows counted: NaN rows are left out.
  std::vector<double> with_nan = a;
  with_nan[3] = std::nan("");
  RowMask mask(a.size(), 1);
  mask[3] = 0;
  EXPECT_NEAR(spearman(with_nan, b, {}), spearman(a, b, mask), 1e-15);
}

// Spearman's rho counted from its definition: average ranks by counting (rows below,
// rows equal) over the rows where both have a value and the mask holds, then Pearson's
// correlation of the ranks.
double naive_spearman(const std::vector<double>& a, const std::vector<double>& b,
                      const RowMask& mask) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < a.size(); ++i)
    if ((mask.empty() || mask[i]) && !std::isnan(a[i]) && !std::isnan(b[i]))
      x.push_back(a[i]), y.push_back(b[i]);
  auto ranks = [](const std::vector<double>& v) {
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto lo = std::lower_bound(sorted.begin(), sorted.end(), v[i]) - sorted.begin();
      const auto hi = std::upper_bound(sorted.begin(), sorted.end(), v[i]) - sorted.begin();
      r[i] = (static_cast<double>(lo + 1) + static_cast<double>(hi)) / 2.0;
    }
    return r;
  };
  const auto rx = ranks(x), ry = ranks(y);
  const double mean = (static_cast<double>(x.size()) + 1.0) / 2.0;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  return sxy / std::sqrt(sxx * syy);
}

// An entry's figures as screen measures its rule: the flags of `c direction t` over
// the rows where the column and the metric have a value (and the mask holds).
Figures screened(const RankEntry& e, const std::vector<double>& c, const std::vector<double>& m,
                 const RowMask& mask, double limit) {
  Scorer sc(m);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const bool valid = (mask.empty() || mask[i]) && !std::isnan(c[i]) && !std::isnan(m[i]);
    const bool in = e.direction == "<=" ? c[i] <= e.threshold : c[i] >= e.threshold;
    sc.flags()[i] =
        static_cast<std::uint8_t>(valid ? screen::kValid | (in ? screen::kIncluded : 0) : 0);
  }
  return sc.score(limit);
}

TEST(RankColumn, TiesNansMasksAndATiedMetricMatchScreeningTheRuleAndTheNaiveSpearman) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> z(0.0, 1.0);
  const std::size_t rows = 4000;
  std::vector<double> smooth(rows), discrete(rows), holes(rows), tail(rows), metric(rows),
      tied_metric(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    const double a = z(rng), b = z(rng);
    smooth[i] = a;
    discrete[i] = std::round(3.0 * b);                   // a few values: ties at every threshold
    holes[i] = i % 9 == 0 ? std::nan("") : a + 0.3 * b;  // NaN where the metric has a value
    tail[i] = 1e-3 * std::exp(3.0 * z(rng)) * (b < 0 ? -1.0 : 1.0);  // crosses zero, heavy tail
    metric[i] = 100.0 + 10.0 * a - 5.0 * b + 4.0 * z(rng);
    tied_metric[i] = std::round(metric[i] / 4.0);  // ties: the ranks' table
  }
  RowMask half(rows, 1);
  for (std::size_t i = 0; i < rows; i += 2) half[i] = 0;
  for (const auto* m : {&metric, &tied_metric}) {
    for (const RowMask& mask : {RowMask{}, half}) {
      const double limit = (*m)[7];
      for (const std::int64_t n : {1, 600, 1300, 1777}) {
        const RankContext ctx(*m, mask, n, limit);
        for (const auto* c : {&smooth, &discrete, &holes, &tail}) {
          std::string skipped;
          RankScratch w;
          const RankEntry e =
              rank_column("c", *c, ctx, Objective::switch_over, &skipped, w, std::nullopt);
          // A wrong hint for the bounds changes nothing.
          std::string skipped2;
          const RankEntry hinted = rank_column("c", *c, ctx, Objective::switch_over, &skipped2, w,
                                               std::pair{-0.5, 0.25});
          ASSERT_TRUE(skipped.empty()) << skipped;
          const Figures want = screened(e, *c, *m, mask, limit);
          EXPECT_EQ(e.figures.counts.included, want.counts.included);
          EXPECT_EQ(e.figures.counts.valid, want.counts.valid);
          ASSERT_EQ(e.figures.switch_over.defined, want.switch_over.defined);
          if (want.switch_over.defined) {
            EXPECT_EQ(e.figures.switch_over.at.threshold, want.switch_over.at.threshold);
            EXPECT_EQ(e.figures.switch_over.at.at_i, want.switch_over.at.at_i);
            EXPECT_EQ(e.figures.switch_over.at.bt_e, want.switch_over.at.bt_e);
          }
          ASSERT_TRUE(e.figures.limit && want.limit);
          EXPECT_EQ(e.figures.limit->at_i, want.limit->at_i);
          EXPECT_EQ(e.figures.limit->bt_e, want.limit->bt_e);
          EXPECT_NEAR(e.spearman, naive_spearman(*c, *m, mask), 1e-12);
          EXPECT_EQ(hinted.direction, e.direction);
          EXPECT_EQ(hinted.threshold, e.threshold);
          EXPECT_EQ(hinted.figures.switch_over.at.rpi, e.figures.switch_over.at.rpi);
          EXPECT_EQ(hinted.spearman, e.spearman);
        }
      }
    }
  }
}

// Everything the renderers print of a ranking, bit for bit.
void expect_same_ranking(const RankResult& a, const RankResult& b, int threads) {
  ASSERT_EQ(a.columns.size(), b.columns.size()) << threads << " threads";
  for (std::size_t i = 0; i < a.columns.size(); ++i) {
    const RankEntry &x = a.columns[i], &y = b.columns[i];
    EXPECT_EQ(x.column, y.column) << threads << " threads";
    EXPECT_EQ(x.twins, y.twins);
    EXPECT_EQ(x.direction, y.direction);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(x.threshold), std::bit_cast<std::uint64_t>(y.threshold));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(x.spearman), std::bit_cast<std::uint64_t>(y.spearman));
    EXPECT_EQ(x.figures.counts.included, y.figures.counts.included);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(x.figures.switch_over.at.rpi),
              std::bit_cast<std::uint64_t>(y.figures.switch_over.at.rpi));
    ASSERT_EQ(x.figures.limit.has_value(), y.figures.limit.has_value());
    if (x.figures.limit) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(x.figures.limit->rpi),
                std::bit_cast<std::uint64_t>(y.figures.limit->rpi));
    }
  }
  ASSERT_EQ(a.skipped.size(), b.skipped.size());
  for (std::size_t i = 0; i < a.skipped.size(); ++i)
    EXPECT_EQ(a.skipped[i].column, b.skipped[i].column);
}

TEST_F(RankTest, TheRankingDoesNotDependOnTheThreads) {
  const auto s = fixtures::small_data(dir.string(), 3000, 8);
  const RankResult first = rank_at(s.path, 1100, 104.0, Objective::switch_over, 1);
  for (const int threads : {2, 3})
    expect_same_ranking(rank_at(s.path, 1100, 104.0, Objective::switch_over, threads), first,
                        threads);
}

}  // namespace
}  // namespace mountscreen::discover
