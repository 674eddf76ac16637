// Google Benchmark of the compiled rule program alone (engine/expr/program.hpp) on
// in-memory columns: no Parquet, no conversion, no metrics.
//
//   BM_ProgramLine   `require line: EA_CG_z <= 1250 * Gamma[5][1][5] + 95.7` over
//                    2^20 rows of EA_CG_z, Gamma_5_1_5 and VDV (the metric, checked
//                    for NaN like every referenced column), in batches of the
//                    program's max_batch. One comparison per row, so
//                    `items_per_second` is row-comparisons/s on one core.
//   BM_ProgramLineMasked  the same with a validity mask on every column (nullable
//                    columns as a Parquet file with OPTIONAL fields gives them).
//   BM_SwitchoverSelect / BM_LimitSelect  the order statistics behind the two
//                    thresholds (screen::select_metric) over the per-row outputs of
//                    that rule on 2^20 rows: rank n_included among the valid rows, and
//                    the 95th percentile among the included ones; items = rows.
//   BM_MetricBinCount  what evaluate() adds per row for the thresholds: counting the
//                    rows per metric bin (screen::MetricBinCounter); items = rows.
//   BM_MetricBinGather  the same counting while gathering the rows of the bins near
//                    both thresholds (a plain `screen` does this on every batch but
//                    the first): the bins of the valid rows ranked 47-53 % and 92-98 %,
//                    about 12 % of the rows; items = rows.
//   BM_BinnedThresholds  every threshold of the report from those bins
//                    (screen::BinnedMetric): counts, the limit, the switch-over and
//                    BT/AT-I/BT-E at both, one gathering pass; items = rows.
// The target (docs/benchmarks.md): >= 500 M row-comparisons/s per core for this rule.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "engine/expr/binder.hpp"
#include "engine/expr/program.hpp"
#include "engine/screen/metrics.hpp"
#include "grammar/parser.hpp"

namespace {

using namespace mountscreen;

constexpr std::size_t kRows = std::size_t{1} << 20;

expr::RuleSet line_rule() {
  const auto parsed =
      grammar::parse_rules("require line: EA_CG_z <= 1250 * Gamma[5][1][5] + 95.7\n", "line.req");
  if (!parsed.ok()) throw std::runtime_error("line.req does not parse");
  const std::vector<expr::ColumnInfo> columns = {
      {"VDV", true}, {"EA_CG_z", true}, {"Gamma_5_1_5", true}};
  auto bound = expr::bind(parsed.file, columns);
  if (!bound.rules) throw std::runtime_error("line.req does not bind");
  return *bound.rules;
}

struct Columns {
  std::vector<std::vector<double>> values;
  std::vector<std::vector<std::uint8_t>> validity;
};

// The MC-like shape of bench/make-mc-like.mjs: EA_CG_z ~ 720 ± 280, Gamma uniform
// [0, 1), VDV log-normal; values by column name, in the rule set's slot order.
Columns make_columns(const expr::RuleSet& rs, bool masked) {
  std::mt19937_64 rng(20221120);
  std::normal_distribution<double> ea(720.0, 280.0), lv(0.8, 0.5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Columns c;
  for (const auto& name : rs.columns) {
    std::vector<double> v(kRows);
    for (auto& x : v) x = name == "EA_CG_z" ? ea(rng) : name == "VDV" ? std::exp(lv(rng)) : u(rng);
    c.values.push_back(std::move(v));
    c.validity.emplace_back(masked ? kRows : 0, std::uint8_t{1});
  }
  return c;
}

void run_program(benchmark::State& state, bool masked) {
  const expr::RuleSet rs = line_rule();
  const Columns cols = make_columns(rs, masked);
  expr::Program prog(rs);
  expr::BatchOutput out;
  std::int64_t included = 0;
  for (auto _ : state) {
    included = 0;
    for (std::size_t start = 0; start < kRows; start += prog.max_batch()) {
      expr::BatchInput in;
      in.rows = std::min(prog.max_batch(), kRows - start);
      for (std::size_t s = 0; s < cols.values.size(); ++s) {
        in.columns.push_back(cols.values[s].data() + start);
        in.validity.push_back(masked ? cols.validity[s].data() + start : nullptr);
      }
      prog.run(in, out);
      for (std::size_t i = 0; i < in.rows; ++i) included += out.included[i];
    }
    benchmark::DoNotOptimize(included);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kRows));
  state.counters["included"] = static_cast<double>(included);
  state.counters["rows"] = static_cast<double>(kRows);
}

void BM_ProgramLine(benchmark::State& state) { run_program(state, false); }
void BM_ProgramLineMasked(benchmark::State& state) { run_program(state, true); }

// The per-row outputs of the line rule, as screen::evaluate leaves them.
screen::RuleSetRows line_rows() {
  const expr::RuleSet rs = line_rule();
  const Columns cols = make_columns(rs, false);
  expr::Program prog(rs);
  expr::BatchOutput out;
  screen::RuleSetRows rows;
  const std::size_t metric = static_cast<std::size_t>(rs.metric_slot);
  for (std::size_t start = 0; start < kRows; start += prog.max_batch()) {
    expr::BatchInput in;
    in.rows = std::min(prog.max_batch(), kRows - start);
    for (const auto& v : cols.values) {
      in.columns.push_back(v.data() + start);
      in.validity.push_back(nullptr);
    }
    prog.run(in, out);
    for (std::size_t i = 0; i < in.rows; ++i) {
      rows.metric.push_back(out.valid[i] ? cols.values[metric][start + i] : std::nan(""));
      rows.flags.push_back(static_cast<std::uint8_t>((out.valid[i] ? screen::kValid : 0) |
                                                     (out.included[i] ? screen::kIncluded : 0)));
    }
  }
  return rows;
}

void BM_SwitchoverSelect(benchmark::State& state) {
  const screen::RuleSetRows rows = line_rows();
  const auto k = static_cast<std::size_t>(screen::count(rows).included - 1);
  for (auto _ : state) benchmark::DoNotOptimize(screen::select_metric(rows, screen::kValid, k));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kRows));
}

void BM_LimitSelect(benchmark::State& state) {
  const screen::RuleSetRows rows = line_rows();
  for (auto _ : state) benchmark::DoNotOptimize(screen::included_percentile(rows, 95.0));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kRows));
}

screen::BinScale vdv_scale(const screen::RuleSetRows& rows) {
  double lo = INFINITY, hi = -INFINITY;
  for (const double v : rows.metric) {
    if (!std::isnan(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  return screen::BinScale::covering(lo, hi);
}

void BM_MetricBinCount(benchmark::State& state) {
  const screen::RuleSetRows rows = line_rows();
  screen::MetricBinCounter counter(vdv_scale(rows));
  screen::MetricBins bins;
  for (auto _ : state) {
    counter.add(rows.metric.data(), rows.flags.data(), kRows);
    state.PauseTiming();
    counter.flush_into(bins);
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kRows));
}

void BM_MetricBinGather(benchmark::State& state) {
  const screen::RuleSetRows rows = line_rows();
  const screen::BinScale scale = vdv_scale(rows);
  const auto n_valid = static_cast<double>(screen::count(rows).valid);
  const auto key_at = [&](double q) {
    const auto k = static_cast<std::size_t>(q * (n_valid - 1.0));
    return screen::order_key(screen::select_metric(rows, screen::kValid, k).first);
  };
  const std::vector<screen::KeyRange> ranges = {{key_at(0.47), key_at(0.53)},
                                                {key_at(0.92), key_at(0.98)}};
  const std::vector<screen::CellSpan> spans =
      screen::cell_spans(screen::bins_reached(scale, ranges));
  screen::MetricBinCounter counter(scale);
  screen::MetricBins bins;
  screen::GatheredRows gathered;
  std::size_t n_gathered = 0;
  for (auto _ : state) {
    counter.add(rows.metric.data(), rows.flags.data(), kRows, spans, &gathered);
    state.PauseTiming();
    counter.flush_into(bins);
    n_gathered = gathered.values.size();
    gathered.values.clear();
    gathered.cells.clear();
    state.ResumeTiming();
  }
  state.counters["gathered"] = static_cast<double>(n_gathered);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kRows));
}

void BM_BinnedThresholds(benchmark::State& state) {
  screen::RuleSetRows rows = line_rows();
  screen::MetricBinCounter counter(vdv_scale(rows));
  counter.add(rows.metric.data(), rows.flags.data(), kRows);
  counter.flush_into(rows.bins);
  for (auto _ : state) {
    screen::BinnedMetric b(rows);  // on the calling thread: a per-core figure
    b.want_included_percentile(95.0);
    b.want_select(screen::kValid, static_cast<std::size_t>(b.counts().included - 1));
    const double limit = b.included_percentile(95.0);
    benchmark::DoNotOptimize(b.at(limit));
    benchmark::DoNotOptimize(b.switchover());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kRows));
}

BENCHMARK(BM_ProgramLine)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_MetricBinCount)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_MetricBinGather)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_BinnedThresholds)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_SwitchoverSelect)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_LimitSelect)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_ProgramLineMasked)->Unit(benchmark::kMillisecond)->MinTime(0.5);

}  // namespace

BENCHMARK_MAIN();
