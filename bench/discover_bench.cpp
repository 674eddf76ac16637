// Google Benchmark of requirement discovery's kernels (docs/discovery.md) on synthetic
// in-memory columns of 2^20 rows: no Parquet, no rule files.
//
//   BM_RankColumn/<shape>  discover::rank_column: one column's best single limit at
//                    both directions, its counts at the switch-over and the limit
//                    thresholds and its Spearman rho, against a metric shared by
//                    every column (RankContext, built once). Shapes: 0 normal values,
//                    1 values crossing zero with a heavy tail (like the Gamma
//                    entries), 2 a few hundred distinct values (many exact ties).
//                    items = rows, so items_per_second is rows/s on one core.
//   BM_RankContext   the metric's order, computed once per ranking; items = rows.
//   BM_SuggestDirection  the inner step of suggest's search: the offsets
//                    s = cos(theta) y' - sin(theta) x' of one direction over a pair's
//                    standardised rows, each carrying whether its metric is
//                    acceptable, and the acceptable rows among the n smallest
//                    (discover::included_good); items = rows.
// `screen rank` does one BM_RankColumn per column (plus reading it); `suggest` does
// thousands of BM_SuggestDirection steps on its sample and its refined pairs.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "engine/discover/rank.hpp"
#include "engine/discover/suggest.hpp"

namespace {

using namespace mountscreen;

constexpr std::size_t kRows = std::size_t{1} << 20;

struct Data {
  std::vector<double> metric, x, y;
  std::vector<std::vector<double>> columns;  // by shape
};

const Data& data() {
  static const Data d = [] {
    Data out;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> z(0.0, 1.0);
    out.metric.resize(kRows);
    out.x.resize(kRows);
    out.y.resize(kRows);
    out.columns.assign(3, std::vector<double>(kRows));
    for (std::size_t i = 0; i < kRows; ++i) {
      const double a = z(rng), b = z(rng);
      out.x[i] = a;
      out.y[i] = b;
      out.metric[i] = 400.0 + 30.0 * a - 20.0 * b + 15.0 * z(rng);
      out.columns[0][i] = 10.0 + 3.0 * a + z(rng);
      out.columns[1][i] = 1e-3 * std::exp(2.0 * z(rng)) * (z(rng) < -0.5 ? -1.0 : 1.0);
      out.columns[2][i] = std::round(50.0 * b) / 50.0;
    }
    return out;
  }();
  return d;
}

constexpr std::int64_t kIncluded = static_cast<std::int64_t>(kRows * 3 / 5);

void BM_RankContext(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    const discover::RankContext ctx(d.metric, {}, kIncluded, 430.0);
    benchmark::DoNotOptimize(ctx.bt);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kRows));
}
BENCHMARK(BM_RankContext)->Unit(benchmark::kMillisecond);

void BM_RankColumn(benchmark::State& state) {
  const Data& d = data();
  const discover::RankContext ctx(d.metric, {}, kIncluded, 430.0);
  const std::vector<double>& column = d.columns[static_cast<std::size_t>(state.range(0))];
  discover::RankScratch scratch;
  for (auto _ : state) {
    std::string skipped;
    const discover::RankEntry e = discover::rank_column(
        "c", column, ctx, discover::Objective::switch_over, &skipped, scratch, std::nullopt);
    benchmark::DoNotOptimize(e.spearman);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kRows));
}
BENCHMARK(BM_RankColumn)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_SuggestDirection(benchmark::State& state) {
  const Data& d = data();
  std::vector<std::uint8_t> good(kRows);
  for (std::size_t i = 0; i < kRows; ++i) good[i] = d.metric[i] <= 400.0 ? 1 : 0;
  std::vector<double> s(kRows);
  const auto n = static_cast<std::size_t>(kIncluded);
  double theta = 0.3;
  for (auto _ : state) {
    const double c = std::cos(theta), sn = std::sin(theta);
    for (std::size_t i = 0; i < kRows; ++i)
      s[i] = discover::with_flag(c * d.y[i] - sn * d.x[i], good[i] != 0);
    benchmark::DoNotOptimize(discover::included_good(s, n));
    theta += 0.01;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kRows));
}
BENCHMARK(BM_SuggestDirection)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
