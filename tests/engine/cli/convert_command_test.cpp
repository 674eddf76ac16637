#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/io/parquet/reader.hpp"
#include "engine/io/summary.hpp"
#include "tests/engine/io/io_test_support.hpp"
#include "tests/support/run.hpp"

namespace mountscreen::cli {
namespace {

using io::test::fixture;

nlohmann::json summary_without_layout(const std::string& path) {
  auto j =
      nlohmann::json::parse(io::to_json(io::summarize(io::parquet::ParquetReader::open(path))));
  j.erase("layout");
  j.erase("created_by");
  j.erase("format_version");
  return j;
}

TEST(Convert, ParquetKeepsEveryValueAndRowGroup) {
  // Our reader is checked against DuckDB on the fixtures; here the converted file
  // must summarise like the original (the interop tests ask DuckDB itself).
  fixtures::TempDir dir("io");
  for (const char* name :
       {"flat_rowgroups", "special_values", "hyparquet_v2_multipage", "nulls", "zero_rows"}) {
    for (const char* codec : {"zstd", "snappy", "none"}) {
      const std::string out = dir.file(std::string(name) + "." + codec + ".parquet");
      const auto r = fixtures::run_screen(
          {"convert", fixture(std::string(name) + ".parquet"), out, "--compression", codec});
      ASSERT_EQ(r.exit_code, 0) << r.err;
      std::vector<std::string> diffs;
      auto want = io::test::expected_summary(name);
      want.erase("layout");
      want.erase("created_by");
      want.erase("format_version");
      io::test::diff_json(summary_without_layout(out), want, "", diffs);
      EXPECT_TRUE(diffs.empty()) << name << " " << codec << ": " << ::testing::PrintToString(diffs);
    }
  }
}

TEST(Convert, RowGroupSizeAndCodecOptions) {
  fixtures::TempDir dir("io");
  const std::string out = dir.file("o.parquet");
  const auto r = fixtures::run_screen({"convert", fixture("flat_rowgroups.parquet"), out,
                                   "--row-group-size", "3000", "--compression", "snappy"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto reader = io::parquet::ParquetReader::open(out);
  EXPECT_EQ(reader.num_row_groups(), 4u);  // 10000 rows in groups of 3000
  EXPECT_EQ(reader.row_group_rows(3), 1000);
  EXPECT_EQ(reader.chunk(0, 0).codec, "SNAPPY");
  EXPECT_EQ(fixtures::run_screen({"convert", fixture("one_row.parquet"), out, "--compression", "lzma"})
                .exit_code,
            2);
}

TEST(Convert, CsvToParquet) {
  fixtures::TempDir dir("io");
  io::test::write_file(dir.file("in.csv"),
                       "setup,VDV,EA_CG_z\nA,1.5,700\nB,,720\n\"C, new\",NaN,-1\n");
  const auto r = fixtures::run_screen({"convert", dir.file("in.csv"), dir.file("out.parquet")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto reader = io::parquet::ParquetReader::open(dir.file("out.parquet"));
  const io::Table t = reader.read_row_group(0);
  EXPECT_EQ(t.columns[0].strings()[2], "C, new");
  EXPECT_EQ(t.columns[1].null_count(), 2u);
  EXPECT_EQ(t.columns[2].as<std::int64_t>(), (std::vector<std::int64_t>{700, 720, -1}));
}

TEST(Convert, BadInputWritesNothing) {
  fixtures::TempDir dir("io");
  io::test::write_file(dir.file("bad.csv"), "a,b\n1\n");
  const auto r = fixtures::run_screen({"convert", dir.file("bad.csv"), dir.file("out.parquet")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.csv:2:1: error[csv-field-count]"), std::string::npos) << r.err;
  io::test::write_file(dir.file("bad.parquet"), "PAR1 not really PAR1");
  EXPECT_EQ(
      fixtures::run_screen({"convert", dir.file("bad.parquet"), dir.file("out.parquet")}).exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.file("out.parquet")));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 2u);  // the two inputs, no temporary left over
}

TEST(Convert, CsvOutFollowsTheExtension) {
  // Parquet in, CSV out, some columns in the order asked; read back with the CSV reader
  // (DuckDB reads the same files in tests/interop) and compared with the Parquet reader.
  fixtures::TempDir dir("io");
  const std::string in = fixture("nulls.parquet"), out = dir.file("out.CSV");
  const auto reader = io::parquet::ParquetReader::open(in);
  ASSERT_GE(reader.schema().size(), 2u);
  const std::string a = reader.schema()[1].name, b = reader.schema()[0].name;
  const auto r = fixtures::run_screen({"convert", in, out, "--columns", a + "," + b});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("wrote " + std::to_string(reader.num_rows()) + " rows × 2 columns"), std::string::npos) << r.err;
  const std::string text = io::test::read_file(out);
  EXPECT_EQ(text.substr(0, text.find("\r\n")), a + "," + b);
  EXPECT_NE(text.substr(0, 4), "PAR1");
  std::size_t nulls = 0, rows = 0;
  for (std::size_t g = 0; g < reader.num_row_groups(); ++g) {
    const io::Table t = reader.read_row_group(g);
    rows += t.num_rows;
    nulls += t.find(a)->null_count();
  }
  // One line per row plus the header; each NULL of column a is an empty first field.
  EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')), rows + 1);
  std::size_t empty_first = 0;
  for (std::size_t at = text.find("\r\n"); at != std::string::npos; at = text.find("\r\n", at + 2)) {
    empty_first += at + 2 < text.size() && text[at + 2] == ',';
  }
  EXPECT_EQ(empty_first, nulls);
  EXPECT_GT(nulls, 0u);
}

TEST(Convert, CsvRoundTripKeepsEveryDouble) {
  // CSV -> CSV: every number written back in the shortest form that reads back the same.
  fixtures::TempDir dir("io");
  io::test::write_file(dir.file("in.csv"), "x,name\n0.1,a\n1e-300,\"b, c\"\n-0.30000000000000004,\n");
  const auto r = fixtures::run_screen({"convert", dir.file("in.csv"), dir.file("out.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::test::read_file(dir.file("out.csv")),
            "x,name\r\n0.1,a\r\n1e-300,\"b, c\"\r\n-0.30000000000000004,\r\n");
}

TEST(Convert, UnknownExtensionsAndColumnsAreBadInput) {
  fixtures::TempDir dir("io");
  for (const char* name : {"out.txt", "out", "out.parquet.bak"}) {
    const auto r = fixtures::run_screen({"convert", fixture("nulls.parquet"), dir.file(name)});
    EXPECT_EQ(r.exit_code, 2) << name;
    EXPECT_NE(r.err.find("error[unknown-output-format]"), std::string::npos) << r.err;
  }
  const auto r = fixtures::run_screen(
      {"convert", fixture("flat_rowgroups.parquet"), dir.file("o.csv"), "--columns", "nope"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error[convert-unknown-column]: --columns: no column 'nope'"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace mountscreen::cli
