// `screen RULES SETUP.toml` and `screen check RULES SETUP.toml`: one setup judged by a
// rule set, every margin computed here by hand from `screen analyze --json`'s values
// with the definitions of docs/screening.md ("Margins").
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/run.hpp"

namespace mountscreen {
namespace {

using fixtures::run_screen;
const std::string kNominal = std::string(MOUNTSCREEN_SOURCE_DIR) + "/datasets/nominal.toml";

constexpr const char* kRules =
    "metric VDV\n"
    "param z = 60\n"
    "require le: EA_CG_z <= z\n"
    "require gt: f[RY] > 3\n"
    "require both: EA_CG_z >= 0 and Impurity[RY] < 30\n"
    "require either: EA_CG_z < 0 or EA_CG_z - EA_CG_z + 5 >= 3\n"
    "require neg: not (VDV < 1000)\n"
    "require chain: 0 <= EA_CG_z <= z\n";

struct OneSetup : ::testing::Test {
  const fixtures::TempDir tmp{"one-setup"};
  const std::filesystem::path& dir = tmp.path();
  std::string rules = fixtures::write_text(dir.string(), "r.req", kRules);
  nlohmann::json q = nlohmann::json::parse(run_screen({"analyze", "--json", kNominal}).out);
  double v(const char* name) const { return q.at(name).get<double>(); }
};

TEST_F(OneSetup, EveryRequirementWithItsMargin) {
  const auto r = run_screen({rules, kNominal, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["metric"]["name"], "VDV");
  EXPECT_EQ(j["metric"]["value"].get<double>(), v("VDV"));
  EXPECT_EQ(j["params"]["z"], 60.0);
  const double ea = v("EA_CG_z"), f_ry = v("f_RY"), imp = v("Impurity_RY"), vdv = v("VDV");
  struct Want {
    const char* label;
    bool passed;
    double margin;
  };
  const Want want[] = {
      {"le", ea <= 60, 60 - ea},                                          // a <= b: b - a
      {"gt", f_ry > 3, f_ry - 3},                                         // a > b: a - b
      {"both", ea >= 0 && imp < 30, std::min(ea - 0, 30 - imp)},          // and: the smaller
      {"either", true, std::max(0 - ea, 2.0)},                            // or: the larger
      {"neg", false, -(1000 - vdv)},                                      // not: negated
      {"chain", 0 <= ea && ea <= 60, std::min(ea - 0, 60 - ea)},          // as `and`
  };
  ASSERT_EQ(j["requirements"].size(), std::size(want));
  bool all = true;
  for (std::size_t i = 0; i < std::size(want); ++i) {
    const auto& got = j["requirements"][i];
    EXPECT_EQ(got["label"], want[i].label);
    EXPECT_EQ(got["passed"], want[i].passed) << want[i].label;
    EXPECT_NEAR(got["margin"].get<double>(), want[i].margin, 1e-12 * std::max(1.0, std::abs(want[i].margin)))
        << want[i].label;
    // Positive margin passes (0 passes a non-strict comparison only).
    EXPECT_EQ(got["margin"].get<double>() > 0, want[i].passed) << want[i].label;
    all = all && want[i].passed;
  }
  EXPECT_EQ(j["valid"], true);
  EXPECT_EQ(j["included"], all);
  EXPECT_FALSE(all);  // `neg` fails: the rule set excludes the nominal setup

  // check gives the same judgement; --set changes a param.
  const auto c = run_screen({"check", rules, kNominal, "--format", "json"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(nlohmann::json::parse(c.out), j);
  const auto s = run_screen({rules, kNominal, "--format", "json", "--set", "z=10"});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_NEAR(nlohmann::json::parse(s.out)["requirements"][0]["margin"].get<double>(), 10 - ea, 1e-12);
}

TEST_F(OneSetup, TextNamesPassAndFail) {
  const auto r = run_screen({rules, kNominal});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("  le                   pass"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  neg                  FAIL"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Included  no\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Metric    VDV = 325.29"), std::string::npos) << r.out;
}

TEST_F(OneSetup, MistakesAreDiagnosticsNotParquetErrors) {
  const auto bad = fixtures::write_text(dir.string(), "bad.req", "require a: EA_CG_zz <= 1\n");
  const auto r = run_screen({bad, kNominal});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.req:1:12: error[unknown-name]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean 'EA_CG_z'?"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("parquet"), std::string::npos) << r.err;
  // Options that need a dataset.
  const auto e = run_screen({rules, kNominal, "--explain", (dir / "w.csv").string()});
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("error[needs-dataset]: --explain needs a dataset"), std::string::npos) << e.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "w.csv"));
  const auto c = run_screen({"compare", rules, rules, kNominal});
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("error[needs-dataset]: compare needs a dataset"), std::string::npos) << c.err;
  const auto missing = run_screen({rules, (dir / "none.toml").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("setup-unreadable"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace mountscreen
