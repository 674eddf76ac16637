#include "engine/report/report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/diag/diagnostic.hpp"
#include "engine/screen/screening.hpp"
#include "tests/support/files.hpp"

namespace mountscreen::report {
namespace {

const std::string kMcLike =
    std::string(MOUNTSCREEN_TEST_DATA_DIR) + "/parquet/mc_like_small.parquet";

using fixtures::write_text;

// The chart model the page script reads.
nlohmann::json model_of(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"report-model\">";
  const auto b = html.find(open);
  EXPECT_NE(b, std::string::npos);
  const auto e = html.find("</script>", b);
  return nlohmann::json::parse(html.substr(b + open.size(), e - b - open.size()));
}

struct Fixture {
  fixtures::TempDir tmp{"report"};
  const std::filesystem::path& dir = tmp.path();
  io::Dataset data = io::Dataset::open(kMcLike);
  expr::RuleSet line = screen::load_rules(
      write_text(dir.string(), "line.req",
                 "metric VDV\nrequire line: EA_CG_z <= 1250 * Gamma[5][1][5] + 95.7\n"),
      data);
  expr::RuleSet two =
      screen::load_rules(write_text(dir.string(), "two.req",
                                    "require a: EA_CG_z <= 400\nrequire b: Gamma[1][1][1] < 0.3\n"),
                         data);

  std::string render(const std::vector<const expr::RuleSet*>& sets, const ReportOptions& o = {}) {
    const screen::ScreenRun run = screen::run_screen(sets, data, screen::LimitSpec{});
    return render_html(run, sets, data, o);
  }
};

TEST(Report, DefaultPlaneIsWhatTheFirstRequirementRelates) {
  Fixture f;
  // Dataset column names (the fixture spells Gamma[5][1][5] with numeric suffixes).
  const ScatterPair a = default_scatter(f.line);
  EXPECT_NE(a.x.find("Gamma"), std::string::npos);
  EXPECT_TRUE(f.data.has_column(a.x));
  EXPECT_EQ(a.y, "EA_CG_z");
  const ScatterPair b = default_scatter(f.two);  // completed from the second requirement
  EXPECT_NE(b.x.find("Gamma"), std::string::npos);
  EXPECT_NE(b.x, a.x);
  EXPECT_EQ(b.y, "EA_CG_z");
  // --scatter accepts the rule language's spelling.
  ReportOptions o;
  o.scatter = {{"Gamma[5][1][5]", "EA_CG_z"}};
  const std::string html = f.render({&f.line}, o);
  const auto m = nlohmann::json::parse(html.substr(
      html.find("report-model\">") + 14,
      html.find("</script>", html.find("report-model\">")) - html.find("report-model\">") - 14));
  EXPECT_EQ(m["rule_sets"][0]["scatter"][0]["x"], a.x);
}

TEST(Report, ParseScatter) {
  const ScatterPair p = parse_scatter("Gamma[5][1][5],EA_CG_z");
  EXPECT_EQ(p.x, "Gamma[5][1][5]");
  EXPECT_EQ(p.y, "EA_CG_z");
  for (const char* bad : {"EA_CG_z", ",EA_CG_z", "a,", "a,b,c"}) {
    try {
      parse_scatter(bad);
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.diagnostics().items().front().code, "bad-scatter");
    }
  }
}

TEST(Report, UnknownScatterColumnIsADiagnostic) {
  Fixture f;
  ReportOptions o;
  o.scatter = {{"Gamma[5][1][5]", "no_such"}};
  try {
    f.render({&f.line}, o);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostics().items().front().code, "report-unknown-column");
  }
}

TEST(Report, HistogramsCountEveryRowOnSharedBins) {
  Fixture f;
  const std::string html = f.render({&f.line, &f.two});
  const auto m = model_of(html);
  std::int64_t all = 0;
  for (auto c : m["bins"]["all"]) all += c.get<std::int64_t>();
  EXPECT_EQ(all, f.data.num_rows());
  for (const auto& s : m["rule_sets"]) {
    std::int64_t inc = 0, exc = 0;
    for (auto c : s["hist"]["included"]) inc += c.get<std::int64_t>();
    for (auto c : s["hist"]["excluded"]) exc += c.get<std::int64_t>();
    EXPECT_EQ(inc, s["included"].get<std::int64_t>());
    EXPECT_EQ(exc, s["excluded"].get<std::int64_t>());
    EXPECT_EQ(s["hist"]["included"].size(), m["bins"]["count"].get<std::size_t>());
  }
  // The thresholds lie inside the binned range.
  const double lo = m["bins"]["start"],
               hi = lo + m["bins"]["step"].get<double>() * m["bins"]["count"].get<double>();
  EXPECT_LE(lo, m["limit"]["value"].get<double>());
  EXPECT_GE(hi, m["limit"]["value"].get<double>());
}

TEST(Report, LinearBoundaryLiesOnTheRequirementsLine) {
  Fixture f;
  const auto m = model_of(f.render({&f.line}));
  const auto& plane = m["rule_sets"][0]["scatter"][0];
  ASSERT_EQ(plane["boundaries"].size(), 1u);
  const auto& pts = plane["boundaries"][0]["points"];
  ASSERT_GT(pts.size(), 10u);
  for (const auto& p : pts) {
    const double x = p["x"], y = p["y"];
    EXPECT_NEAR(y, 1250 * x + 95.7, 1e-6 * (1 + std::abs(y)));
  }
}

TEST(Report, ConstantBoundsAreStraightLinesAcrossThePlane) {
  Fixture f;
  const auto m = model_of(f.render({&f.two}));
  const auto& b = m["rule_sets"][0]["scatter"][0]["boundaries"];
  ASSERT_EQ(b.size(), 2u);  // EA_CG_z <= 400 (horizontal) and Gamma[1][1][1] < 0.3 (vertical)
  for (const auto& p : b[0]["points"]) EXPECT_NEAR(p["y"].get<double>(), 400.0, 1e-9);
  for (const auto& p : b[1]["points"]) EXPECT_NEAR(p["x"].get<double>(), 0.3, 1e-9);
}

TEST(Report, SampleKeepsTheBoundaryBandDense) {
  Fixture f;
  ReportOptions o;
  o.max_points = 500;
  const auto m = model_of(f.render({&f.line}, o));
  const auto& s = m["rule_sets"][0]["sample"];
  EXPECT_EQ(s["shown"].get<std::size_t>(), 500u);
  EXPECT_EQ(s["band_taken"].get<std::size_t>(), 250u);
  EXPECT_EQ(s["band_size"].get<std::size_t>() + s["rest_size"].get<std::size_t>(),
            s["valid"].get<std::size_t>());
  EXPECT_EQ(m["rule_sets"][0]["scatter"][0]["n"].get<std::size_t>(), 500u);
}

// Base64 and the page's 16-bit codes (report.cpp, quantised()), decoded here independently.
std::vector<std::uint8_t> bytes_of(const std::string& b64) {
  std::vector<std::uint8_t> bytes;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char ch : b64) {
    if (ch == '=') break;
    const auto at =
        std::string_view("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/")
            .find(ch);
    acc = (acc << 6) | static_cast<std::uint32_t>(at);
    bits += 6;
    if (bits >= 8) bits -= 8, bytes.push_back(static_cast<std::uint8_t>(acc >> bits));
  }
  return bytes;
}

std::vector<double> decode(const nlohmann::json& c) {
  const auto bytes = bytes_of(c["codes"]);
  const double lo = c["lo"], hi = c["hi"];
  std::vector<double> out;
  for (std::size_t i = 0; i + 1 < bytes.size(); i += 2) {
    const int code = bytes[i] | (bytes[i + 1] << 8);
    out.push_back(code == 65535 ? std::nan("") : lo + code * (hi - lo) / 65534.0);
  }
  return out;
}

TEST(Report, ScatterSampleIsTheDatasetsValuesOnASubPixelGrid) {
  Fixture f;
  const screen::ScreenRun run = screen::run_screen({&f.line}, f.data, screen::LimitSpec{});
  const auto m = model_of(render_html(run, {&f.line}, f.data, ReportOptions{}));
  const auto& plane = m["rule_sets"][0]["scatter"][0];
  // Every valid setup is shown (3000 rows < 20 000): the decoded columns are the
  // dataset's values of the valid rows, each within half a grid step.
  std::vector<double> x, y, v;
  std::size_t included = 0;
  for (std::size_t b = 0, row = 0; b < f.data.num_batches(); ++b) {
    const io::DoubleBatch batch = f.data.read(b, {plane["x"], plane["y"]});
    for (std::size_t i = 0; i < batch.rows; ++i, ++row) {
      if (!(run.rows[0].flags[row] & screen::kValid)) continue;
      x.push_back(batch.values[0][i]), y.push_back(batch.values[1][i]),
          v.push_back(run.rows[0].metric[row]);
      if (run.rows[0].flags[row] & screen::kIncluded) ++included;
    }
  }
  ASSERT_EQ(plane["n"].get<std::size_t>(), x.size());
  for (auto [name, want] : {std::pair{"xs", &x}, std::pair{"ys", &y}, std::pair{"v", &v}}) {
    const auto got = decode(plane[name]);
    ASSERT_EQ(got.size(), want->size()) << name;
    const double step =
        (plane[name]["hi"].get<double>() - plane[name]["lo"].get<double>()) / 65534.0;
    EXPECT_GT(step, 0.0);
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_NEAR(got[i], (*want)[i], 0.5 * step * (1 + 1e-9)) << name << " " << i;
    }
  }
  // Included flags, one byte each: as many as the screening includes.
  const auto inc = bytes_of(plane["inc"]);
  ASSERT_EQ(inc.size(), x.size());
  EXPECT_EQ(static_cast<std::size_t>(std::count(inc.begin(), inc.end(), 1)), included);
  EXPECT_EQ(static_cast<std::size_t>(std::count(inc.begin(), inc.end(), 0)), x.size() - included);
  EXPECT_EQ(run.report.rule_sets[0].counts.included, static_cast<std::int64_t>(included));
}

TEST(Report, SelfContained) {
  Fixture f;
  const std::string html = f.render({&f.line});
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_NE(html.find("vegaEmbed"), std::string::npos);
  EXPECT_NE(html.find("data-key=\"n_included\""), std::string::npos);
  // The charts come compiled to Vega (compile_charts.mjs): no Vega-Lite in the page.
  const std::string templates =
      "<script type=\"application/json\" id=\"chart-templates\">{\"histogram\":";
  EXPECT_NE(html.find(templates), std::string::npos);
  EXPECT_EQ(html.find("vega-lite.min.js"), std::string::npos);
  // Scripts and data as ASCII (ascii_scripts.mjs says why).
  const auto scripts = html.find("<script");
  ASSERT_NE(scripts, std::string::npos);
  EXPECT_TRUE(std::all_of(html.begin() + static_cast<std::ptrdiff_t>(scripts), html.end(),
                          [](char c) { return static_cast<unsigned char>(c) < 0x80; }));
}

}  // namespace
}  // namespace mountscreen::report
