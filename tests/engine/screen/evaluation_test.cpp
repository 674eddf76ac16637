#include "engine/screen/evaluation.hpp"
#include "engine/exec/executor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "engine/io/parquet/writer.hpp"
#include "engine/screen/metrics.hpp"
#include "engine/screen/screening.hpp"
#include "tests/support/files.hpp"

namespace mountscreen::screen {
namespace {

const std::string kMcLike =
    std::string(MOUNTSCREEN_TEST_DATA_DIR) + "/parquet/mc_like_small.parquet";

using fixtures::write_text;

TEST(Evaluation, CountsMatchDuckDbOnTheMcLikeFixture) {
  // Reference: DuckDB 1.5.6's answers stored with the fixture (mc_like_small.expect.json):
  //   EA_CG_z <= 1250*Gamma_5_1_5 + 95.7          -> 1525 included
  //   VDV > 3.0 AND Gamma_1_2_3 < 0.5              -> 446
  //   NOT (EA_CG_z > 900 OR Gamma_6_6_6 >= 0.25)   -> 523
  //   quantile_cont(VDV, 0.95)                     -> 5.1669723869455995
  const fixtures::TempDir tmp("eval-duckdb");
  const std::filesystem::path& dir = tmp.path();
  const io::Dataset data = io::Dataset::open(kMcLike);
  const expr::RuleSet a = load_rules(
      write_text(dir.string(), "a.req", "require r: EA_CG_z <= 1250 * Gamma[5][1][5] + 95.7\n"),
      data);
  const expr::RuleSet b = load_rules(
      write_text(dir.string(), "b.req", "require r: VDV > 3.0 and Gamma[1][2][3] < 0.5\n"), data);
  const expr::RuleSet c =
      load_rules(write_text(dir.string(), "c.req",
                            "require r: not (EA_CG_z > 900 or Gamma[RZ][RZ][RZ] >= 0.25)\n"),
                 data);
  const auto rows = evaluate({&a, &b, &c}, data);
  EXPECT_EQ(count(rows[0]).included, 1525);
  EXPECT_EQ(count(rows[0]).excluded, 1475);
  EXPECT_EQ(count(rows[1]).included, 446);
  EXPECT_EQ(count(rows[2]).included, 523);
  EXPECT_EQ(count(rows[2]).invalid, 0);
  std::vector<double> vdv(rows[0].metric.begin(), rows[0].metric.end());
  EXPECT_NEAR(percentile(vdv, 95.0), 5.1669723869455995, 1e-12);
}

TEST(Evaluation, PartitionAndConjunctionProperties) {
  const fixtures::TempDir tmp("eval-props");
  const std::filesystem::path& dir = tmp.path();
  const io::Dataset data = io::Dataset::open(kMcLike);
  const expr::RuleSet a =
      load_rules(write_text(dir.string(), "a.req", "require a: EA_CG_z <= 400\n"), data);
  const expr::RuleSet ab =
      load_rules(write_text(dir.string(), "ab.req",
                            "require a: EA_CG_z <= 400\nrequire b: Gamma[1][1][1] < 0.3\n"),
                 data);
  const auto rows = evaluate({&a, &ab}, data);
  for (const auto& r : rows) {
    const Counts c = count(r);
    EXPECT_EQ(c.included + c.excluded + c.invalid, c.total);
  }
  for (std::size_t i = 0; i < rows[0].flags.size(); ++i) {
    // `A and B` includes a subset of what `A` includes.
    if (rows[1].flags[i] & kIncluded) {
      EXPECT_TRUE(rows[0].flags[i] & kIncluded) << i;
    }
  }
  // Failing counts: each requirement alone excludes no more than it fails.
  EXPECT_LE(rows[1].alone[0], rows[1].fails[0]);
  EXPECT_LE(rows[1].alone[1], rows[1].fails[1]);
}

TEST(Evaluation, NullAndNanRowsAreInvalidNotExcluded) {
  const fixtures::TempDir tmp("eval-nan");
  const std::filesystem::path& dir = tmp.path();
  const std::string csv = dir.string() + "/d.csv";
  std::ofstream(csv) << "VDV,x\n1.0,1\n2.0,\n,3\n4.0,NaN\n5.0,10\n";
  const io::Dataset data = io::Dataset::open(csv);
  const expr::RuleSet r =
      load_rules(write_text(dir.string(), "r.req", "require small: x <= 5\n"), data);
  const auto rows = evaluate({&r}, data);
  const Counts c = count(rows[0]);
  EXPECT_EQ(c.total, 5);
  EXPECT_EQ(c.invalid, 3);  // NULL x, NULL VDV, NaN x
  EXPECT_EQ(c.included, 1);
  EXPECT_EQ(c.excluded, 1);
  // A NaN computed from valid inputs (sqrt of a negative) is invalid too.
  const expr::RuleSet s =
      load_rules(write_text(dir.string(), "s.req", "require r: sqrt(x - 2) < 100\n"), data);
  EXPECT_EQ(count(evaluate({&s}, data)[0]).invalid, 4);
}

// Eight row groups of 1000 rows; x rises with the group (group g holds x in
// [10 g, 10 g + 9.99]); y, z uniform in [0, 1) with NaNs in y in group 3; VDV
// log-normal with NaNs in group 5. Written by our writer, which states that float
// chunks with min/max hold no NaN.
std::string write_sorted_groups(const std::string& dir) {
  std::vector<io::ColumnDescriptor> schema = {
      io::make_descriptor("id", io::ValueType::int64, false),
      io::make_descriptor("x", io::ValueType::float64, false),
      io::make_descriptor("y", io::ValueType::float64, false),
      io::make_descriptor("z", io::ValueType::float64, false),
      io::make_descriptor("VDV", io::ValueType::float64, false)};
  io::parquet::WriterOptions wo;
  wo.row_group_rows = 1000;
  const std::string path = dir + "/sorted.parquet";
  io::parquet::ParquetWriter w(path, schema, wo);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.8, 0.5);
  for (int group = 0; group < 8; ++group) {
    io::Table t;
    t.num_rows = 1000;
    for (const auto& d : schema) {
      io::Column c;
      c.descriptor = d;
      c.values = io::make_values(d.value_type);
      t.columns.push_back(std::move(c));
    }
    for (int i = 0; i < 1000; ++i) {
      t.columns[0].as<std::int64_t>().push_back(group * 1000 + i);
      t.columns[1].as<double>().push_back(10.0 * group + 9.99 * u(rng));
      t.columns[2].as<double>().push_back(group == 3 && i % 97 == 0 ? std::nan("") : u(rng));
      t.columns[3].as<double>().push_back(u(rng));
      t.columns[4].as<double>().push_back(group == 5 && i % 89 == 0 ? std::nan("")
                                                                    : std::exp(g(rng)));
    }
    w.write(t);
  }
  w.close();
  return path;
}

bool same_rows(const RuleSetRows& a, const RuleSetRows& b) {
  return a.flags == b.flags && a.fails == b.fails && a.alone == b.alone &&
         a.metric.size() == b.metric.size() &&
         std::memcmp(a.metric.data(), b.metric.data(), a.metric.size() * sizeof(double)) == 0;
}

TEST(Evaluation, RowGroupStatisticsSkipWorkWithoutChangingResults) {
  const fixtures::TempDir tmp("eval-stats");
  const std::filesystem::path& dir = tmp.path();
  const io::Dataset data = io::Dataset::open(write_sorted_groups(dir.string()));
  ASSERT_EQ(data.num_batches(), 8U);
  const expr::RuleSet one = load_rules(
      write_text(dir.string(), "one.req", "require a: x <= 35\nrequire b: y < 0.7\n"), data);
  const expr::RuleSet two = load_rules(
      write_text(dir.string(), "two.req", "require lo: x >= 20\nrequire m: z <= 0.5\n"), data);

  EvaluateOptions plain;
  plain.use_statistics = false;
  exec::Executor plain_executor(1);
  plain.executor = &plain_executor;
  ScanStats plain_scan;
  plain.stats = &plain_scan;
  const auto want = evaluate({&one, &two}, data, plain);
  EXPECT_EQ(plain_scan.chunks_skipped, 0);

  for (const int threads : {1, 2}) {
    EvaluateOptions with;
    exec::Executor with_executor(threads);
    with.executor = &with_executor;
    ScanStats scan;
    with.stats = &scan;
    const auto got = evaluate({&one, &two}, data, with);
    ASSERT_EQ(got.size(), 2U);
    EXPECT_TRUE(same_rows(got[0], want[0])) << threads << " threads";
    EXPECT_TRUE(same_rows(got[1], want[1])) << threads << " threads";
    // By construction: `a` (x <= 35) holds in groups 0-2, fails in 4-7, is open in 3;
    // `lo` (x >= 20) fails in 0-1 and holds in 2-7; y and z decide nothing. So x is
    // left unread in every group but 3, and 7 + 8 (batch, requirement) pairs are decided.
    EXPECT_EQ(scan.batches, 8);
    EXPECT_EQ(scan.chunks_skipped, 7);
    EXPECT_EQ(scan.chunks_read, 8 * 4 - 7);
    EXPECT_EQ(scan.decided, 15);
  }
  // The NaNs are counted as invalid either way: 11 y-NaN rows (group 3) for `one`, and
  // the 12 VDV-NaN rows (group 5) for both.
  EXPECT_EQ(count(want[0]).invalid, 11 + 12);
  EXPECT_EQ(count(want[1]).invalid, 12);
}

bool same_bins(const MetricBins& a, const MetricBins& b) {
  return a.scale == b.scale && a.included == b.included && a.excluded == b.excluded;
}

TEST(Evaluation, ResultsDoNotDependOnThreadsWhateverTheBinScale) {
  // The scan hands out column chunks in file order and pieces of decoded batches to
  // whichever thread is free, through a few batch buffers: more threads than batches,
  // as many as buffers, or one must give the same rows, counts and bins. VDV has NaNs
  // in group 5, so its chunk there has no min/max: its bin scale comes from the
  // first batch read (the batches decoded before it wait); z has statistics
  // everywhere, so its scale comes from the file.
  const fixtures::TempDir tmp("eval-threads");
  const std::filesystem::path& dir = tmp.path();
  const io::Dataset data = io::Dataset::open(write_sorted_groups(dir.string()));
  ASSERT_FALSE(data.value_bounds("VDV").has_value());
  ASSERT_TRUE(data.value_bounds("z").has_value());
  const expr::RuleSet by_vdv = load_rules(
      write_text(dir.string(), "v.req", "require a: x <= 35\nrequire b: y < 0.7\n"), data);
  const expr::RuleSet by_z = load_rules(
      write_text(dir.string(), "z.req", "metric z\nrequire lo: x >= 20 or y > 0.9\n"), data);
  for (const expr::RuleSet* rules : {&by_vdv, &by_z}) {
    EvaluateOptions one;
    exec::Executor one_executor(1);
    one.executor = &one_executor;
    one.metric_bins = true;
    one.per_row_detail = true;
    const auto want = evaluate({rules}, data, one);
    // The bins against direct counts of the rows.
    const Counts c = count(want[0]);
    std::int64_t in_bins = 0, ex_bins = 0;
    for (std::size_t b = 0; b < kMetricBins; ++b) {
      in_bins += want[0].bins.included[b];
      ex_bins += want[0].bins.excluded[b];
    }
    EXPECT_EQ(in_bins, c.included);
    EXPECT_EQ(ex_bins, c.excluded);
    for (const int threads : {2, 3, 4, 9, 16}) {
      EvaluateOptions many = one;
      exec::Executor many_executor(threads);
      many.executor = &many_executor;
      const auto got = evaluate({rules}, data, many);
      EXPECT_TRUE(same_rows(got[0], want[0])) << rules->path << ", " << threads << " threads";
      EXPECT_TRUE(same_bins(got[0].bins, want[0].bins))
          << rules->path << ", " << threads << " threads";
      EXPECT_EQ(got[0].ids, want[0].ids);
      EXPECT_EQ(got[0].first_failing, want[0].first_failing);
    }
  }
}

TEST(Evaluation, WithoutKeptRowsTheScanGathersExactlyTheChosenBins) {
  // Oracle: a scan that keeps every row. Without kept rows the counts and bins must be
  // the same, the chooser must see exactly the bin counts of the first batch, then of
  // the first 2 and 4 batches (of 8), and the gathered rows must be the kept valid rows
  // of the bins its ranges reach, for any thread count. VDV's scale comes from the first
  // batch (NaNs, no statistics), z's from the file.
  const fixtures::TempDir tmp("eval-gather");
  const std::filesystem::path& dir = tmp.path();
  const io::Dataset data = io::Dataset::open(write_sorted_groups(dir.string()));
  const expr::RuleSet by_vdv = load_rules(
      write_text(dir.string(), "v.req", "require a: x <= 35\nrequire b: y < 0.7\n"), data);
  const expr::RuleSet by_z = load_rules(
      write_text(dir.string(), "z.req", "metric z\nrequire lo: x >= 20 or y > 0.9\n"), data);
  EvaluateOptions kept;
  kept.metric_bins = true;
  exec::Executor kept_executor(1);
  kept.executor = &kept_executor;
  const auto want = evaluate({&by_vdv, &by_z}, data, kept);
  for (const int threads : {1, 2, 3, 9}) {
    int calls = 0;
    std::vector<std::vector<KeyRange>> chosen;
    EvaluateOptions gather = kept;
    exec::Executor gather_executor(threads);
    gather.executor = &gather_executor;
    gather.keep_rows = false;
    gather.gather = [&](const std::vector<MetricBins>& first) {
      ++calls;
      EXPECT_EQ(first.size(), 2U);
      chosen.assign(first.size(), {});
      for (std::size_t r = 0; r < first.size(); ++r) {
        // Batch 0's rows (1000), then those of batches [0, 2) and [0, 4), counted in the
        // scan's scale.
        MetricBinCounter c(want[r].bins.scale);
        c.add(want[r].metric.data(), want[r].flags.data(), std::size_t{1000} << (calls - 1));
        MetricBins expect;
        c.flush_into(expect);
        EXPECT_TRUE(same_bins(first[r], expect)) << r << ", call " << calls;
        // Two ranges: about the middle of the first batch's values, and one exact key.
        std::vector<double> v;
        for (std::size_t i = 0; i < 1000; ++i) {
          if ((want[r].flags[i] & kValid) != 0) v.push_back(want[r].metric[i]);
        }
        std::sort(v.begin(), v.end());
        chosen[r] = {{order_key(v[300]), order_key(v[600])},
                     {order_key(v[900]), order_key(v[900])}};
      }
      return chosen;
    };
    const auto got = evaluate({&by_vdv, &by_z}, data, gather);
    EXPECT_EQ(calls, 3) << threads << " threads";
    for (std::size_t r = 0; r < 2; ++r) {
      const std::string where = std::to_string(r) + ", " + std::to_string(threads) + " threads";
      EXPECT_EQ(got[r].n_rows, want[r].n_rows) << where;
      EXPECT_TRUE(got[r].metric.empty() && got[r].flags.empty()) << where;
      EXPECT_EQ(got[r].fails, want[r].fails) << where;
      EXPECT_EQ(got[r].alone, want[r].alone) << where;
      EXPECT_TRUE(same_bins(got[r].bins, want[r].bins)) << where;
      const std::vector<std::uint8_t> reached = bins_reached(want[r].bins.scale, chosen[r]);
      EXPECT_EQ(got[r].gathered.complete, reached) << where;
      std::vector<std::pair<double, std::uint32_t>> expect, have;
      for (std::size_t i = 0; i < want[r].n_rows; ++i) {
        if ((want[r].flags[i] & kValid) == 0) continue;
        const std::size_t b = want[r].bins.scale.bin(want[r].metric[i]);
        if (reached[b] == 0) continue;
        expect.emplace_back(want[r].metric[i], static_cast<std::uint32_t>(
                                                   2 * b + ((want[r].flags[i] & kIncluded) >> 1)));
      }
      for (const GatheredRows& part : got[r].gathered.parts) {
        for (std::size_t i = 0; i < part.values.size(); ++i)
          have.emplace_back(part.values[i], part.cells[i]);
      }
      std::sort(expect.begin(), expect.end());
      std::sort(have.begin(), have.end());
      EXPECT_EQ(have, expect) << where;
      EXPECT_GT(expect.size(), 1000U) << where;  // rows of later batches too
    }
  }
  // A failing chooser stops the scan with its error; options that cannot work are refused.
  for (const int threads : {1, 2}) {
    EvaluateOptions bad = kept;
    exec::Executor bad_executor(threads);
    bad.executor = &bad_executor;
    bad.keep_rows = false;
    bad.gather = [](const std::vector<MetricBins>&) -> std::vector<std::vector<KeyRange>> {
      throw std::runtime_error("chooser failed");
    };
    EXPECT_THROW(evaluate({&by_vdv}, data, bad), std::runtime_error);
  }
  EvaluateOptions no_chooser = kept;
  no_chooser.keep_rows = false;
  EXPECT_THROW(evaluate({&by_vdv}, data, no_chooser), std::logic_error);
}

}  // namespace
}  // namespace mountscreen::screen
