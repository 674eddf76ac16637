#include "engine/screen/screening.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/io/parquet/writer.hpp"
#include "engine/report/screen_text.hpp"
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

TEST(RunScreen, AnUnfairFirstRowGroupHasItsMissedBinsReadAgain) {
  // Group 0 holds only VDVs of 50-51, all included; the switch-over of the whole data
  // lies far below them (and the percentile of the included well inside): the bins
  // gathered from the first group's estimate miss, and the second pass, reading only
  // the missed bins, must give the report of a run that kept every row.
  const fixtures::TempDir tmp("screen-unfair");
  const std::filesystem::path& dir = tmp.path();
  const io::Dataset data =
      io::Dataset::open(write_groups(dir.string() + "/unfair.parquet", 12, 5000, true));
  const expr::RuleSet a =
      load_rules(write_text(dir.string(), "a.req", "require a: x <= 0.6\n"), data);
  ScreenOptions keep, gather;
  gather.keep_rows = false;
  const ScreenRun want = run_screen({&a}, data, LimitSpec{}, keep);
  const ScreenRun got = run_screen({&a}, data, LimitSpec{}, gather);
  EXPECT_EQ(want.report.passes, 1);
  EXPECT_EQ(got.report.passes, 2);
  EXPECT_EQ(json_without_passes(got.report), render_json(want.report));
  // The premise: the switch-over lies below every value of group 0.
  ASSERT_TRUE(want.report.rule_sets[0].switchover.defined);
  EXPECT_LT(want.report.rule_sets[0].switchover.at.threshold, 50.0);
  EXPECT_NE(render_text(got.report).find("2 passes"), std::string::npos);
}

}  // namespace
}  // namespace mountscreen::screen
