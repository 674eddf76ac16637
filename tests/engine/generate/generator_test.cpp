#include "engine/exec/executor.hpp"
#include "engine/generate/generator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "engine/io/parquet/reader.hpp"
#include "engine/model/setup_file.hpp"
#include "engine/sampling/design.hpp"
#include "tests/support/files.hpp"
#include "tests/support/setups.hpp"

namespace mountscreen::generate {
namespace {

namespace fs = std::filesystem;
using io::parquet::ParquetReader;

mountscreen::Setup nominal_with_sampling(std::uint64_t n) {
  mountscreen::Setup s = parse_setup(fixtures::read_file(std::string(MOUNTSCREEN_SOURCE_DIR) + "/datasets/nominal.toml"),
                                     "nominal.toml");
  s.sampling.n = n;
  return s;
}

// Every row of a file as one table (all row groups appended).
io::Table read_all(const std::string& path) {
  const ParquetReader r = ParquetReader::open(path);
  io::Table all;
  for (std::size_t g = 0; g < r.num_row_groups(); ++g) {
    io::Table t = r.read_row_group(g);
    if (all.columns.empty()) {
      all = std::move(t);
    } else {
      for (std::size_t c = 0; c < t.columns.size(); ++c) io::append_rows(all.columns[c], t.columns[c]);
      all.num_rows += t.num_rows;
    }
  }
  return all;
}

TEST(Generate, ByteIdenticalForAnyThreadCount) {
  const mountscreen::Setup s = nominal_with_sampling(3000);
  const fixtures::TempDir tmp("generate");
  for (const std::size_t chunk : {std::size_t{4096}, std::size_t{333}}) {
    Options a;
    exec::Executor a_executor(1);
    a.executor = &a_executor;
    a.row_group_rows = 1000;
    a.chunk_rows = chunk;  // 333: four chunks of 250 rows per row group
    Options b = a;
    exec::Executor b_executor(2);
    b.executor = &b_executor;
    Options c = a;
    exec::Executor c_executor(3);
    c.executor = &c_executor;
    generate(s, s.sampling, tmp.file("a.parquet"), a);
    generate(s, s.sampling, tmp.file("b.parquet"), b);
    generate(s, s.sampling, tmp.file("c.parquet"), c);
    const std::string fa = fixtures::read_file(tmp.file("a.parquet"));
    EXPECT_EQ(fa, fixtures::read_file(tmp.file("b.parquet"))) << chunk;
    EXPECT_EQ(fa, fixtures::read_file(tmp.file("c.parquet"))) << chunk;
    const ParquetReader r = ParquetReader::open(tmp.file("a.parquet"));
    ASSERT_EQ(r.num_row_groups(), 3u);
    for (std::size_t g = 0; g < 3; ++g) EXPECT_EQ(r.row_group_rows(g), 1000);
  }
}

TEST(Generate, ChunkingMovesPageBoundariesNotRows) {
  const mountscreen::Setup s = nominal_with_sampling(2500);
  const fixtures::TempDir tmp("generate");
  Options a;
  a.row_group_rows = 1000;
  Options b = a;
  b.chunk_rows = 300;  // 4 chunks of 250 per group; the last group 500 = 2 chunks
  generate(s, s.sampling, tmp.file("a.parquet"), a);
  generate(s, s.sampling, tmp.file("b.parquet"), b);
  const io::Table ta = read_all(tmp.file("a.parquet"));
  const io::Table tb = read_all(tmp.file("b.parquet"));
  ASSERT_EQ(ta.num_rows, 2500u);
  ASSERT_EQ(tb.num_rows, 2500u);
  for (std::size_t c = 0; c < ta.columns.size(); ++c) {
    EXPECT_TRUE(ta.columns[c].values == tb.columns[c].values) << ta.columns[c].descriptor.name;
  }
  const ParquetReader r = ParquetReader::open(tmp.file("b.parquet"));
  EXPECT_EQ(r.row_group_rows(2), 500);
  // Row-group statistics do not depend on the chunking either.
  const ParquetReader q = ParquetReader::open(tmp.file("a.parquet"));
  for (std::size_t g = 0; g < r.num_row_groups(); ++g) {
    for (std::size_t k = 0; k < r.schema().size(); ++k) {
      EXPECT_EQ(r.chunk(g, k).statistics.min, q.chunk(g, k).statistics.min);
      EXPECT_EQ(r.chunk(g, k).statistics.max, q.chunk(g, k).statistics.max);
    }
  }
}

TEST(Generate, PiecesHoldTheSameRowsAsOneRun) {
  const mountscreen::Setup s = nominal_with_sampling(1000);
  const fixtures::TempDir tmp("generate");
  Options whole, first, second;
  first.end = 370;
  second.begin = 370;
  generate(s, s.sampling, tmp.file("whole.parquet"), whole);
  generate(s, s.sampling, tmp.file("first.parquet"), first);
  generate(s, s.sampling, tmp.file("second.parquet"), second);
  const io::Table w = read_all(tmp.file("whole.parquet"));
  io::Table p = read_all(tmp.file("first.parquet"));
  const io::Table q = read_all(tmp.file("second.parquet"));
  ASSERT_EQ(p.columns.size(), w.columns.size());
  for (std::size_t c = 0; c < p.columns.size(); ++c) io::append_rows(p.columns[c], q.columns[c]);
  for (std::size_t c = 0; c < w.columns.size(); ++c) {
    EXPECT_TRUE(w.columns[c].values == p.columns[c].values) << w.columns[c].descriptor.name;
  }
}

TEST(Generate, EachRowIsTheAnalysisOfItsParameters) {
  const mountscreen::Setup s = nominal_with_sampling(200);
  const fixtures::TempDir tmp("generate");
  generate(s, s.sampling, tmp.file("d.parquet"), Options{});
  const io::Table t = read_all(tmp.file("d.parquet"));
  ASSERT_EQ(t.num_rows, 200u);
  const auto& cols = quantity::columns();
  for (std::size_t r = 0; r < t.num_rows; r += 17) {
    // Rebuild the setup from the row's parameter columns alone.
    mountscreen::Setup row = s;
    for (auto& m : row.mounts) {
      for (int a = 0; a < 3; ++a) {
        const char axis = "xyz"[a];
        m.stiffness_n_per_mm[a] = t.find(m.name + "_k" + axis)->as<double>()[r];
        m.damping_ns_per_mm[a] = t.find(m.name + "_c" + axis)->as<double>()[r];
      }
    }
    const Analysis want = analyze(Model(row));
    EXPECT_EQ(t.find("id")->as<std::int64_t>()[r], static_cast<std::int64_t>(r));
    EXPECT_EQ(t.find("status")->strings()[r], "ok");
    for (int q = 0; q < quantity::kCount; ++q) {
      // Both paths scale N/mm to N/m the same way: the values are bit-identical.
      EXPECT_EQ(t.find(cols[q].name)->as<double>()[r], want.values[q]) << cols[q].name;
    }
  }
}

TEST(Generate, SchemaUnitsAndProvenanceInMetadata) {
  const mountscreen::Setup s = nominal_with_sampling(10);
  const fixtures::TempDir tmp("generate");
  Options o;
  o.program_version = "9.9.9";
  generate(s, s.sampling, tmp.file("m.parquet"), o);
  const ParquetReader r = ParquetReader::open(tmp.file("m.parquet"));
  ASSERT_EQ(r.schema().size(), 1u + 18u + quantity::kCount + 1u);
  EXPECT_EQ(r.schema()[0].name, "id");
  EXPECT_EQ(r.schema()[0].value_type, io::ValueType::int64);
  EXPECT_EQ(r.schema()[1].name, "engine_kx");
  EXPECT_EQ(r.schema().back().name, "status");
  EXPECT_EQ(r.schema().back().value_type, io::ValueType::string);
  std::map<std::string, std::string> kv;
  for (const auto& e : r.key_value_metadata()) kv[e.key] = e.value.value_or("");
  EXPECT_EQ(kv["mountscreen.version"], "9.9.9");
  EXPECT_EQ(kv["mountscreen.method"], "mc");
  EXPECT_EQ(kv["mountscreen.seed"], "1");
  EXPECT_EQ(kv["mountscreen.n"], "10");
  EXPECT_EQ(kv["mountscreen.setup"], s.source_text);
  const auto units = nlohmann::json::parse(kv["mountscreen.units"]);
  EXPECT_EQ(units["engine_kx"], "N/mm");
  EXPECT_EQ(units["rear_cz"], "N*s/mm");
  EXPECT_EQ(units["Gamma_RY_TX_RY"], "m/rad");
  EXPECT_EQ(units["VDV"], "N*s^(1/4)");
  EXPECT_EQ(units.size(), r.schema().size());
}

TEST(Generate, InvalidSetupsAreKeptWithTheirStatus) {
  // One mount on its own cannot hold the rotations: every sample is K_not_pd.
  mountscreen::Setup s = nominal_with_sampling(50);
  s.mounts.resize(1);
  const fixtures::TempDir tmp("generate");
  const Summary sum = generate(s, s.sampling, tmp.file("bad.parquet"), Options{});
  EXPECT_EQ(sum.rows, 50u);
  EXPECT_EQ(sum.rows_by_status[static_cast<int>(Status::K_not_pd)], 50u);
  const io::Table t = read_all(tmp.file("bad.parquet"));
  ASSERT_EQ(t.num_rows, 50u);
  for (std::size_t r = 0; r < t.num_rows; ++r) {
    EXPECT_EQ(t.find("status")->strings()[r], "K_not_pd");
    EXPECT_TRUE(std::isnan(t.find("VDV")->as<double>()[r]));
    EXPECT_FALSE(std::isnan(t.find("engine_kx")->as<double>()[r]));
  }
}

TEST(Generate, StatisticsLeaveOutNanChunks) {
  mountscreen::Setup s = nominal_with_sampling(300);
  s.mounts.resize(1);  // every row K_not_pd: its quantities are NaN
  const fixtures::TempDir tmp("generate");
  Options o;
  o.row_group_rows = 128;
  o.chunk_rows = 50;
  generate(s, s.sampling, tmp.file("nan.parquet"), o);
  const ParquetReader r = ParquetReader::open(tmp.file("nan.parquet"));
  const std::size_t vdv = *r.column_index("VDV"), kx = *r.column_index("engine_kx");
  std::map<std::string, std::string> kv;
  for (const auto& e : r.key_value_metadata()) kv[e.key] = e.value.value_or("");
  EXPECT_EQ(kv["mountscreen.float_statistics"], "nan-free");
  ASSERT_EQ(r.num_row_groups(), 3u);
  for (std::size_t g = 0; g < r.num_row_groups(); ++g) {
    EXPECT_TRUE(std::holds_alternative<std::monostate>(r.chunk(g, vdv).statistics.min));
    EXPECT_EQ(r.chunk(g, vdv).statistics.null_count, 0);
    // A NaN-free chunk: min/max are the extremes of the values read back.
    const io::Table t = r.read_row_group(g);
    const auto& v = t.find("engine_kx")->as<double>();
    EXPECT_EQ(std::get<double>(r.chunk(g, kx).statistics.min), *std::min_element(v.begin(), v.end()));
    EXPECT_EQ(std::get<double>(r.chunk(g, kx).statistics.max), *std::max_element(v.begin(), v.end()));
  }
}

TEST(Generate, CancellingLeavesNoFile) {
  const mountscreen::Setup s = nominal_with_sampling(5000);
  const fixtures::TempDir tmp("generate");
  std::atomic<bool> cancel{false};
  Options o;
  o.chunk_rows = 100;
  o.cancel = &cancel;
  o.progress = [&](std::uint64_t done, std::uint64_t) { cancel = done >= 300; };
  EXPECT_THROW(generate(s, s.sampling, tmp.file("x.parquet"), o), Cancelled);
  EXPECT_TRUE(fs::is_empty(tmp.path())) << "a partial or temporary file was left";
}

TEST(Generate, BadRowRangeIsAnInputError) {
  const mountscreen::Setup s = nominal_with_sampling(100);
  const fixtures::TempDir tmp("generate");
  Options o;
  o.begin = 50;
  o.end = 200;
  EXPECT_THROW(generate(s, s.sampling, tmp.file("x.parquet"), o), InputError);
  EXPECT_TRUE(fs::is_empty(tmp.path()));
}

}  // namespace
}  // namespace mountscreen::generate
