// Google Benchmark programs for the Parquet codec.
//
//   BM_ReadColumns   reads the columns in $MOUNTSCREEN_BENCH_COLUMNS (default
//                    EA_CG_z,Gamma_5_1_5,VDV) of $MOUNTSCREEN_BENCH_FILE row group by
//                    row group and sums them (what a screening pass does); rows/s.
//   BM_WriteMcLike   writes $MOUNTSCREEN_BENCH_ROWS rows (default 1,000,000) of the
//                    219-column MC-like shape with zstd; one 128 Ki-row batch of
//                    values is generated up front and written repeatedly, so the
//                    time is the writer's alone; rows/s and bytes/s (raw values).
// bench/parquet_vs_duckdb.sh runs both beside DuckDB on the same file.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>

#include "engine/exec/executor.hpp"
#include "engine/io/parquet/reader.hpp"
#include "engine/io/parquet/writer.hpp"

namespace {

using namespace mountscreen::io;
namespace exec = mountscreen::exec;

std::string env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

void BM_ReadColumns(benchmark::State& state) {
  const std::string file = env("MOUNTSCREEN_BENCH_FILE", "");
  if (file.empty()) {
    state.SkipWithError("set MOUNTSCREEN_BENCH_FILE to a Parquet file");
    return;
  }
  std::vector<std::string> names;
  std::stringstream ss(env("MOUNTSCREEN_BENCH_COLUMNS", "EA_CG_z,Gamma_5_1_5,VDV"));
  for (std::string n; std::getline(ss, n, ',');) names.push_back(n);
  parquet::ReaderOptions options;
  exec::Executor options_executor(static_cast<int>(state.range(0)));
  options.executor = &options_executor;
  std::int64_t rows = 0;
  double check = 0;
  for (auto _ : state) {
    const auto reader = parquet::ParquetReader::open(file, options);
    const auto cols = reader.resolve(names);
    double sum = 0;
    // Batches reused from step to step, as a screening loop would; one row group per
    // thread per step.
    std::vector<Table> batch;
    const auto step = static_cast<std::size_t>(options_executor.threads());
    for (std::size_t g = 0; g < reader.num_row_groups(); g += step) {
      reader.read_row_groups(g, std::min(step, reader.num_row_groups() - g), cols, batch);
      for (const Table& t : batch) {
        for (const Column& c : t.columns) {
          for (const double v : c.as<double>()) sum += v;
        }
      }
    }
    benchmark::DoNotOptimize(sum);
    check = sum;
    rows += reader.num_rows();
  }
  state.SetItemsProcessed(rows);
  state.counters["sum"] = check;
  // Peak RSS of the process so far: with streaming it does not grow with the file.
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["peak_rss_MB"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
}
BENCHMARK(BM_ReadColumns)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

Table mc_like_batch(std::size_t rows) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Table t;
  t.num_rows = rows;
  Column id{make_descriptor("id", ValueType::int64, false), std::vector<std::int64_t>(rows), {}};
  for (std::size_t i = 0; i < rows; ++i) id.as<std::int64_t>()[i] = static_cast<std::int64_t>(i);
  t.columns.push_back(std::move(id));
  std::vector<std::string> names{"VDV", "EA_CG_z"};
  for (int a = 1; a <= 6; ++a)
    for (int b = 1; b <= 6; ++b)
      for (int c = 1; c <= 6; ++c)
        names.push_back("Gamma_" + std::to_string(a) + "_" + std::to_string(b) + "_" +
                        std::to_string(c));
  for (const std::string& n : names) {
    Column col{make_descriptor(n, ValueType::float64, false), std::vector<double>(rows), {}};
    for (double& v : col.as<double>()) v = u(rng);
    t.columns.push_back(std::move(col));
  }
  return t;
}

void BM_WriteMcLike(benchmark::State& state) {
  const std::size_t total = std::stoull(env("MOUNTSCREEN_BENCH_ROWS", "1000000"));
  const std::size_t batch_rows = 128 * 1024;
  const Table batch = mc_like_batch(batch_rows);
  const std::string out =
      (std::filesystem::temp_directory_path() / "mountscreen-bench-write.parquet").string();
  parquet::WriterOptions o;
  exec::Executor o_executor(static_cast<int>(state.range(0)));
  o.executor = &o_executor;
  std::uintmax_t bytes = 0;
  for (auto _ : state) {
    parquet::ParquetWriter w(out, batch.schema(), o);
    std::size_t left = total;
    while (left > 0) {
      if (left >= batch_rows) {
        w.write(batch);
        left -= batch_rows;
      } else {
        Table part = batch;
        part.num_rows = left;
        for (Column& c : part.columns) {
          std::visit(
              [&](auto& v) {
                if constexpr (!std::is_same_v<std::decay_t<decltype(v)>, StringVector>)
                  v.resize(left);
              },
              c.values);
        }
        w.write(part);
        left = 0;
      }
    }
    w.close();
    bytes = std::filesystem::file_size(out);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * total));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * total * 219 * 8));
  state.counters["file_MB"] = static_cast<double>(bytes) / 1e6;
  std::filesystem::remove(out);
}
BENCHMARK(BM_WriteMcLike)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
