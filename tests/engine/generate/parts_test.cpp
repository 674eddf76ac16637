#include "engine/generate/parts.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "engine/diag/diagnostic.hpp"
#include "engine/io/manifest.hpp"
#include "engine/io/parquet/reader.hpp"
#include "engine/model/setup_file.hpp"
#include "tests/support/files.hpp"

namespace mountscreen::generate {
namespace {

namespace fs = std::filesystem;
using io::parquet::ParquetReader;

mountscreen::Setup nominal(std::uint64_t n) {
  mountscreen::Setup s = parse_setup(
      fixtures::read_file(std::string(MOUNTSCREEN_SOURCE_DIR) + "/datasets/nominal.toml"),
      "nominal.toml");
  s.sampling.n = n;
  return s;
}

// Every value of every row, in order, as text (doubles to the bit: %a).
std::vector<std::string> rows_of(const std::string& path) {
  const ParquetReader r = ParquetReader::open(path);
  std::vector<std::string> rows;
  for (std::size_t g = 0; g < r.num_row_groups(); ++g) {
    const io::Table t = r.read_row_group(g);
    for (std::size_t i = 0; i < t.num_rows; ++i) {
      std::string row;
      for (const io::Column& c : t.columns) {
        std::visit(
            [&](const auto& v) {
              using V = std::decay_t<decltype(v)>;
              if constexpr (std::is_same_v<V, io::StringVector>) {
                row += std::string(v[i]) + "|";
              } else if constexpr (std::is_same_v<typename V::value_type, double>) {
                char buf[40];
                std::snprintf(buf, sizeof buf, "%a|", v[i]);
                row += buf;
              } else {
                row += std::to_string(v[i]) + "|";
              }
            },
            c.values);
      }
      rows.push_back(std::move(row));
    }
  }
  return rows;
}

TEST(GenerateParts, UnionOfThePartsIsTheOneFileRowForRow) {
  const mountscreen::Setup s = nominal(1000);
  const fixtures::TempDir tmp("parts");
  Options o;
  o.row_group_rows = 150;
  (void)generate(s, s.sampling, tmp.file("one.parquet"), o);
  dist::LocalReducer reducer;
  PartsOptions p;
  p.parts = 3;
  const PartsSummary sum = generate_parts(s, s.sampling, tmp.file("parts"), o, p, reducer);
  EXPECT_EQ(sum.parts, 3u);
  EXPECT_EQ(sum.local_parts, 3u);
  EXPECT_EQ(sum.total.rows, 1000u);
  EXPECT_EQ(rows_of(tmp.file("parts")), rows_of(tmp.file("one.parquet")));

  const std::optional<io::Manifest> m = io::read_manifest(tmp.file("parts"));
  ASSERT_TRUE(m.has_value());
  ASSERT_EQ(m->parts.size(), 3u);
  // 1000 rows in 3 parts: 334, 333, 333 (dist::part_range).
  EXPECT_EQ(m->parts[0].end, 334u);
  EXPECT_EQ(m->parts[1].end, 667u);
  for (const io::ManifestPart& part : m->parts) {
    const auto [crc, bytes] = io::file_crc32(tmp.file("parts/" + part.file));
    EXPECT_EQ(part.crc32, crc);
    EXPECT_EQ(part.bytes, bytes);
    EXPECT_EQ(ParquetReader::open(tmp.file("parts/" + part.file)).num_rows(),
              static_cast<std::int64_t>(part.end - part.begin));
  }
}

TEST(GenerateParts, AFewerPartRewriteRemovesTheOldPartsAndARowSliceIsPartitioned) {
  const mountscreen::Setup s = nominal(400);
  const fixtures::TempDir tmp("parts");
  dist::LocalReducer reducer;
  Options o;
  PartsOptions p;
  p.parts = 4;
  (void)generate_parts(s, s.sampling, tmp.file("d"), o, p, reducer);
  EXPECT_TRUE(fs::exists(tmp.file("d/part-00003.parquet")));
  p.parts = 2;
  o.begin = 100;
  o.end = 300;
  (void)generate_parts(s, s.sampling, tmp.file("d"), o, p, reducer);
  EXPECT_FALSE(fs::exists(tmp.file("d/part-00002.parquet")));
  EXPECT_FALSE(fs::exists(tmp.file("d/part-00003.parquet")));
  const ParquetReader r = ParquetReader::open(tmp.file("d"));
  EXPECT_EQ(r.num_rows(), 200);
  const io::Table first = r.read_row_group(0);
  EXPECT_EQ(first.columns[0].as<std::int64_t>().front(), 100);
}

// `rows` nominal setups written by one rank as 3 parts into tmp/d.
struct ThreeParts {
  explicit ThreeParts(std::uint64_t rows) : setup(nominal(rows)) { parts.parts = 3; }
  PartsSummary run(const Options& o = {}) {
    return generate_parts(setup, setup.sampling, tmp.file("d"), o, parts, reducer);
  }
  [[nodiscard]] bool has_manifest() const { return fs::exists(tmp.file("d/manifest.json")); }

  mountscreen::Setup setup;
  fixtures::TempDir tmp{"parts"};
  dist::LocalReducer reducer;
  PartsOptions parts;
};

TEST(GenerateParts, AFailedRunLeavesNoManifest) {
  ThreeParts t(300);
  (void)t.run();
  ASSERT_TRUE(t.has_manifest());
  // A directory where part 1 goes: its rename fails (as root too, unlike permissions).
  fs::remove(t.tmp.file("d/part-00001.parquet"));
  fs::create_directory(t.tmp.file("d/part-00001.parquet"));
  EXPECT_THROW((void)t.run(), RunError);
  EXPECT_FALSE(t.has_manifest());
}

// The caller's stop (the executor's request, as the Python module's Ctrl-C makes it)
// ends the run as Cancelled, not as the failure of a peer, and leaves no manifest.
TEST(GenerateParts, TheExecutorsStopIsCancelledNotAPeersFailure) {
  ThreeParts t(20000);
  exec::Executor executor(2);
  Options o;
  o.executor = &executor;
  o.progress = [&](std::uint64_t done, std::uint64_t) {
    if (done >= 4096) executor.request_stop();
  };
  EXPECT_THROW((void)t.run(o), Cancelled);
  EXPECT_FALSE(t.has_manifest());
}

TEST(GenerateParts, MorePartsThanRowsIsBadInput) {
  const mountscreen::Setup s = nominal(3);
  const fixtures::TempDir tmp("parts");
  dist::LocalReducer reducer;
  PartsOptions p;
  p.parts = 4;
  try {
    (void)generate_parts(s, s.sampling, tmp.file("d"), Options{}, p, reducer);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostics().items().front().code, "generate-bad-parts");
  }
}

}  // namespace
}  // namespace mountscreen::generate
