// `screen tune`: goals no value can meet, the limit in JSON, the printed interval.
// (The goals that can be met are checked in screen_command_test.cpp.)
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>

#include "tests/support/run.hpp"

namespace mountscreen {
namespace {

using fixtures::run_screen;
const std::string kData = std::string(MOUNTSCREEN_TEST_DATA_DIR) + "/parquet/mc_like_small.parquet";

struct Tune : ::testing::Test {
  const fixtures::TempDir tmp{"tune-cli"};
  const std::filesystem::path& dir = tmp.path();
  std::string file(const std::string& name, const std::string& text) const {
    return fixtures::write_text(dir.string(), name, text);
  }
};

TEST_F(Tune, ImpossibleCountsNameTheGoalAndThePossibleRange) {
  const auto line = file("line.req", "param q = 0\nrequire line: EA_CG_z <= 1250 * Gamma[5][1][5] + q\n");
  // mc_like_small: 3000 rows, all valid for these columns (screen_command_test).
  for (const char* n : {"3001", "0", "-5"}) {
    const auto r = run_screen({"tune", line, kData, "--param", "q", "--included", n});
    EXPECT_EQ(r.exit_code, 2) << n;
    EXPECT_NE(r.err.find(std::string("error[tune-impossible-goal]: --included ") + n +
                         ": no value of the param includes " + n + " setups"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("a count from 1 to 3000"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("ties"), std::string::npos) << r.err;
  }
  // Another requirement caps what q can include: only the rows it passes.
  const auto other = file("other.req", "require ea: EA_CG_z <= 700\n");
  const auto capped = nlohmann::json::parse(run_screen({other, kData, "--format", "json"}).out);
  const std::int64_t e = capped["n_included"].get<std::int64_t>();
  ASSERT_GT(e, 0);
  ASSERT_LT(e, 3000);
  const auto two = file("two.req", "param q = 0\nrequire ea: EA_CG_z <= 700\nrequire line: EA_CG_z <= 1250 * Gamma[5][1][5] + q\n");
  const auto r =
      run_screen({"tune", two, kData, "--param", "q", "--included", std::to_string(e + 1)});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(std::to_string(e) + " of the valid setups pass the other requirements, so q can include 0 to " +
                       std::to_string(e)),
            std::string::npos)
      << r.err;
  const auto ok = run_screen({"tune", two, kData, "--param", "q", "--included", std::to_string(e)});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST_F(Tune, JsonLimitIsAnObjectAsInTheScreenReport) {
  const auto line = file("line.req", "param q = 95.7\nrequire line: EA_CG_z <= 1250 * Gamma[5][1][5] + q\n");
  const auto t =
      run_screen({"tune", line, kData, "--param", "q", "--included", "1000", "--format", "json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const auto limit = nlohmann::json::parse(t.out)["best"]["limit"];
  ASSERT_TRUE(limit.is_object()) << limit;
  // The limit is the rule set's own default as written (q = 95.7), held fixed.
  const auto s = nlohmann::json::parse(run_screen({line, kData, "--format", "json"}).out);
  EXPECT_EQ(limit["value"], s["limit"]["value"]);
  EXPECT_EQ(limit["source"], s["limit"]["source"]);
  EXPECT_EQ(limit["RPI"], nlohmann::json::parse(t.out)["best"]["RPI"]);
}

TEST_F(Tune, IntervalsNeverLookEmpty) {
  const std::regex empty(R"(\[([^,\]]+), \1\))");
  // Exact sweep: the two ends, printed with as many digits as it takes to differ.
  const auto line = file("line.req", "param q = 0\nrequire line: EA_CG_z <= 1250 * Gamma[5][1][5] + q\n");
  for (const char* n : {"1", "1000", "2999", "3000"}) {
    const auto r = run_screen({"tune", line, kData, "--param", "q", "--included", n});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(std::regex_search(r.out, empty)) << r.out;
    EXPECT_NE(r.out.find("q in ["), std::string::npos) << r.out;
  }
  // Bisection on a factor (not an additive offset) ends on one value: said so.
  const auto factor = file("factor.req", "param k = 1\nrequire r: EA_CG_z * k <= 700\n");
  const auto b = run_screen({"tune", factor, kData, "--param", "k", "--included", "1000"});
  EXPECT_FALSE(std::regex_search(b.out, empty)) << b.out;
  EXPECT_NE(b.out.find("bisection"), std::string::npos) << b.out;
}

TEST_F(Tune, BindingErrorsAreReportedWithASyntaxError) {
  // Line 2 does not parse; line 3 parses and names a column the data lack: both are
  // reported, as `screen` reports them.
  const auto rules = file("bad.req", "param q = 0\nrequire a: EA_CG_z <=\nrequire b: EA_CG_Q <= q\n");
  const auto r = run_screen({"tune", rules, kData, "--param", "q", "--included", "100"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.req:2:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.req:3:12: error[unknown-name]"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mountscreen
