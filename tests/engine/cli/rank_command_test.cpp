#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/run.hpp"

namespace mountscreen {
namespace {

namespace fs = std::filesystem;
using fixtures::run_screen;

struct Dir {
  const fixtures::TempDir tmp{"rank-cli"};
  const fs::path& path = tmp.path();
  std::string file(const std::string& name, const std::string& text) const {
    return fixtures::write_text(path.string(), name, text);
  }
};

// A generated dataset (the shipped rules bind to it) in `d`.
std::string generated(const Dir& d, int rows) {
  const std::string src = MOUNTSCREEN_SOURCE_DIR;
  const std::string data = (d.path / "d.parquet").string();
  const auto r = run_screen(
      {"generate", src + "/datasets/nominal.toml", "-n", std::to_string(rows), "-q", "-o", data});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return data;
}

TEST(RankCommand, JsonEntriesHaveTheDocumentedShapeAndMatchScreeningTheirRule) {
  Dir d;
  const std::string data = generated(d, 1500);
  const std::string bench = std::string(MOUNTSCREEN_SOURCE_DIR) + "/rules/benchmark.req";
  const auto r =
      run_screen({"rank", data, "--match-included", bench, "--format", "json", "--top", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["columns"].size(), 5u);
  for (const auto& e : j["columns"]) {
    for (const char* k : {"column", "direction", "threshold", "n_included", "switch_over", "limit", "spearman", "twins"})
      EXPECT_TRUE(e.contains(k)) << k;
    EXPECT_TRUE(e["direction"] == "<=" || e["direction"] == ">=");
    EXPECT_EQ(e["n_included"], j["n_included"]);
  }
  // The first entry, written as a rule file and screened, gives the same figures.
  const auto& top = j["columns"][0];
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", top["threshold"].get<double>());
  const auto rule = d.file("top.req", "require top: " + top["column"].get<std::string>() + " " +
                                          top["direction"].get<std::string>() + " " + buf + "\n");
  const auto s = run_screen({rule, data, "--limit-from", bench, "--format", "json"});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto sj = nlohmann::json::parse(s.out);
  EXPECT_EQ(sj["n_included"], top["n_included"]);
  EXPECT_EQ(sj["switch_over"]["RPI"], top["switch_over"]["RPI"]);
  EXPECT_EQ(sj["limit"]["RPI"], top["limit"]["RPI"]);
  EXPECT_EQ(sj["limit"]["value"], j["limit"]["value"]);
  // Symmetric Gamma entries are one entry with a twin.
  const auto all = nlohmann::json::parse(
      run_screen({"rank", data, "--fraction", "0.5", "--format", "json", "--top", "1000"}).out);
  bool twin = false;
  for (const auto& e : all["columns"]) twin = twin || !e["twins"].empty();
  EXPECT_TRUE(twin);
}

TEST(RankCommand, BadInputIsExitTwoWithACode) {
  Dir d;
  const auto csv = d.file("only.csv", "id,VDV\n0,1\n1,2\n2,3\n");
  auto r = run_screen({"rank", (d.path / "only.csv").string(), "--included", "1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error[discover-no-column]"), std::string::npos) << r.err;
  d.file("two.csv", "id,a,VDV\n0,1,1\n1,2,2\n2,3,3\n");
  r = run_screen({"rank", (d.path / "two.csv").string(), "--included", "3"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error[discover-inclusion]"), std::string::npos) << r.err;
  EXPECT_EQ(run_screen({"rank", (d.path / "two.csv").string(), "--included", "0"}).exit_code, 2);
  EXPECT_EQ(run_screen({"rank", (d.path / "two.csv").string(), "--included", "2"}).exit_code, 0);
  d.file("nan.csv", "id,a,VDV\n0,1,\n1,2,\n2,3,\n");
  r = run_screen({"rank", (d.path / "nan.csv").string(), "--included", "1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("error[discover-no-valid-row]"), std::string::npos) << r.err;
  const auto bad = d.file("bad.req", "require x: nosuch <= 1\n");
  r = run_screen({"rank", (d.path / "two.csv").string(), "--match-included", bad});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.req:1:12: error[unknown-name]"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mountscreen
