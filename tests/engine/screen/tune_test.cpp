// screen::tune across ranks (threads with their own reducers, each reading its own run
// of row groups, tests/support/thread_ranks.hpp) against one process, for every goal,
// a range, a scanned second param and a param that is no additive offset; and the
// one-process answer against screens of the whole file at the ends of its interval.
#include "engine/screen/tune.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/io/parquet/writer.hpp"
#include "engine/report/tune_text.hpp"
#include "engine/screen/request.hpp"
#include "tests/support/files.hpp"
#include "tests/support/thread_ranks.hpp"

namespace mountscreen::screen {
namespace {

constexpr std::size_t kRows = 3000, kGroupRows = 500;

// x on a grid of 0.25 (ties between setups), y uniform, VDV rising with x and y.
std::string write_rows(const std::string& dir) {
  const std::vector<io::ColumnDescriptor> schema = {
      io::make_descriptor("x", io::ValueType::float64, false),
      io::make_descriptor("y", io::ValueType::float64, false),
      io::make_descriptor("VDV", io::ValueType::float64, false)};
  io::parquet::WriterOptions wo;
  wo.row_group_rows = kGroupRows;
  const std::string path = dir + "/rows.parquet";
  io::parquet::ParquetWriter w(path, schema, wo);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  io::Table t = io::empty_table(schema);
  t.num_rows = kRows;
  for (std::size_t i = 0; i < kRows; ++i) {
    const double x = std::round(u(rng) * 400.0) / 4.0, y = u(rng);
    t.columns[0].as<double>().push_back(x);
    t.columns[1].as<double>().push_back(y);
    t.columns[2].as<double>().push_back(0.01 * x + 0.5 * y + 0.3 * u(rng));
  }
  w.write(t);
  w.close();
  return path;
}

struct Tune : ::testing::Test {
  const fixtures::TempDir tmp{"tune"};
  const std::string data = write_rows(tmp.path().string());
  const std::string rules = fixtures::write_text(
      tmp.path().string(), "line.req",
      "metric VDV\nparam m = 40\nparam q = 0\nparam k = 1\n"
      "require y: y <= 0.9\nrequire line: x <= m * y + q\nrequire scaled: x * k <= 90\n");

  TuneSpec spec(const std::string& param) const {
    TuneSpec s;
    s.rules = {rules, std::nullopt, {}};
    s.param = param;
    return s;
  }
};

TEST_F(Tune, RanksGiveTheOneProcessResult) {
  std::vector<std::pair<std::string, TuneSpec>> specs;
  {
    TuneSpec s = spec("q");
    s.goal.included = 1200;
    specs.emplace_back("--included", s);
    s.range = std::pair{-10.0, 5.0};
    specs.emplace_back("--included --range", s);
    s = spec("q");
    s.goal.kind = TuneGoal::Kind::min_rpi;
    specs.emplace_back("--min-rpi", s);
    s.range = std::pair{-10.0, 5.0};
    specs.emplace_back("--min-rpi --range", s);
    s = spec("q");
    s.goal.kind = TuneGoal::Kind::min_rpi;
    s.limit = 0.6;
    s.scan_param = "m";
    s.scan_lo = 20.0;
    s.scan_hi = 60.0;
    s.scan_steps = 3;
    specs.emplace_back("--param m=20:60:3 --min-rpi --limit 0.6", s);
    s = spec("k");
    s.goal.included = 1200;
    specs.emplace_back("bisection", s);
  }
  for (const auto& entry : specs) {
    const std::string& name = entry.first;
    const TuneSpec& s = entry.second;
    const TuneResult alone = tune(s, io::Dataset::open(data));
    EXPECT_NE(alone.method.find(name == "bisection" ? "bisection" : "exact sweep"),
              std::string::npos)
        << name << ": " << alone.method;
    for (const int ranks : {2, 3}) {
      std::vector<TuneResult> got(static_cast<std::size_t>(ranks));
      fixtures::ThreadRanks(ranks).run([&](dist::Reducer& reducer) {
        io::Dataset mine = io::Dataset::open(data);
        const dist::Range r =
            dist::part_range(mine.num_batches(), static_cast<std::uint64_t>(ranks),
                             static_cast<std::uint64_t>(reducer.rank()));
        mine.restrict_batches(r.begin, r.end - r.begin);
        TuneSpec on_rank = s;
        on_rank.reducer = &reducer;
        got[static_cast<std::size_t>(reducer.rank())] = tune(on_rank, mine);
      });
      // The JSON `screen tune --format json` prints: every figure of the result.
      for (int r = 0; r < ranks; ++r) {
        EXPECT_EQ(report::render_json(got[static_cast<std::size_t>(r)]), report::render_json(alone))
            << name << ", rank " << r << " of " << ranks;
      }
    }
  }
}

TEST_F(Tune, TheIntervalEndsAreWhereTheCountChanges) {
  // Screens of the whole file: q in [lo, hi) includes the count asked for, a value
  // below lo fewer, hi more.
  TuneSpec s = spec("q");
  s.goal.included = 1200;
  const TuneResult t = tune(s, io::Dataset::open(data));
  ASSERT_TRUE(t.best.achieved);
  const auto included_at = [&](double q) {
    Request request;
    request.rules = {{rules, std::nullopt, {{"q", q}}}};
    request.limit = 1.0;
    return run(request, io::Dataset::open(data)).run.report.rule_sets.front().counts.included;
  };
  EXPECT_EQ(included_at(t.best.params.at("q")), 1200);
  EXPECT_EQ(included_at(t.best.lo), 1200);
  // (Just below: a margin computed at q itself rounds, so the ulp below lo may still
  // include the row whose breakpoint lo is.)
  EXPECT_LT(included_at(t.best.lo - 1e-9 * (1.0 + std::abs(t.best.lo))), 1200);
  EXPECT_GT(included_at(t.best.hi), 1200);
}

}  // namespace
}  // namespace mountscreen::screen
