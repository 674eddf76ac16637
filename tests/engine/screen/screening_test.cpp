#include "engine/screen/screening.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>

#include "engine/io/parquet/writer.hpp"
#include "engine/report/screen_text.hpp"
#include "engine/screen/metrics.hpp"
#include "tests/support/files.hpp"

namespace mountscreen::screen {
namespace {

using report::render_json;
using report::render_text;

using fixtures::write_text;

// `groups` row groups of `rows` rows: x, y uniform in [0, 1), VDV log-normal with a
// NaN every 101st row; `first` rewrites group 0's VDV (an unfair first row group).
std::string write_groups(const std::string& path, int groups, int rows, bool unfair_first) {
  std::vector<io::ColumnDescriptor> schema = {
      io::make_descriptor("x", io::ValueType::float64, false),
      io::make_descriptor("y", io::ValueType::float64, false),
      io::make_descriptor("VDV", io::ValueType::float64, false)};
  io::parquet::WriterOptions wo;
  wo.row_group_rows = static_cast<std::size_t>(rows);
  io::parquet::ParquetWriter w(path, schema, wo);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::lognormal_distribution<double> vdv(0.8, 0.5);
  for (int g = 0; g < groups; ++g) {
    io::Table t;
    t.num_rows = static_cast<std::size_t>(rows);
    for (const auto& d : schema) {
      io::Column c;
      c.descriptor = d;
      c.values = io::make_values(d.value_type);
      t.columns.push_back(std::move(c));
    }
    for (int i = 0; i < rows; ++i) {
      // The unfair first group: only setups far above the rest, all of them included by
      // x <= 0.6 (x below 0.6 there).
      const bool odd = unfair_first && g == 0;
      t.columns[0].as<double>().push_back(odd ? 0.6 * u(rng) : u(rng));
      t.columns[1].as<double>().push_back(u(rng));
      t.columns[2].as<double>().push_back(i % 101 == 0 ? std::nan("")
                                          : odd        ? 50.0 + u(rng)
                                                       : vdv(rng));
    }
    w.write(t);
  }
  w.close();
  return path;
}

std::string json_without_passes(ScreenReport r) {
  r.passes = 1;
  return render_json(r);
}

TEST(RunScreen, WithoutKeptRowsTheReportIsTheSame) {
  // Oracle: the same run keeping every row (whose thresholds the metrics tests check
  // against sorts and direct counts). Rule sets alone and compared, the default limit,
  // a given one and one from a reference; the rows are in random order, so one pass.
  const fixtures::TempDir tmp("screen-gather");
  const std::filesystem::path& dir = tmp.path();
  const io::Dataset data =
      io::Dataset::open(write_groups(dir.string() + "/fair.parquet", 12, 5000, false));
  const expr::RuleSet a = load_rules(
      write_text(dir.string(), "a.req", "require a: x <= 0.6\nrequire b: y > 0.2\n"), data);
  const expr::RuleSet b =
      load_rules(write_text(dir.string(), "b.req", "require c: x + y <= 1.1\n"), data);
  LimitSpec given;
  given.value = 2.5;
  LimitSpec from_b;
  from_b.reference = &b;
  from_b.percentile = 80.0;
  for (const auto& sets : std::vector<std::vector<const expr::RuleSet*>>{{&a}, {&b}, {&a, &b}}) {
    for (const LimitSpec& limit : {LimitSpec{}, given, from_b}) {
      ScreenOptions keep, gather;
      gather.keep_rows = false;
      const ScreenRun want = run_screen(sets, data, limit, keep);
      const ScreenRun got = run_screen(sets, data, limit, gather);
      EXPECT_EQ(render_json(got.report), render_json(want.report)) << sets.size() << " sets";
      EXPECT_EQ(got.report.passes, 1);
      EXPECT_TRUE(got.rows.front().metric.empty());
      EXPECT_EQ(want.rows.front().metric.size(), 60000U);
    }
  }
}

// `require a: x <= 0.6` (written to dir/a.req) screened twice: keeping every row, the
// reference, then keeping only the rows the bins near the thresholds gather.
std::pair<ScreenRun, ScreenRun> kept_and_gathered(const io::Dataset& data, const std::string& dir) {
  const expr::RuleSet a = load_rules(write_text(dir, "a.req", "require a: x <= 0.6\n"), data);
  ScreenOptions keep, gather;
  gather.keep_rows = false;
  return {run_screen({&a}, data, LimitSpec{}, keep), run_screen({&a}, data, LimitSpec{}, gather)};
}

TEST(RunScreen, AnUnfairFirstRowGroupHasItsMissedBinsReadAgain) {
  // Group 0 holds only VDVs of 50-51, all included; the switch-over of the whole data
  // lies far below them (and the percentile of the included well inside): the bins
  // gathered from the first group's estimate miss, and the second pass, reading only
  // the missed bins, must give the report of a run that kept every row.
  const fixtures::TempDir tmp("screen-unfair");
  const std::filesystem::path& dir = tmp.path();
  const io::Dataset data =
      io::Dataset::open(write_groups(dir.string() + "/unfair.parquet", 12, 5000, true));
  const auto [want, got] = kept_and_gathered(data, dir.string());
  EXPECT_EQ(want.report.passes, 1);
  EXPECT_EQ(got.report.passes, 2);
  EXPECT_EQ(json_without_passes(got.report), render_json(want.report));
  // The premise: the switch-over lies below every value of group 0.
  ASSERT_TRUE(want.report.rule_sets[0].switchover.defined);
  EXPECT_LT(want.report.rule_sets[0].switchover.at.threshold, 50.0);
  EXPECT_NE(render_text(got.report).find("2 passes"), std::string::npos);
}

TEST(RunScreen, ALaterChoiceThatDropsAThresholdsBinHasItReadAgain) {
  // Group 0 mixes a low law (log-normal) and a high one (20-21) half and half; groups 1-5
  // hold only low values, groups 6-11 only high ones. From group 0 the scan keeps the
  // bins where the switch-over and the limit really fall; the samples of groups 0-1,
  // 0-2, ... put them among the low values, so the narrowed choice drops those bins and
  // the thresholds' bins are read again. Oracles: sorts of the values, and a run that
  // kept every row.
  const fixtures::TempDir tmp("screen-narrowed");
  const std::string path = tmp.path().string() + "/drift.parquet";
  constexpr int kGroups = 12, kRows = 5000;
  std::vector<double> all_x, all_vdv;
  {
    std::vector<io::ColumnDescriptor> schema = {
        io::make_descriptor("x", io::ValueType::float64, false),
        io::make_descriptor("VDV", io::ValueType::float64, false)};
    io::parquet::WriterOptions wo;
    wo.row_group_rows = kRows;
    io::parquet::ParquetWriter w(path, schema, wo);
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::lognormal_distribution<double> low(0.8, 0.5);
    for (int g = 0; g < kGroups; ++g) {
      io::Table t = io::empty_table(schema);
      t.num_rows = kRows;
      for (int i = 0; i < kRows; ++i) {
        const bool high = g == 0 ? i % 2 == 1 : g >= 6;
        all_x.push_back(u(rng));
        all_vdv.push_back(high ? 20.0 + u(rng) : low(rng));
        t.columns[0].as<double>().push_back(all_x.back());
        t.columns[1].as<double>().push_back(all_vdv.back());
      }
      w.write(t);
    }
    w.close();
  }
  const io::Dataset data = io::Dataset::open(path);
  const auto [want, got] = kept_and_gathered(data, tmp.path().string());
  EXPECT_EQ(want.report.passes, 1);
  EXPECT_GE(got.report.passes, 2);
  EXPECT_EQ(json_without_passes(got.report), render_json(want.report));

  // The thresholds from sorts: the switch-over is the value of rank #included - 1, the
  // limit the 95th percentile of the included values (linear interpolation).
  std::vector<double> valid = all_vdv, included;
  for (std::size_t i = 0; i < all_x.size(); ++i) {
    if (all_x[i] <= 0.6) included.push_back(all_vdv[i]);
  }
  std::sort(valid.begin(), valid.end());
  std::sort(included.begin(), included.end());
  const double switchover = valid[included.size() - 1];
  const double h = 0.95 * static_cast<double>(included.size() - 1);
  const auto lo = static_cast<std::size_t>(h);
  const double limit =
      included[lo] + (h - static_cast<double>(lo)) * (included[lo + 1] - included[lo]);
  ASSERT_TRUE(got.report.rule_sets[0].switchover.defined);
  EXPECT_EQ(got.report.rule_sets[0].switchover.at.threshold, switchover);
  EXPECT_DOUBLE_EQ(got.report.limit, limit);
  EXPECT_GT(switchover, 20.0);

  // The premise: group 0 alone predicts both thresholds' bins (one pass without the
  // later choices).
  const BinScale& scale = want.rows[0].bins.scale;
  MetricBinCounter counter(scale);
  std::vector<std::uint8_t> flags;
  std::int64_t in0 = 0;
  for (int i = 0; i < kRows; ++i) {
    flags.push_back(static_cast<std::uint8_t>(kValid | (all_x[i] <= 0.6 ? kIncluded : 0)));
    in0 += all_x[i] <= 0.6;
  }
  counter.add(all_vdv.data(), flags.data(), kRows);
  MetricBins group0;
  counter.flush_into(group0);
  const auto holds = [](KeyRange r, double v) {
    return r.lo <= order_key(v) && order_key(v) <= r.hi;
  };
  const double unseen = 1.0 - 1.0 / kGroups;
  EXPECT_TRUE(
      holds(estimate_rank_keys(group0, kValid, static_cast<double>(in0) / kRows, true, unseen),
            switchover));
  EXPECT_TRUE(holds(estimate_rank_keys(group0, kValid | kIncluded, 0.95, false, unseen), limit));
}

}  // namespace
}  // namespace mountscreen::screen
