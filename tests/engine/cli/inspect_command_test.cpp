#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "tests/engine/io/io_test_support.hpp"
#include "tests/support/run.hpp"

namespace mountscreen::cli {
namespace {

using io::test::fixture;

TEST(Inspect, JsonIsTheFixtureSummary) {
  for (const char* name : {"special_values", "hyparquet_v2_multipage", "nulls", "zero_rows"}) {
    const auto r = fixtures::run_screen({"inspect", "--json", fixture(std::string(name) + ".parquet")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::string> diffs;
    io::test::diff_json(nlohmann::json::parse(r.out), io::test::expected_summary(name), "", diffs);
    EXPECT_TRUE(diffs.empty()) << name << ": " << ::testing::PrintToString(diffs);
  }
}

TEST(Inspect, TextShowsSchemaLayoutAndMetadata) {
  const auto r = fixtures::run_screen({"inspect", fixture("flat_zstd.parquet")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* want :
       {"rows:        5000", "c_varchar", "VARCHAR", "ZSTD", "PLAIN_DICTIONARY", "nullable"}) {
    EXPECT_NE(r.out.find(want), std::string::npos) << want << "\n" << r.out;
  }
}

TEST(Inspect, CsvInput) {
  fixtures::TempDir dir("io");
  io::test::write_file(dir.file("a.csv"), "x;y\n1;a\n2;\n");
  const auto r = fixtures::run_screen({"inspect", "--json", dir.file("a.csv")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["num_rows"], 2);
  EXPECT_EQ(j["schema"][0]["type"], "INT64");
  EXPECT_EQ(j["columns"][1]["null_count"], 1);
}

TEST(Inspect, BadInputExitsTwoWithADiagnostic) {
  fixtures::TempDir dir("io");
  std::string bytes = io::test::read_file(fixture("one_row.parquet"));
  const std::uint32_t huge = 0x7fffffff;
  std::memcpy(bytes.data() + bytes.size() - 8, &huge, 4);
  io::test::write_file(dir.file("footer.parquet"), bytes);
  io::test::write_file(dir.file("short.parquet"), bytes.substr(0, bytes.size() / 2));
  std::string magic = bytes;
  magic[3] = '0';
  io::test::write_file(dir.file("magic.parquet"), magic);
  for (const char* f : {"footer.parquet", "short.parquet", "magic.parquet"}) {
    const auto r = fixtures::run_screen({"inspect", dir.file(f)});
    EXPECT_EQ(r.exit_code, 2) << f;
    EXPECT_NE(r.err.find("error[parquet-"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(dir.file(f) + ": byte "), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  const auto missing = fixtures::run_screen({"inspect", dir.file("none.parquet")});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("error[parquet-open-failed]"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace mountscreen::cli
