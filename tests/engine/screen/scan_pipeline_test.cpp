// The scan pipeline through its interface, against a straightforward serial reference:
// every row read with Dataset::read, judged by the scalar reference evaluator
// (expr/reference.hpp), counted one by one.
#include "engine/screen/scan_pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "engine/diag/diagnostic.hpp"
#include "engine/exec/executor.hpp"
#include "engine/expr/reference.hpp"
#include "engine/io/parquet/metadata.hpp"
#include "engine/io/parquet/thrift.hpp"
#include "engine/io/parquet/writer.hpp"
#include "engine/screen/metrics.hpp"
#include "engine/screen/screening.hpp"
#include "tests/support/files.hpp"

namespace mountscreen::screen {
namespace {

using fixtures::write_text;

constexpr int kRows = 5000;

// x rises with the row (x = 50 * row / kRows + noise below 0.01), so row groups bound it
// tightly; y, z uniform in [0, 1) with NaNs in y every 97th row; VDV log-normal with NaNs
// every 89th row from row 2500 on. Written by our writer, which states that float chunks
// with min/max hold no NaN.
std::string write_rows(const std::string& dir, std::size_t group_rows) {
  std::vector<io::ColumnDescriptor> schema = {
      io::make_descriptor("id", io::ValueType::int64, false),
      io::make_descriptor("x", io::ValueType::float64, false),
      io::make_descriptor("y", io::ValueType::float64, false),
      io::make_descriptor("z", io::ValueType::float64, false),
      io::make_descriptor("VDV", io::ValueType::float64, false)};
  io::parquet::WriterOptions wo;
  wo.row_group_rows = group_rows;
  const std::string path = dir + "/rows-" + std::to_string(group_rows) + ".parquet";
  io::parquet::ParquetWriter w(path, schema, wo);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.8, 0.5);
  io::Table t;
  t.num_rows = kRows;
  for (const auto& d : schema) {
    io::Column c;
    c.descriptor = d;
    c.values = io::make_values(d.value_type);
    t.columns.push_back(std::move(c));
  }
  for (int i = 0; i < kRows; ++i) {
    t.columns[0].as<std::int64_t>().push_back(100000 + 3 * i);
    t.columns[1].as<double>().push_back(50.0 * i / kRows + 0.01 * u(rng));
    t.columns[2].as<double>().push_back(i % 97 == 0 ? std::nan("") : u(rng));
    t.columns[3].as<double>().push_back(u(rng));
    t.columns[4].as<double>().push_back(i >= 2500 && i % 89 == 0 ? std::nan("") : std::exp(g(rng)));
  }
  w.write(t);
  w.close();
  return path;
}

// What the pipeline must give, row by row from the reference evaluator.
struct Reference {
  std::vector<double> metric;  // NaN where invalid
  std::vector<std::uint8_t> flags;
  std::vector<std::int64_t> fails, alone, ids;
  std::vector<std::int32_t> first_failing;
};

Reference reference(const expr::RuleSet& rs, const io::Dataset& data) {
  Reference ref;
  const std::size_t nq = rs.requirements.size();
  ref.fails.assign(nq, 0);
  ref.alone.assign(nq, 0);
  for (std::size_t b = 0; b < data.num_batches(); ++b) {
    std::vector<std::string> names = rs.columns;
    names.push_back("id");
    const io::DoubleBatch batch = data.read(b, names);
    for (std::size_t i = 0; i < batch.rows; ++i) {
      std::vector<double> row;
      bool valid = true;
      for (std::size_t c = 0; c < rs.columns.size(); ++c) {
        row.push_back(batch.values[c][i]);
        valid &= !std::isnan(row.back());
      }
      std::vector<std::size_t> failed;
      for (std::size_t q = 0; q < nq; ++q) {
        valid &= !expr::has_nan_comparison(rs.requirements[q].condition, row);
        if (expr::evaluate(rs.requirements[q].condition, row) == 0.0) failed.push_back(q);
      }
      const bool included = valid && failed.empty();
      ref.flags.push_back(
          static_cast<std::uint8_t>((valid ? kValid : 0) | (included ? kIncluded : 0)));
      ref.metric.push_back(valid ? row[static_cast<std::size_t>(rs.metric_slot)] : std::nan(""));
      ref.first_failing.push_back(valid && !failed.empty() ? static_cast<std::int32_t>(failed[0])
                                                           : -1);
      ref.ids.push_back(static_cast<std::int64_t>(batch.values[rs.columns.size()][i]));
      if (!valid) continue;
      for (const std::size_t q : failed) {
        ++ref.fails[q];
        if (failed.size() == 1) ++ref.alone[q];
      }
    }
  }
  return ref;
}

bool same_metric(const RowVector<double>& got, const std::vector<double>& want) {
  return got.size() == want.size() &&
         std::memcmp(got.data(), want.data(), want.size() * sizeof(double)) == 0;
}

// The (value, cell) pairs of the reference's valid rows in the bins [lo, hi] reaches in
// `scale` (every bin holding a value in it, whole), sorted.
std::vector<std::pair<double, std::uint32_t>> reference_rows_in(const Reference& want,
                                                                const BinScale& scale, double lo,
                                                                double hi) {
  std::vector<std::pair<double, std::uint32_t>> rows;
  for (std::size_t i = 0; i < want.flags.size(); ++i) {
    if ((want.flags[i] & kValid) == 0) continue;
    const std::size_t b = scale.bin(want.metric[i]);
    if (b < scale.bin(lo) || b > scale.bin(hi)) continue;
    rows.emplace_back(want.metric[i],
                      static_cast<std::uint32_t>(2 * b + ((want.flags[i] & kIncluded) >> 1)));
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

// The (value, cell) pairs a scan gathered, sorted.
std::vector<std::pair<double, std::uint32_t>> gathered_rows(const GatheredBins& gathered) {
  std::vector<std::pair<double, std::uint32_t>> rows;
  for (const GatheredRows& part : gathered.parts) {
    EXPECT_EQ(part.values.size(), part.cells.size());
    for (std::size_t i = 0; i < part.values.size(); ++i)
      rows.emplace_back(part.values[i], part.cells[i]);
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

struct Fixture {
  std::filesystem::path dir;
  std::vector<std::string> files;  // one per row-group layout
  std::string by_vdv, by_z;        // rule files
};

const Fixture& fixture() {
  static const fixtures::TempDir tmp("scan-pipeline");  // removed at exit
  static const Fixture f = [] {
    Fixture x;
    x.dir = tmp.path();
    // One row group, even groups, an uneven last group, and groups smaller than a
    // program batch.
    for (const std::size_t rows : {5000, 1000, 777, 64}) x.files.push_back(write_rows(x.dir, rows));
    x.by_vdv = write_text(x.dir.string(), "v.req", "require a: x <= 35\nrequire b: y < 0.7\n");
    x.by_z =
        write_text(x.dir.string(), "z.req",
                   "metric z\nrequire lo: x >= 20 or y > 0.9\nrequire s: sqrt(z - 0.1) < 0.8\n");
    return x;
  }();
  return f;
}

// The scan's options without kept rows (the gather chooser still to set).
EvaluateOptions without_kept_rows(exec::Executor& executor) {
  EvaluateOptions o;
  o.executor = &executor;
  o.metric_bins = true;
  o.keep_rows = false;
  return o;
}

TEST(ScanPipeline, KeptRowsEqualTheSerialReferenceForEveryLayoutAndThreadCount) {
  for (const std::string& file : fixture().files) {
    const io::Dataset data = io::Dataset::open(file);
    const expr::RuleSet by_vdv = load_rules(fixture().by_vdv, data);
    const expr::RuleSet by_z = load_rules(fixture().by_z, data);
    const Reference want_vdv = reference(by_vdv, data), want_z = reference(by_z, data);
    for (const int threads : {1, 2, 3, 8}) {
      exec::Executor executor(threads);
      EvaluateOptions o;
      o.executor = &executor;
      o.metric_bins = true;
      o.per_row_detail = true;
      const auto got = ScanPipeline({&by_vdv, &by_z}, data, o).run();
      ASSERT_EQ(got.size(), 2U);
      const std::string where = file + ", " + std::to_string(threads) + " threads";
      for (std::size_t r = 0; r < 2; ++r) {
        const Reference& want = r == 0 ? want_vdv : want_z;
        EXPECT_EQ(got[r].n_rows, static_cast<std::size_t>(kRows)) << where;
        EXPECT_TRUE(std::equal(got[r].flags.begin(), got[r].flags.end(), want.flags.begin(),
                               want.flags.end()))
            << where << ", rule set " << r;
        EXPECT_TRUE(same_metric(got[r].metric, want.metric)) << where << ", rule set " << r;
        EXPECT_EQ(got[r].fails, want.fails) << where;
        EXPECT_EQ(got[r].alone, want.alone) << where;
        EXPECT_EQ(got[r].ids, want.ids) << where;
        EXPECT_EQ(got[r].first_failing, want.first_failing) << where;
        // The bins: the reference rows counted in the scan's scale.
        MetricBinCounter counter(got[r].bins.scale);
        counter.add(want.metric.data(), want.flags.data(), want.flags.size());
        MetricBins bins;
        counter.flush_into(bins);
        EXPECT_EQ(got[r].bins.included, bins.included) << where;
        EXPECT_EQ(got[r].bins.excluded, bins.excluded) << where;
      }
    }
  }
}

// The executor's stop request (the Python module's Ctrl-C): requested from the chooser,
// which runs after the first batch and before any later one is evaluated, the scan
// ends with exec::Cancelled instead of reading the rest; requested before, it reads
// nothing.
TEST(ScanPipeline, TheExecutorsStopRequestEndsTheScanWithCancelled) {
  const io::Dataset data = io::Dataset::open(fixture().files[1]);  // 5 row groups
  const expr::RuleSet rules = load_rules(fixture().by_vdv, data);
  for (const int threads : {1, 2, 3}) {
    exec::Executor executor(threads);
    EvaluateOptions o = without_kept_rows(executor);
    int choices = 0;
    o.gather = [&](const std::vector<MetricBins>& bins) {
      ++choices;
      executor.request_stop();
      return std::vector<std::vector<KeyRange>>(bins.size());
    };
    ScanStats stats;
    o.stats = &stats;
    EXPECT_THROW(ScanPipeline({&rules}, data, o).run(), exec::Cancelled) << threads;
    EXPECT_EQ(choices, 1) << threads;  // no later choice: the batches after it were not evaluated
    exec::Executor stopped(threads);
    stopped.request_stop();
    o.executor = &stopped;
    o.gather = [](const std::vector<MetricBins>& bins) {
      return std::vector<std::vector<KeyRange>>(bins.size());
    };
    EXPECT_THROW(ScanPipeline({&rules}, data, o).run(), exec::Cancelled) << threads;
  }
}

TEST(ScanPipeline, WithoutKeptRowsTheGatheredRowsAreTheReferenceRowsOfTheChosenBins) {
  for (const std::string& file : fixture().files) {
    const io::Dataset data = io::Dataset::open(file);
    const expr::RuleSet by_vdv = load_rules(fixture().by_vdv, data);
    const Reference want = reference(by_vdv, data);
    for (const int threads : {1, 2, 3, 8}) {
      exec::Executor executor(threads);
      EvaluateOptions o = without_kept_rows(executor);
      int calls = 0;
      // The keys of the reference's valid metric values between 1.5 and 2.5.
      o.gather = [&](const std::vector<MetricBins>& first) {
        ++calls;
        return std::vector<std::vector<KeyRange>>(first.size(), {{order_key(1.5), order_key(2.5)}});
      };
      const auto got = ScanPipeline({&by_vdv}, data, o).run();
      const std::string where = file + ", " + std::to_string(threads) + " threads";
      // Once for the first batch, then at every narrowing: the same ranges each time.
      EXPECT_EQ(calls == 1, data.num_batches() == 1) << where;
      EXPECT_TRUE(got[0].flags.empty() && got[0].metric.empty()) << where;
      EXPECT_EQ(got[0].fails, want.fails) << where;
      EXPECT_EQ(got[0].alone, want.alone) << where;
      const BinScale& scale = got[0].bins.scale;
      const auto expect = reference_rows_in(want, scale, 1.5, 2.5);
      EXPECT_EQ(gathered_rows(got[0].gathered), expect) << where;
      EXPECT_GT(expect.size(), 500U) << where;
      EXPECT_TRUE(got[0].gathered.has(scale.bin(2.0)) && !got[0].gathered.has(scale.bin(4.0)))
          << where;
    }
  }
}

TEST(ScanPipeline, LaterChoicesNarrowTheGatheredBinsAndNeverWidenThem) {
  // The chooser sees the batches [0, 1), [0, 2), [0, 4), ... (while batches are left);
  // its second choice, [1.5, 2.5], narrows the first, [1, 3]; its later ones, [0.5, 4],
  // would widen it, which a scan cannot do (the rows before were not gathered). Oracle:
  // the reference rows of the bins [1.5, 2.5] reaches, and the reference's valid rows of
  // each prefix of batches.
  for (const std::string& file : fixture().files) {
    const io::Dataset data = io::Dataset::open(file);
    const std::size_t n_batches = data.num_batches();
    if (n_batches < 3) continue;
    const expr::RuleSet by_vdv = load_rules(fixture().by_vdv, data);
    const Reference want = reference(by_vdv, data);
    std::vector<std::int64_t> expect_samples;
    for (std::size_t k = 1; k == 1 || k < n_batches; k *= 2) {
      std::size_t rows = 0;
      for (std::size_t b = 0; b < k; ++b) rows += data.batch_rows(b);
      expect_samples.push_back(std::count_if(want.flags.begin(),
                                             want.flags.begin() + static_cast<std::ptrdiff_t>(rows),
                                             [](std::uint8_t f) { return (f & kValid) != 0; }));
    }
    for (const int threads : {1, 2, 3}) {
      exec::Executor executor(threads);
      EvaluateOptions o = without_kept_rows(executor);
      std::vector<std::int64_t> samples;  // the valid rows each choice saw
      o.gather = [&](const std::vector<MetricBins>& so_far) {
        samples.push_back(binned_counts(so_far.front()).valid);
        const double lo = samples.size() == 1 ? 1.0 : samples.size() == 2 ? 1.5 : 0.5;
        const double hi = samples.size() == 1 ? 3.0 : samples.size() == 2 ? 2.5 : 4.0;
        return std::vector<std::vector<KeyRange>>(so_far.size(), {{order_key(lo), order_key(hi)}});
      };
      const auto got = ScanPipeline({&by_vdv}, data, o).run();
      const std::string where = file + ", " + std::to_string(threads) + " threads";
      EXPECT_EQ(samples, expect_samples) << where;
      EXPECT_EQ(got[0].fails, want.fails) << where;
      const BinScale& scale = got[0].bins.scale;
      const auto expect = reference_rows_in(want, scale, 1.5, 2.5);
      EXPECT_EQ(gathered_rows(got[0].gathered), expect) << where;
      EXPECT_GT(expect.size(), 500U) << where;
      for (const double v : {1.2, 2.8, 3.5, 0.7})
        EXPECT_FALSE(got[0].gathered.has(scale.bin(v))) << where << ", " << v;
      EXPECT_TRUE(got[0].gathered.has(scale.bin(1.6)) && got[0].gathered.has(scale.bin(2.4)))
          << where;
    }
  }
}

TEST(ScanPipeline, ChunksThatOnlyDecidedRequirementsReadAreNotRead) {
  // Expected from the data: per row group, `x <= 35` is decided when all its x lie on
  // one side of 35, and then x (read by nothing else in this rule set, and no NaN) is
  // left unread; y and VDV are always read (y's NaNs, VDV the metric with NaNs).
  const fixtures::TempDir tmp("scan-pipeline-stats");
  const std::filesystem::path& dir = tmp.path();
  const std::string rules =
      write_text(dir.string(), "x.req", "require a: x <= 35\nrequire b: y < 0.7\n");
  std::int64_t skipped_anywhere = 0;
  for (const std::string& file : fixture().files) {
    const io::Dataset data = io::Dataset::open(file);
    const expr::RuleSet rs = load_rules(rules, data);
    std::int64_t decided_groups = 0;
    for (std::size_t b = 0; b < data.num_batches(); ++b) {
      const io::DoubleBatch x = data.read(b, {"x"});
      const auto [lo, hi] = std::minmax_element(x.values[0].begin(), x.values[0].end());
      decided_groups += *hi <= 35.0 || *lo > 35.0;
    }
    skipped_anywhere += decided_groups;
    const Reference want = reference(rs, data);
    for (const int threads : {1, 3}) {
      exec::Executor executor(threads);
      EvaluateOptions o;
      o.executor = &executor;
      ScanStats stats;
      o.stats = &stats;
      const auto got = ScanPipeline({&rs}, data, o).run();
      const auto batches = static_cast<std::int64_t>(data.num_batches());
      EXPECT_EQ(stats.batches, batches) << file;
      EXPECT_EQ(stats.chunks_skipped, decided_groups) << file;
      EXPECT_EQ(stats.chunks_read, 3 * batches - decided_groups) << file;
      EXPECT_EQ(stats.decided, decided_groups) << file;
      EXPECT_TRUE(std::equal(got[0].flags.begin(), got[0].flags.end(), want.flags.begin(),
                             want.flags.end()))
          << file;
      EXPECT_EQ(got[0].fails, want.fails) << file;
    }
  }
  EXPECT_GT(skipped_anywhere, 0);  // the smaller row groups lie on one side of 35
}

// [first, last) bytes of column `column`'s chunk in row group `group` of a file image.
std::pair<std::int64_t, std::int64_t> chunk_bytes(const std::string& bytes, std::size_t group,
                                                  std::size_t column) {
  std::uint32_t footer_len;
  std::memcpy(&footer_len, bytes.data() + bytes.size() - 8, 4);
  const auto* footer =
      reinterpret_cast<const std::uint8_t*>(bytes.data() + bytes.size() - 8 - footer_len);
  io::parquet::CompactReader r(std::span<const std::uint8_t>(footer, footer_len), "x", 0, "footer");
  const io::parquet::FileMetaData m = io::parquet::read_file_metadata(r);
  const io::parquet::ColumnMetaData& cm = *m.row_groups[group].columns[column].meta_data;
  const std::int64_t start = cm.dictionary_page_offset.value_or(cm.data_page_offset);
  return {start, start + cm.total_compressed_size};
}

TEST(ScanPipeline, TheFirstDamagedChunkInFileOrderDecidesTheError) {
  // Two damaged chunks, x in group 1 and y in group 3 (of 5): whichever thread meets
  // which first, the error is about the earlier one.
  const fixtures::TempDir tmp("scan-pipeline-damaged");
  const std::filesystem::path& dir = tmp.path();
  std::string bytes = fixtures::read_file(fixture().files[1]);
  const auto first = chunk_bytes(bytes, 1, 1), second = chunk_bytes(bytes, 3, 2);
  for (const auto& [lo, hi] : {first, second}) {
    // Past the page header (a damaged header would be a different error): the body.
    const std::int64_t from = lo + (hi - lo) / 4;
    std::memset(bytes.data() + from, 0xAB, static_cast<std::size_t>(hi - from));
  }
  const std::string bad = write_text(dir.string(), "damaged.parquet", bytes);
  const io::Dataset data = io::Dataset::open(bad);
  const expr::RuleSet rules = load_rules(fixture().by_vdv, data);
  for (const int threads : {1, 2, 3, 8}) {
    exec::Executor executor(threads);
    EvaluateOptions o;
    o.executor = &executor;
    o.use_statistics = false;  // read every chunk
    try {
      (void)ScanPipeline({&rules}, data, o).run();
      ADD_FAILURE() << "no error with " << threads << " threads";
    } catch (const InputError& e) {
      ASSERT_FALSE(e.diagnostics().empty());
      const Diagnostic& d = e.diagnostics().items().front();
      EXPECT_EQ(d.span.file, bad);
      ASSERT_TRUE(d.span.byte_offset.has_value()) << threads << " threads";
      const auto at = static_cast<std::int64_t>(*d.span.byte_offset);
      EXPECT_TRUE(at >= first.first && at < first.second)
          << threads << " threads: byte " << at << ", not in the chunk at [" << first.first << ", "
          << first.second << ")";
      EXPECT_NE(d.message.find("'x'"), std::string::npos) << d.message;
    }
  }
}

TEST(ScanPipeline, RunsOnceAndRefusesOptionsThatCannotWork) {
  const io::Dataset data = io::Dataset::open(fixture().files[0]);
  const expr::RuleSet rules = load_rules(fixture().by_vdv, data);
  ScanPipeline once({&rules}, data, {});
  EXPECT_EQ(once.run().size(), 1U);
  EXPECT_THROW((void)once.run(), std::logic_error);
  EvaluateOptions no_chooser;
  no_chooser.metric_bins = true;
  no_chooser.keep_rows = false;
  EXPECT_THROW((void)ScanPipeline({&rules}, data, no_chooser), std::logic_error);
}

}  // namespace
}  // namespace mountscreen::screen
