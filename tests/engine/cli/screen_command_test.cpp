#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/io/csv/csv_reader.hpp"
#include "engine/io/parquet/reader.hpp"
#include "tests/support/run.hpp"

namespace mountscreen {
namespace {

namespace fs = std::filesystem;
using fixtures::run_screen;

std::string fmt_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

const std::string kData = std::string(MOUNTSCREEN_TEST_DATA_DIR) + "/parquet/mc_like_small.parquet";

struct Dir {
  fixtures::TempDir tmp{"screen-cli"};
  const fs::path& path = tmp.path();
  std::string file(const std::string& name, const std::string& text) const {
    const std::string p = (path / name).string();
    std::ofstream(p) << text;
    return p;
  }
};

TEST(ScreenCommand, JsonReportHasTheCountsAndThresholds) {
  Dir d;
  const auto rules = d.file("line.req", "param q = 95.7\nrequire line: EA_CG_z <= 1250 * Gamma[5][1][5] + q\n");
  const auto r = run_screen({rules, kData, "--format", "json", "--limit", "4.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& s = j;
  EXPECT_EQ(s["n_total"], 3000);
  EXPECT_EQ(s["n_included"], 1525);  // DuckDB's count for this rule
  EXPECT_EQ(s["n_valid"].get<int>(), s["n_included"].get<int>() + s["n_excluded"].get<int>());
  EXPECT_EQ(j["limit"]["value"], 4.5);
  EXPECT_EQ(j["limit"]["source"], "given with --limit");
  const auto& at = s["limit"];
  // RPI = (AT-I + BT-E) / BT, from the printed counts.
  EXPECT_DOUBLE_EQ(at["RPI"].get<double>(),
                   (at["AT_I"].get<double>() + at["BT_E"].get<double>()) / at["BT"].get<double>());
  // Switch-over: the identity BT-E - AT-I = BT - included at T* gives BT = included there
  // when no tie straddles it.
  EXPECT_EQ(s["switch_over"]["BT_E"], s["switch_over"]["AT_I"]);
}

TEST(ScreenCommand, SetOverridesAParamAndRunIsTheSameCommand) {
  Dir d;
  const auto rules = d.file("line.req", "param q = 0\nrequire line: EA_CG_z <= 1250 * Gamma[5][1][5] + q\n");
  const auto a = run_screen({rules, kData, "--set", "q=95.7", "--format", "json"});
  const auto b = run_screen({"run", rules, kData, "--set", "q=95.7", "--format", "json"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_EQ(nlohmann::json::parse(a.out)["n_included"], 1525);
}

TEST(ScreenCommand, BadRulesAreExitTwoWithPositionedDiagnostics) {
  Dir d;
  const auto rules = d.file("bad.req", "param q = 1\n\nrequire line: EA_CG_z <= Gama[5][1][5] + q\n");
  const auto r = run_screen({rules, kData});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.req:3:26: error[unknown-name]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean 'Gamma'?"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("^~~~"), std::string::npos) << r.err;
  EXPECT_EQ(run_screen({rules, "/nonexistent.parquet"}).exit_code, 2);
  const auto good = d.file("good.req", "require a: EA_CG_z < 1\n");
  EXPECT_EQ(run_screen({good, kData, "--set", "zz=1"}).exit_code, 2);
  EXPECT_EQ(run_screen({good, kData, "--set", "q"}).exit_code, 2);
}

TEST(ScreenCommand, ScatterColumnsAreCheckedAgainstTheDatasetBeforeScreening) {
  Dir d;
  // The rule file does not bind either: the --scatter check comes first (right after the
  // dataset is opened), so its error is the one reported and nothing is written.
  const auto bad_rules = d.file("bad.req", "require a: EA_CG_z <= Gama[5][1][5]\n");
  const std::string html = (d.path / "out.html").string(), why = (d.path / "why.csv").string();
  const auto r = run_screen({bad_rules, kData, "--report", html, "--explain", why, "--scatter",
                             "EA_CG_z,VDV", "--scatter", "Gama_5_1_5,EA_CG_z"});
  EXPECT_EQ(r.exit_code, 2);
  // Positioned in the command line: line 2 = the second --scatter, column 11 = after "--scatter ".
  EXPECT_NE(r.err.find("command line:2:11: error[report-unknown-column]: no column 'Gama_5_1_5' in " + kData),
            std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--scatter Gama_5_1_5,EA_CG_z\n      |           ^~~~~~~~~~\n"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("help: did you mean 'Gamma_5_1_5'?"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("unknown-name"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(html));
  EXPECT_FALSE(fs::exists(why));

  const auto good = d.file("good.req", "require line: EA_CG_z <= 1250 * Gamma[5][1][5] + 95.7\n");
  // Both names wrong, in the rule language's spelling: both reported, each suggested as typed.
  const auto two =
      run_screen({good, kData, "--report", html, "--scatter", "Gama[5][1][5],EA_CG_zz"});
  EXPECT_EQ(two.exit_code, 2);
  EXPECT_NE(two.err.find("command line:1:11: error[report-unknown-column]: no column 'Gama[5][1][5]'"), std::string::npos)
      << two.err;
  EXPECT_NE(two.err.find("did you mean 'Gamma[5][1][5]'?"), std::string::npos) << two.err;
  EXPECT_NE(two.err.find("command line:1:25: error[report-unknown-column]: no column 'EA_CG_zz'"), std::string::npos)
      << two.err;
  EXPECT_NE(two.err.find("did you mean 'EA_CG_z'?"), std::string::npos) << two.err;
  // Not X,Y.
  for (const char* bad : {"EA_CG_z", "a,b,c", ",EA_CG_z", "EA_CG_z, "}) {
    const auto m = run_screen({good, kData, "--report", html, "--scatter", bad});
    EXPECT_EQ(m.exit_code, 2) << bad;
    EXPECT_NE(m.err.find("command line:1:11: error[bad-scatter]"), std::string::npos) << bad << ": " << m.err;
  }
  EXPECT_FALSE(fs::exists(html));
  // Every spelling of the same column is accepted, blanks around the names too.
  const auto ok = run_screen({good, kData, "--report", html, "--scatter",
                              " Gamma[5][1][5] , EA_CG_z", "--scatter", "Gamma_RY_TX_RY,VDV"});
#if MOUNTSCREEN_HAVE_REPORT
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(html));
#else
  // Configured with MOUNTSCREEN_BUILD_REPORT=OFF: the report's stand-in stops the run.
  EXPECT_EQ(ok.exit_code, 2) << ok.err;
  EXPECT_NE(ok.err.find("error[report-not-built]"), std::string::npos) << ok.err;
  EXPECT_FALSE(fs::exists(html));
#endif
}

TEST(ScreenCommand, ExplainWritesOneRowPerSetup) {
  Dir d;
  const auto rules = d.file("two.req", "require ea: EA_CG_z <= 500\nrequire g: Gamma[1][1][1] < 0.3\n");
  const std::string out = (d.path / "why.parquet").string();
  const auto r = run_screen({rules, kData, "--explain", out, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto reader = io::parquet::ParquetReader::open(out);
  ASSERT_EQ(reader.num_rows(), 3000);
  std::int64_t included = 0, first_ea = 0;
  for (std::size_t g = 0; g < reader.num_row_groups(); ++g) {
    const io::Table t = reader.read_row_group(g);
    const auto& inc = t.find("included")->as<std::uint8_t>();
    const auto& m_ea = t.find("margin_ea")->as<double>();
    const auto& m_g = t.find("margin_g")->as<double>();
    const io::Column* ff = t.find("first_failing");
    for (std::size_t i = 0; i < t.num_rows; ++i) {
      included += inc[i];
      // Included exactly when every margin is positive (non-strict <= allows 0).
      EXPECT_EQ(inc[i] != 0, m_ea[i] >= 0 && m_g[i] > 0) << i;
      if (ff->is_valid(i) && ff->strings()[i] == "ea") ++first_ea;
    }
  }
  EXPECT_EQ(included, j["n_included"].get<std::int64_t>());
  EXPECT_EQ(first_ea, j["requirements"][0]["n_fails"].get<std::int64_t>());
}

TEST(ScreenCommand, ExplainSaysWhyWithTheMetricAndBothThresholds) {
  Dir d;
  const auto rules = d.file("line.req", "require line: EA_CG_z <= 1250 * Gamma[5][1][5] + 95.7\n");
  const std::string out = (d.path / "why.csv").string();
  const auto r = run_screen({rules, kData, "--limit", "4.5", "--explain", out, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double t_star = j["switch_over"]["value"].get<double>();
  const io::Table t = io::csv::read_csv(out);
  ASSERT_EQ(t.num_rows, 3000u);
  // The metric as the dataset holds it (read here with the Parquet reader).
  const auto reader = io::parquet::ParquetReader::open(kData);
  std::vector<double> vdv;
  for (std::size_t g = 0; g < reader.num_row_groups(); ++g) {
    const io::Table group = reader.read_row_group(g);
    const auto& v = group.find("VDV")->as<double>();
    vdv.insert(vdv.end(), v.begin(), v.end());
  }
  const auto& metric = t.find("VDV")->as<double>();
  const auto& at_limit = t.find("acceptable_at_limit")->as<std::uint8_t>();
  const auto& at_switch = t.find("acceptable_at_switch_over")->as<std::uint8_t>();
  const auto& inc = t.find("included")->as<std::uint8_t>();
  std::int64_t bt = 0, at_i = 0, bt_e = 0, bt_star = 0;
  for (std::size_t i = 0; i < t.num_rows; ++i) {
    EXPECT_EQ(metric[i], vdv[i]) << i;
    EXPECT_EQ(at_limit[i] != 0, vdv[i] <= 4.5) << i;
    EXPECT_EQ(at_switch[i] != 0, vdv[i] <= t_star) << i;
    bt += at_limit[i];
    at_i += inc[i] && !at_limit[i];
    bt_e += !inc[i] && at_limit[i];
    bt_star += at_switch[i];
  }
  // The report's figures, counted again from the rows (every row is valid here).
  EXPECT_EQ(bt, j["limit"]["BT"].get<std::int64_t>());
  EXPECT_EQ(at_i, j["limit"]["AT_I"].get<std::int64_t>());
  EXPECT_EQ(bt_e, j["limit"]["BT_E"].get<std::int64_t>());
  EXPECT_EQ(bt_star, j["switch_over"]["BT"].get<std::int64_t>());
}

TEST(CompareCommand, ExplainWritesOneColumnGroupPerRuleSet) {
  Dir d;
  const auto a = d.file("a.req", "require ea: EA_CG_z <= 400\n");
  const auto b = d.file("b.req", "require line: EA_CG_z <= 1250 * Gamma[5][1][5] + 95.7\nrequire g: Gamma[1][1][1] < 0.3\n");
  const std::string out = (d.path / "why.parquet").string();
  const auto r = run_screen({"compare", a, b, kData, "--explain", out, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto reader = io::parquet::ParquetReader::open(out);
  std::vector<std::string> names;
  for (const auto& c : reader.schema()) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"id", "VDV", "acceptable_at_limit", "a.valid", "a.included",
                                             "a.acceptable_at_switch_over", "a.first_failing", "a.margin_ea",
                                             "b.valid", "b.included", "b.acceptable_at_switch_over",
                                             "b.first_failing", "b.margin_line", "b.margin_g"}));
  std::int64_t inc_a = 0, inc_b = 0;
  for (std::size_t g = 0; g < reader.num_row_groups(); ++g) {
    const io::Table t = reader.read_row_group(g);
    for (const auto v : t.find("a.included")->as<std::uint8_t>()) inc_a += v;
    for (const auto v : t.find("b.included")->as<std::uint8_t>()) inc_b += v;
  }
  EXPECT_EQ(inc_a, j["rule_sets"][0]["n_included"].get<std::int64_t>());
  EXPECT_EQ(inc_b, j["rule_sets"][1]["n_included"].get<std::int64_t>());
  EXPECT_NE(inc_a, inc_b);
}

TEST(CompareCommand, SetOneRuleFilesParamOrEveryFileThatDeclaresIt) {
  Dir d;
  const auto a = d.file("a.req", "param q = 0\nrequire line: EA_CG_z <= 1250 * Gamma[5][1][5] + q\n");
  const auto b = d.file("b.req", "param q = 0\nparam z = 400\nrequire ea: EA_CG_z <= z + q\n");
  auto params = [&](const std::vector<std::string>& sets) {
    std::vector<std::string> args{"compare", a, b, kData, "--format", "json"};
    args.insert(args.end(), sets.begin(), sets.end());
    const auto r = run_screen(args);
    EXPECT_EQ(r.exit_code, 0) << sets.back() << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out.empty() ? "{}" : r.out);
    return std::pair{j["rule_sets"][0]["params"], j["rule_sets"][1]["params"]};
  };
  // FILE as given, by file name, or by file name without .req.
  for (const std::string& file : {a, std::string("a.req"), std::string("a")}) {
    const auto [pa, pb] = params({"--set", file + ":q=95.7"});
    EXPECT_EQ(pa["q"], 95.7) << file;
    EXPECT_EQ(pb["q"], 0.0) << file;
  }
  // Plain: every file that declares it; the qualified value wins for its file.
  const auto [pa, pb] = params({"--set", "q=1", "--set", "b:q=2"});
  EXPECT_EQ(pa["q"], 1.0);
  EXPECT_EQ(pb["q"], 2.0);
  // Declared by one file only: set there, no error for the other.
  const auto [za, zb] = params({"--set", "z=300"});
  EXPECT_FALSE(za.contains("z"));
  EXPECT_EQ(zb["z"], 300.0);
  // a.req:q=95.7 includes what a single screen with --set q=95.7 includes (1525, DuckDB).
  const auto r = run_screen({"compare", a, b, kData, "--format", "json", "--set", "a:q=95.7"});
  EXPECT_EQ(nlohmann::json::parse(r.out)["rule_sets"][0]["n_included"], 1525);
  // Errors: declared by none; a FILE that is none of the rule files; a param FILE lacks.
  const auto none = run_screen({"compare", a, b, kData, "--set", "zz=1"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("error[unknown-param]"), std::string::npos) << none.err;
  const auto nofile = run_screen({"compare", a, b, kData, "--set", "c.req:q=1"});
  EXPECT_EQ(nofile.exit_code, 2);
  EXPECT_NE(nofile.err.find("error[bad-set]: --set 'c.req:q=1': 'c.req' is none of the rule files"), std::string::npos)
      << nofile.err;
  const auto lacks = run_screen({"compare", a, b, kData, "--set", "a:z=1"});
  EXPECT_EQ(lacks.exit_code, 2);
  EXPECT_NE(lacks.err.find("a.req: error[unknown-param]"), std::string::npos) << lacks.err;
}

TEST(CompareCommand, SharesOneLimitAcrossRuleSets) {
  Dir d;
  const auto a = d.file("a.req", "require ea: EA_CG_z <= 400\n");
  const auto b = d.file("b.req", "require line: EA_CG_z <= 1250 * Gamma[5][1][5] + 95.7\n");
  const auto r = run_screen({"compare", a, b, kData, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rule_sets"].size(), 2u);
  // Default: the 95th percentile over what the first rule set includes.
  const auto sa = run_screen({a, kData, "--format", "json"});
  EXPECT_EQ(j["limit"]["value"], nlohmann::json::parse(sa.out)["limit"]["value"]);
  const auto t = run_screen({"compare", a, b, kData});
  EXPECT_NE(t.out.find("limit requirement index"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("switch-over req. index"), std::string::npos);
}

TEST(TuneCommand, IncludedAndMatchGoalsAreMetExactly) {
  Dir d;
  const auto rules = d.file("line.req", "param m = 1250\nparam q = 0\nrequire line: EA_CG_z <= m * Gamma[5][1][5] + q\n");
  const auto ref = d.file("ref.req", "require ea: EA_CG_z <= 400\n");
  const auto t =
      run_screen({"tune", rules, kData, "--param", "q", "--included", "1000", "--format", "json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const double q = nlohmann::json::parse(t.out)["best"]["params"]["q"].get<double>();
  // Independent check: screening with that q includes exactly 1000 setups.
  const auto s = run_screen({rules, kData, "--set", "q=" + fmt_double(q), "--format", "json"});
  EXPECT_EQ(nlohmann::json::parse(s.out)["n_included"], 1000);

  const auto m = run_screen(
      {"tune", rules, kData, "--param", "q", "--match-switchover", ref, "--format", "json"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const auto mj = nlohmann::json::parse(m.out);
  const auto refj = nlohmann::json::parse(run_screen({ref, kData, "--format", "json"}).out);
  const auto tuned = nlohmann::json::parse(
      run_screen({rules, kData, "--set", "q=" + fmt_double(mj["best"]["params"]["q"].get<double>()),
                  "--format", "json"})
          .out);
  EXPECT_EQ(tuned["switch_over"]["value"], refj["switch_over"]["value"]);
}

TEST(TuneCommand, MinRpiIsNoWorseThanAnyScannedValue) {
  Dir d;
  const auto rules = d.file("line.req", "param q = 0\nrequire line: EA_CG_z <= 1250 * Gamma[5][1][5] + q\n");
  const auto t = run_screen(
      {"tune", rules, kData, "--param", "q", "--min-rpi", "--limit", "4.5", "--format", "json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const double best = nlohmann::json::parse(t.out)["best"]["RPI"].get<double>();
  for (double q : {-400.0, -100.0, 0.0, 100.0, 300.0, 600.0}) {
    const auto s = run_screen(
        {rules, kData, "--limit", "4.5", "--set", "q=" + fmt_double(q), "--format", "json"});
    EXPECT_LE(best, nlohmann::json::parse(s.out)["limit"]["RPI"].get<double>() + 1e-15) << q;
  }
  // Two params: scan m, solve q.
  const auto two = d.file("two.req", "param m = 1250\nparam q = 0\nrequire line: EA_CG_z <= m * Gamma[5][1][5] + q\n");
  const auto s2 = run_screen({"tune", two, kData, "--param", "m=1000:1500:3", "--param", "q",
                              "--min-rpi", "--limit", "4.5", "--format", "json"});
  ASSERT_EQ(s2.exit_code, 0) << s2.err;
  EXPECT_EQ(nlohmann::json::parse(s2.out)["scan"].size(), 3u);
  EXPECT_EQ(run_screen({"tune", two, kData, "--param", "qq", "--min-rpi"}).exit_code, 2);
  EXPECT_EQ(run_screen({"tune", two, kData, "--param", "q"}).exit_code, 2);
}

}  // namespace
}  // namespace mountscreen

namespace mountscreen {
namespace {

TEST(ShippedRules, RunOnAGeneratedDataset) {
  // rules/*.req must keep binding to what `screen generate` writes.
  const fixtures::TempDir tmp("shipped-rules");
  const std::filesystem::path& dir = tmp.path();
  const std::string src = MOUNTSCREEN_SOURCE_DIR;
  const std::string data = (dir / "d.parquet").string();
  ASSERT_EQ(run_screen({"generate", src + "/datasets/nominal.toml", "-n", "400", "-q", "-o", data})
                .exit_code,
            0);
  const auto r = run_screen({"compare", src + "/rules/benchmark.req", src + "/rules/new.req", data,
                             "--limit-from", src + "/rules/benchmark.req", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["rule_sets"].size(), 2u);
  EXPECT_EQ(run_screen({"check", src + "/rules/new.req", data}).exit_code, 0);
}

TEST(ScreenCommand, CsvDatasetWarningsAreShown) {
  // An Excel error cell in a CSV dataset is NULL (the row is invalid) and says so.
  const Dir d;
  const std::string rules = d.file("r.req", "metric VDV\nrequire a: x <= 2\n");
  const std::string data = d.file("d.csv", "id,x,VDV\n0,1,0.5\n1,#N/A,0.7\n2,3,0.9\n");
  const auto r = run_screen({rules, data, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning[csv-error-cell]"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n_invalid"], 1) << r.out;
}

}  // namespace
}  // namespace mountscreen
