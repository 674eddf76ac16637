#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/analysis/analysis.hpp"
#include "engine/model/setup_file.hpp"
#include "tests/support/run.hpp"

namespace mountscreen {
namespace {

using fixtures::run_screen;

const std::string kNominal = std::string(MOUNTSCREEN_SOURCE_DIR) + "/datasets/nominal.toml";

TEST(AnalyzeCommand, JsonHasEveryColumnInRoundTripForm) {
  const auto r = run_screen({"analyze", "--json", kNominal});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::ordered_json::parse(r.out);
  const Analysis want = analyze(Model(load_setup_file(kNominal)));
  const auto& cols = quantity::columns();
  ASSERT_EQ(j.size(), cols.size() + 1);
  int i = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++i) {
    if (i == quantity::kCount) {
      EXPECT_EQ(it.key(), "status");
      EXPECT_EQ(it.value(), "ok");
      break;
    }
    EXPECT_EQ(it.key(), cols[i].name);
    // 17 significant digits parse back to the very same double.
    EXPECT_EQ(it.value().get<double>(), want.values[i]) << cols[i].name;
  }
}

TEST(AnalyzeCommand, TextReportNamesTheKeyQuantities) {
  const auto r = run_screen({"analyze", kNominal});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"Status  ok", "TX-mode", "Participation factor matrix", "Sum",
                        "Elastic axis", "Gamma[5][1][5]", "VDV"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  }
}

TEST(AnalyzeCommand, BadSetupIsExitTwoWithPositionedError) {
  const fixtures::TempDir tmp("bad-setup");
  const std::filesystem::path& dir = tmp.path();
  const auto path = dir / "broken.toml";
  std::ofstream(path) << "[powertrain]\nmass = 275.0\ninertia = [[20,0,0],[0,10,0],[0,0,17]]\n\n"
                         "[[mount]]\nname = \"engine\"\nposition = [0.0, 0.0, 0.0]\n"
                         "damping = [1.0, 1.0, 1.0]\n";
  const auto r = run_screen({"analyze", path.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("broken.toml:5:1: error[setup-missing-key]: mount 'engine' has no 'stiffness'"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("    5 | [[mount]]"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(AnalyzeCommand, MissingFileAndBadUsage) {
  EXPECT_EQ(run_screen({"analyze", "/nonexistent.toml"}).exit_code, 2);
  EXPECT_EQ(run_screen({}).exit_code, 2);
  EXPECT_EQ(run_screen({"analyze"}).exit_code, 2);
  EXPECT_EQ(run_screen({"frobnicate"}).exit_code, 2);
  const auto v = run_screen({"--version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("mountscreen"), std::string::npos);
  const auto h = run_screen({"analyze", "--help"});
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("--json"), std::string::npos);
}

TEST(AnalyzeCommand, TraceIsTheForceWhoseDoseIsTheVdv) {
  const fixtures::TempDir tmp("trace");
  const std::filesystem::path& dir = tmp.path();
  const auto trace = dir / "fx.csv";
  const auto r = run_screen({"analyze", "--json", "--trace", trace.string(), kNominal});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double vdv = nlohmann::json::parse(r.out)["VDV"].get<double>();
  std::ifstream in(trace);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,F_x_N");
  std::vector<double> t, f;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    t.push_back(std::stod(line.substr(0, comma)));
    f.push_back(std::stod(line.substr(comma + 1)));
  }
  ASSERT_EQ(t.size(), 20001u);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_NEAR(t.back(), 2.0, 1e-12);
  double integral = 0.0;  // trapezoid of F^4, computed here from the printed trace
  for (std::size_t i = 1; i < t.size(); ++i) {
    integral += 0.5 * (t[i] - t[i - 1]) * (std::pow(f[i], 4) + std::pow(f[i - 1], 4));
  }
  EXPECT_NEAR(std::pow(integral, 0.25), vdv, 1e-4 * vdv);
}

TEST(AnalyzeCommand, InvalidSetupPrintsNullsAndItsStatus) {
  const fixtures::TempDir tmp("one-mount");
  const std::filesystem::path& dir = tmp.path();
  const auto path = dir / "one.toml";
  std::ofstream(path) << "[powertrain]\nmass = 275.0\ninertia = [[20,0,0],[0,10,0],[0,0,17]]\n"
                         "[[mount]]\nname = \"only\"\nposition = [0.0, 0.0, 0.0]\n"
                         "stiffness = [400.0, 300.0, 450.0]\ndamping = [1.0, 1.0, 1.0]\n";
  const auto r = run_screen({"analyze", "--json", path.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "K_not_pd");
  EXPECT_TRUE(j["VDV"].is_null());
  EXPECT_TRUE(j["Gamma_RY_TX_RY"].is_null());
}

TEST(AnalyzeCommand, ImplausibleSetupWarnsAndStillSucceeds) {
  // The nominal setup with its mass in grams: valid, analysed, exit 0, and a warning
  // on stderr that names the likely unit mistake.
  const fixtures::TempDir tmp("grams");
  const std::filesystem::path& dir = tmp.path();
  const auto path = dir / "grams.toml";
  std::ifstream in(kNominal);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("mass = 275.0"), 12, "mass = 275000.0");
  std::ofstream(path) << text;
  const auto r = run_screen({"analyze", path.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("grams.toml:6:8: warning[setup-implausible-mass]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("grams"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("Status  ok"), std::string::npos) << r.out;
}

TEST(AnalyzeCommand, AValueThatRoundsToZeroHasNoSign) {
  // Left-right symmetric mounts with the rear one 0.02 mm to the right: the elastic
  // axis passes a fraction of a micrometre to the right of the CG (EA_CG_y < 0 but
  // rounding to 0.00 mm), and the lateral couplings are rounding residues.
  std::string toml = fixtures::read_file(kNominal);
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = toml.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    toml.replace(at, from.size(), to);
  };
  replace("[-80.0, -470.0, 130.0]", "[-80.0, -450.0, 130.0]");
  replace("[-25.0, 435.0, 125.0]", "[-80.0, 450.0, 130.0]");
  replace("[255.0, 400.0, 450.0]", "[400.0, 275.0, 450.0]");
  replace("[1.02, 1.60, 1.80]", "[1.60, 1.10, 1.80]");
  replace("[-150.0, -100.0, -70.0]", "[-150.0, -0.02, -70.0]");
  const fixtures::TempDir tmp("analyze-zero");
  const std::filesystem::path& dir = tmp.path();
  const std::string setup = fixtures::write_text(dir.string(), "sym.toml", toml);
  const Analysis a = analyze(Model(load_setup_file(setup)));
  ASSERT_LT(a.values[quantity::kEaCgY], 0.0);
  ASSERT_GT(a.values[quantity::kEaCgY], -0.005);
  const auto r = run_screen({"analyze", setup});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("-0.00"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("y 0.00 mm"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(3 mounts, mass 275 kg)"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace mountscreen
