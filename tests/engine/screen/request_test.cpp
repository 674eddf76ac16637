#include "engine/screen/request.hpp"

#include <gtest/gtest.h>

#include <string>

#include "tests/support/files.hpp"

namespace mountscreen::screen {
namespace {

// Ten setups: x = 1..10, VDV = x, so `x <= t` includes exactly the t first setups and
// every count below is known without running anything.
class RequestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string csv = "id,x,VDV,G\n";
    for (int i = 1; i <= 10; ++i)
      csv += std::to_string(i) + "," + std::to_string(i) + "," + std::to_string(i) + ",1\n";
    data_path_ = fixtures::write_text(dir_.path().string(), "ten.csv", csv);
  }
  [[nodiscard]] io::Dataset data() const { return io::Dataset::open(data_path_); }

  fixtures::TempDir dir_{"request"};
  std::string data_path_;
};

RuleSource text(const std::string& name, const std::string& rules) { return {name, rules, {}}; }

TEST_F(RequestTest, RuleTextIsScreenedLikeAFile) {
  const io::Dataset d = data();
  Request from_text;
  from_text.rules.push_back(text("five.req", "require a: x <= 5\n"));
  Request from_file;
  from_file.rules.push_back(
      {fixtures::write_text(dir_.path().string(), "five.req", "require a: x <= 5\n"), {}, {}});
  for (const Request* r : {&from_text, &from_file}) {
    const Result res = run(*r, d);
    ASSERT_EQ(res.run.report.rule_sets.size(), 1u);
    const RuleSetReport& s = res.run.report.rule_sets.front();
    EXPECT_EQ(s.counts.valid, 10);
    EXPECT_EQ(s.counts.included, 5);
    EXPECT_EQ(s.metric, "VDV");
    // The switch-over threshold at equal inclusion is the 5th smallest VDV.
    ASSERT_TRUE(s.switchover.defined);
    EXPECT_DOUBLE_EQ(s.switchover.at.threshold, 5.0);
  }
  EXPECT_EQ(run(from_text, d).run.report.rule_sets.front().path, "five.req");
}

TEST_F(RequestTest, OverridesSetTheParamsOfTheirRuleFile) {
  const io::Dataset d = data();
  Request r;
  r.rules.push_back({"t.req", "param t = 3\nrequire a: x <= t\n", {{"t", 7.0}}});
  r.rules.push_back(text("plain.req", "param t = 3\nrequire a: x <= t\n"));
  const Result res = run(r, d);
  EXPECT_EQ(res.run.report.rule_sets[0].counts.included, 7);
  EXPECT_EQ(res.run.report.rule_sets[1].counts.included, 3);
}

TEST_F(RequestTest, AGivenLimitIsTheLimit) {
  const io::Dataset d = data();
  Request r;
  r.rules.push_back(text("five.req", "require a: x <= 5\n"));
  r.limit = 3.0;
  const Result res = run(r, d);
  EXPECT_EQ(res.run.report.limit, 3.0);
  // BT = #{VDV <= 3} = 3, AT-I = #{included, VDV > 3} = 2, BT-E = #{excluded, VDV <= 3} = 0.
  const screen::AtThreshold& at = res.run.report.rule_sets.front().limit;
  EXPECT_EQ(at.bt, 3);
  EXPECT_EQ(at.at_i, 2);
  EXPECT_EQ(at.bt_e, 0);
}

TEST_F(RequestTest, LimitFromIsLoadedAndKeptApart) {
  const io::Dataset d = data();
  Request r;
  r.rules.push_back(text("five.req", "require a: x <= 5\n"));
  r.limit_from = text("ref.req", "require a: x <= 1\n");
  const Result res = run(r, d);
  ASSERT_TRUE(res.reference.has_value());
  EXPECT_EQ(res.reference->path, "ref.req");
  ASSERT_EQ(res.run.report.rule_sets.size(), 1u);
  // Any percentile of the one included VDV (1) is 1.
  EXPECT_EQ(res.run.report.limit, 1.0);
}

TEST_F(RequestTest, RuleSetsWithDifferentMetricsAreRefused) {
  const io::Dataset d = data();
  Request r;
  r.rules.push_back(text("a.req", "require a: x <= 5\n"));
  r.rules.push_back(text("b.req", "metric G\nrequire a: x <= 5\n"));
  try {
    (void)run(r, d);
    FAIL() << "no error";
  } catch (const InputError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics().items().front().code, "metric-mismatch");
    EXPECT_EQ(e.diagnostics().items().front().span.file, "b.req");
  }
}

TEST_F(RequestTest, NoRulesIsAnInputError) {
  const io::Dataset d = data();
  try {
    (void)run(Request{}, d);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostics().items().front().code, "no-rules");
  }
}

TEST_F(RequestTest, ErrorsInRuleTextCarryTheGivenNameAndPosition) {
  const io::Dataset d = data();
  Request r;
  r.rules.push_back(text("notebook cell", "require a: x <= 5\nrequire b: nosuch <= 1\n"));
  try {
    (void)run(r, d);
    FAIL() << "no error";
  } catch (const InputError& e) {
    ASSERT_FALSE(e.diagnostics().empty());
    const Diagnostic& diag = e.diagnostics().items().front();
    EXPECT_EQ(diag.span.file, "notebook cell");
    EXPECT_EQ(diag.span.line, 2u);
    EXPECT_EQ(diag.span.column, 12u);
    EXPECT_NE(e.source_text().find("nosuch"), std::string::npos);
  }
}

TEST(AssignSettings, PlainNamesGoToTheRuleSetsThatDeclareThemQualifiedOnesToOne) {
  const std::vector<RuleSource> rules = {
      text("a.req", "param q = 1\nparam m = 2\nrequire r: x <= q\n"),
      text("dir/b.req", "param q = 3\nrequire r: x <= q\n")};
  const auto o = assign_settings({{"", "m", 5.0, "m=5"},      // only a.req declares m
                                  {"", "q", 7.0, "q=7"},      // both declare q
                                  {"b", "q", 9.0, "b:q=9"}},  // b.req by its stem wins
                                 rules);
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0], (std::map<std::string, double>{{"m", 5.0}, {"q", 7.0}}));
  EXPECT_EQ(o[1], (std::map<std::string, double>{{"q", 9.0}}));
  // A name no rule set declares goes to all of them (binding reports unknown-param).
  const auto all = assign_settings({{"", "z", 1.0, "z=1"}}, rules);
  EXPECT_EQ(all[0].count("z") + all[1].count("z"), 2u);
}

TEST(AssignSettings, AFileNamingNoRuleSetIsBadSet) {
  const std::vector<RuleSource> rules = {text("a.req", "param q = 1\nrequire r: x <= q\n")};
  try {
    assign_settings({{"c", "q", 1.0, "c:q=1"}}, rules);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.diagnostics().items().front().code, "bad-set");
  }
}

}  // namespace
}  // namespace mountscreen::screen
