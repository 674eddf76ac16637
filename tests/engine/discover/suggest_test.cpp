#include "engine/discover/suggest.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "tests/engine/discover/discover_fixture.hpp"

namespace mountscreen::discover {
namespace {

// The exact best G (included rows with metric <= t) over every half-plane of the
// (x, y) plane that holds n rows: the rows ordered by s(phi) = cos(phi) y - sin(phi) x
// change order only where two of them swap (phi = atan2(dy, dx) and + pi), so a sweep
// over all those angles, swapping the two rows at each, visits every set of the n
// smallest (a kinetic sort, O(rows^2 log rows); independent of the search's selection).
std::int64_t exhaustive_best(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<std::uint8_t>& good, std::size_t n) {
  const std::size_t rows = x.size();
  struct Event {
    double phi;
    std::uint32_t a, b;
  };
  std::vector<Event> ev;
  for (std::uint32_t i = 0; i < rows; ++i) {
    for (std::uint32_t j = i + 1; j < rows; ++j) {
      double phi = std::atan2(y[j] - y[i], x[j] - x[i]);
      if (phi < 0) phi += std::numbers::pi;
      ev.push_back({phi, i, j});
      ev.push_back({phi + std::numbers::pi, i, j});
    }
  }
  std::sort(ev.begin(), ev.end(), [](const Event& p, const Event& q) { return p.phi < q.phi; });
  std::vector<std::uint32_t> order(rows), pos(rows);
  std::iota(order.begin(), order.end(), 0);
  auto resort = [&](double phi) {
    const double c = std::cos(phi), s = std::sin(phi);
    std::sort(order.begin(), order.end(), [&](std::uint32_t p, std::uint32_t q) {
      return c * y[p] - s * x[p] < c * y[q] - s * x[q];
    });
    for (std::uint32_t k = 0; k < rows; ++k) pos[order[k]] = k;
  };
  resort(-1e-9);
  std::int64_t g = 0;
  for (std::size_t k = 0; k < n; ++k) g += good[order[k]];
  std::int64_t best = g;
  for (std::size_t e = 0; e < ev.size(); ++e) {
    const auto pa = pos[ev[e].a], pb = pos[ev[e].b];
    if (pa + 1 == pb || pb + 1 == pa) {
      const auto lo = std::min(pa, pb);
      if (lo + 1 == n) {  // the swap crosses the boundary of the included set
        g += static_cast<std::int64_t>(good[order[lo + 1]]) -
             static_cast<std::int64_t>(good[order[lo]]);
      }
      std::swap(order[pa], order[pb]);
      pos[order[pa]] = pa;
      pos[order[pb]] = pb;
    } else {
      // Rounding put two near-simultaneous swaps out of turn: order afresh just past it.
      resort(e + 1 < ev.size() ? (ev[e].phi + ev[e + 1].phi) / 2 : ev[e].phi + 1e-9);
      g = 0;
      for (std::size_t k = 0; k < n; ++k) g += good[order[k]];
    }
    best = std::max(best, g);
  }
  return best;
}

using SuggestTest = fixtures::DiscoverTest;

// A request for the n setups of lowest VDV, writing its rule to `rule_path`.
SuggestRequest request_for(std::int64_t n, const std::filesystem::path& rule_path) {
  SuggestRequest req;
  req.target.metric = "VDV";
  req.target.n = n;
  req.rule_path = rule_path.string();
  return req;
}

TEST_F(SuggestTest, TheWinnerIsWithinOneHundredthOfAnExhaustiveScanOfTheSearchedPairs) {
  const std::size_t rows = 600, n = 200;
  const auto s = fixtures::small_data(dir.string(), rows, 21);
  const auto data = io::Dataset::open(s.path);
  SuggestRequest req;
  req.target.metric = "VDV";
  req.target.n = static_cast<std::int64_t>(n);
  req.holdout = 0.0;  // search on every row, so the scan sees the same rows
  req.bootstrap = 0;
  exec::Executor executor(2);
  req.executor = &executor;
  req.rule_path = (dir / "suggested.req").string();
  const SuggestResult r = suggest(data, req);
  ASSERT_FALSE(r.candidates.empty());
  ASSERT_EQ(r.parts.size(), 2u);  // search (= whole) and whole
  const Figures& won = r.parts.back().rule;
  EXPECT_EQ(won.counts.included, static_cast<std::int64_t>(n));
  ASSERT_TRUE(won.switch_over.defined);

  // The exhaustive scan over the same pairs (the ranked columns; twins listed once).
  std::vector<double> m = s.cols[6];
  std::vector<double> sorted = m;
  std::sort(sorted.begin(), sorted.end());
  const double t = sorted[n - 1];
  std::vector<std::uint8_t> good(rows);
  std::int64_t bt = 0;
  for (std::size_t i = 0; i < rows; ++i) bt += good[i] = m[i] <= t ? 1 : 0;
  std::vector<std::size_t> cols;
  for (const auto& e : r.ranking.columns)
    cols.push_back(static_cast<std::size_t>(std::find(s.names.begin(), s.names.end(), e.column) -
                                            s.names.begin()));
  ASSERT_EQ(cols.size(), 4u);
  std::int64_t best = 0;
  for (std::size_t p = 0; p < cols.size(); ++p)
    for (std::size_t q = p + 1; q < cols.size(); ++q)
      best = std::max(best, exhaustive_best(s.cols[cols[p]], s.cols[cols[q]], good, n));
  const double best_rpi =
      static_cast<double>(static_cast<std::int64_t>(n) + bt - 2 * best) / static_cast<double>(bt);
  EXPECT_GE(won.switch_over.at.rpi, best_rpi - 1e-12);  // nothing beats the exhaustive scan
  EXPECT_LE(won.switch_over.at.rpi, best_rpi + 0.01);
  // The data's line is in the (a, b) plane.
  const Line& l = r.candidates.front().line;
  EXPECT_TRUE((l.x == "a" && l.y == "b") || (l.x == "b" && l.y == "a")) << l.y << " ~ " << l.x;
}

TEST_F(SuggestTest, AStoppedExecutorEndsTheSearchWithCancelledAndWritesNoRule) {
  const auto s = fixtures::small_data(dir.string(), 400, 5);
  const auto data = io::Dataset::open(s.path);
  SuggestRequest req = request_for(150, dir / "suggested.req");
  exec::Executor executor(2);
  executor.request_stop();
  req.executor = &executor;
  EXPECT_THROW(suggest(data, req), exec::Cancelled);
  EXPECT_FALSE(std::filesystem::exists(req.rule_path));
}

TEST_F(SuggestTest, TheWrittenRuleIsWhatCompareMeasuresAndTheSplitIsByIds) {
  const auto s = fixtures::small_data(dir.string(), 900, 4);
  const auto data = io::Dataset::open(s.path);
  SuggestRequest req = request_for(300, dir / "suggested.req");
  req.target.limit = 110;
  req.bootstrap = 50;
  const SuggestResult r = suggest(data, req);
  ASSERT_EQ(r.parts.size(), 3u);
  EXPECT_EQ(r.parts[0].rows + r.parts[1].rows, 900);
  // The split: a hash of the id, about 30 % in the check part.
  std::int64_t check = 0;
  for (std::int64_t id = 0; id < 900; ++id) check += in_check_part(id, 0.3, 1) ? 1 : 0;
  EXPECT_EQ(r.parts[1].rows, check);
  EXPECT_NEAR(static_cast<double>(check) / 900.0, 0.3, 0.05);
  // The file binds, and screening it gives the whole-dataset figures.
  const expr::RuleSet rule = screen::load_rules(req.rule_path, data);
  screen::LimitSpec ls;
  ls.value = 110;
  const auto run = screen::run_screen({&rule}, data, ls);
  EXPECT_EQ(run.report.rule_sets[0].counts.included, 300);
  EXPECT_EQ(run.report.rule_sets[0].switchover.at.rpi, r.parts[2].rule.switch_over.at.rpi);
  EXPECT_EQ(run.report.rule_sets[0].limit.rpi, r.parts[2].rule.limit->rpi);
  EXPECT_EQ(r.compare.rule_sets.back().switchover.at.rpi, r.parts[2].rule.switch_over.at.rpi);
  ASSERT_TRUE(r.bootstrap.switch_over_rpi.has_value());
  EXPECT_LE(r.bootstrap.switch_over_rpi->lo, r.bootstrap.switch_over_rpi->hi);
  // The search's inner step: G counts good rows among the n smallest.
  std::vector<double> v = {with_flag(3.0, true), with_flag(1.0, false), with_flag(2.0, true),
                           with_flag(0.5, true)};
  EXPECT_EQ(included_good(v, 2), 1);  // 0.5 (good) and 1.0 (not)
}

TEST(RuleText, TheShippedStyleWithQTheAdditiveOffset) {
  Line l{"EA_CG_z", "fd_TX", "<=", -12.3, -4.5};
  const std::string t = rule_text("VDV", l, std::nullopt, {"one", ""}, "mm", "Hz");
  EXPECT_EQ(t,
            "# one\n#\nmetric VDV\nparam m = -12.3  # mm per Hz: slope of the line\n"
            "param q = -4.5  # mm: offset of the line\nrequire line: EA_CG_z <= m * fd_TX + q\n");
  EXPECT_EQ(line_text(l), "EA_CG_z <= -12.3 * fd_TX - 4.5");
}

}  // namespace
}  // namespace mountscreen::discover
