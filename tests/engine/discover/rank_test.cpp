#include "engine/discover/rank.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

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

RankResult rank_at(const std::string& path, std::int64_t n, double limit, Objective o) {
  const auto data = io::Dataset::open(path);
  RankRequest req;
  req.target.metric = "VDV";
  req.target.n = n;
  req.target.limit = limit;
  req.objective = o;
  exec::Executor executor(2);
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

}  // namespace
}  // namespace mountscreen::discover
