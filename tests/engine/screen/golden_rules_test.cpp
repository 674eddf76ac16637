// Data-driven screening cases (sqllogictest style): every *.reqtest file under
// tests/rules holds cases of rule text, an inline CSV dataset and the expected
// counts or error. A failing case names its file and case. Every case runs twice: in
// process over every row, and through the CLI's default path (`screen RULES DATA`,
// whose scan keeps only the rows near the thresholds); the two must agree.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/report/screen_text.hpp"
#include "engine/screen/evaluation.hpp"
#include "engine/screen/metrics.hpp"
#include "engine/screen/screening.hpp"
#include "tests/support/files.hpp"
#include "tests/support/run.hpp"

namespace mountscreen::screen {
namespace {

using report::render_json;
using report::render_text;

namespace fs = std::filesystem;

struct Case {
  std::string file, name, data, rules, message;
  std::vector<std::string> expect;
};

std::vector<Case> load_cases() {
  std::vector<Case> cases;
  std::vector<fs::path> files;
  for (const auto& e :
       fs::directory_iterator(std::string(MOUNTSCREEN_SOURCE_DIR) + "/tests/rules")) {
    if (e.path().extension() == ".reqtest") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f);
    std::string line, section;
    Case c;
    auto flush = [&] {
      if (!c.name.empty()) cases.push_back(c);
      c = Case{};
    };
    while (std::getline(in, line)) {
      if (line.rfind("#", 0) == 0 && section != "rules" && section != "data") continue;
      if (line.rfind("case ", 0) == 0) {
        flush();
        c.file = f.filename().string();
        c.name = line.substr(5);
        section.clear();
      } else if (line.rfind("expect error ", 0) == 0) {
        c.expect.push_back(line.substr(7));
        section = "expect";
      } else if (line == "data" || line == "rules" || line == "expect") {
        section = line;
      } else if (line == "----") {
        flush();
        section.clear();
      } else if (section == "data") {
        c.data += line + "\n";
      } else if (section == "rules") {
        c.rules += line + "\n";
      } else if (section == "expect" && line.rfind("message ", 0) == 0) {
        c.message = line.substr(8);
      } else if (section == "expect" && !line.empty()) {
        c.expect.push_back(line);
      }
    }
    flush();
  }
  return cases;
}

// A JSON report without its "scan" (what the pass read differs between the paths).
nlohmann::json without_scan(const std::string& json) {
  nlohmann::json j = nlohmann::json::parse(json);
  j.erase("scan");
  return j;
}

// `screen REQ CSV [--limit T] --format json` against the report made in process from
// every row with the same limit.
void expect_cli_agrees(const std::string& req, const std::string& csv, const expr::RuleSet& rs,
                       const io::Dataset& data, const std::string& limit) {
  std::vector<std::string> args{req, csv, "--format", "json"};
  LimitSpec spec;
  if (!limit.empty()) {
    args.insert(args.end(), {"--limit", limit});
    spec.value = std::stod(limit);
  }
  ScreenOptions every_row;
  every_row.keep_rows = true;
  const std::string want = render_json(run_screen({&rs}, data, spec, every_row).report);
  const fixtures::RunResult cli = fixtures::run_screen(args);
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  EXPECT_EQ(without_scan(cli.out), without_scan(want)) << "--limit " << limit;
}

TEST(GoldenRules, EveryCase) {
  const auto cases = load_cases();
  ASSERT_GE(cases.size(), 10u);
  const fixtures::TempDir tmp("golden-rules");
  const std::filesystem::path& dir = tmp.path();
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file + ": case " + c.name);
    ASSERT_FALSE(c.expect.empty()) << "a case needs an expect section";
    const std::string csv = (dir / (c.name + ".csv")).string();
    const std::string req = (dir / (c.name + ".req")).string();
    std::ofstream(csv) << c.data;
    std::ofstream(req) << c.rules;
    const io::Dataset data = io::Dataset::open(csv);
    std::istringstream first(c.expect.at(0));
    std::string w1, w2, code, pos;
    first >> w1 >> w2;
    if (w1 == "error") {
      first >> pos;
      code = w2;
      try {
        load_rules(req, data);
        ADD_FAILURE() << "expected error " << code;
      } catch (const InputError& e) {
        // Every diagnostic, in order: one `expect error CODE LINE:COL` line each.
        const auto& items = e.diagnostics().items();
        const std::string all = render_text(e.diagnostics(), e.source_text());
        ASSERT_EQ(items.size(), c.expect.size()) << all;
        for (std::size_t k = 0; k < items.size(); ++k) {
          std::istringstream want(c.expect[k]);
          std::string kind;
          want >> kind >> code >> pos;
          EXPECT_EQ(kind, "error") << c.expect[k];
          EXPECT_EQ(items[k].code, code) << all;
          EXPECT_EQ(std::to_string(items[k].span.line) + ":" + std::to_string(items[k].span.column),
                    pos)
              << all;
        }
        if (!c.message.empty()) {
          EXPECT_EQ(items.at(0).message, c.message);
        }
      }
      const fixtures::RunResult cli = fixtures::run_screen({req, csv});
      EXPECT_EQ(cli.exit_code, 2) << cli.err;
      EXPECT_NE(cli.err.find(req + ":" + pos + ": error[" + code + "]"), std::string::npos)
          << cli.err;
      continue;
    }
    const expr::RuleSet rs = load_rules(req, data);
    expect_cli_agrees(req, csv, rs, data, "");
    const auto rows = evaluate({&rs}, data);
    const Counts n = count(rows[0]);
    const Switchover sw = switchover(rows[0]);
    std::map<std::string, std::int64_t> got = {{"total", n.total},
                                               {"valid", n.valid},
                                               {"invalid", n.invalid},
                                               {"included", n.included},
                                               {"excluded", n.excluded}};
    for (const std::string& e : c.expect) {
      std::istringstream s(e);
      std::string key, label;
      std::int64_t want = 0;
      s >> key;
      if (key == "rpi_at" || key == "switchover") {
        // rpi_at T WANT: RPI at threshold T; switchover WANT: the switch-over threshold.
        double t = 0.0, want_d = 0.0;
        if (key == "rpi_at") {
          std::string t_text;
          s >> t_text >> want_d;
          t = std::stod(t_text);
          EXPECT_DOUBLE_EQ(at_threshold(rows[0], t).rpi, want_d) << e;
          expect_cli_agrees(req, csv, rs, data, t_text);
        } else {
          s >> want_d;
          ASSERT_TRUE(sw.defined) << e;
          EXPECT_DOUBLE_EQ(sw.at.threshold, want_d) << e;
        }
      } else if (key == "fails" || key == "alone") {
        s >> label >> want;
        std::int64_t value = -1;
        for (std::size_t q = 0; q < rs.requirements.size(); ++q) {
          if (rs.requirements[q].label == label)
            value = key == "fails" ? rows[0].fails[q] : rows[0].alone[q];
        }
        EXPECT_EQ(value, want) << e;
      } else {
        s >> want;
        ASSERT_TRUE(got.count(key)) << "unknown expectation: " << e;
        EXPECT_EQ(got[key], want) << e;
      }
    }
  }
}

}  // namespace
}  // namespace mountscreen::screen
