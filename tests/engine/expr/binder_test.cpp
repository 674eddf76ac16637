#include "engine/expr/binder.hpp"

#include <gtest/gtest.h>

#include "grammar/parser.hpp"

namespace mountscreen::expr {
namespace {

std::vector<ColumnInfo> columns() {
  return {{"VDV", true}, {"EA_CG_z", true}, {"Gamma_RY_TX_RY", true}, {"Coupling_TX_RY", true},
          {"f_TX", true}, {"status", false}, {"my col", true}};
}

BindResult bind_text(const std::string& text, BindOptions opt = {}) {
  const grammar::ParseResult p = grammar::parse_rules(text, "t.req");
  EXPECT_TRUE(p.ok()) << render_text(p.diagnostics, text);
  return expr::bind(p.file, columns(), opt);
}

Diagnostic only_error(const BindResult& r) {
  EXPECT_EQ(r.diagnostics.size(), 1u) << render_text(r.diagnostics);
  return r.diagnostics.empty() ? Diagnostic{} : r.diagnostics.items()[0];
}

TEST(Binder, FamiliesResolveByIndexOrDofName) {
  const BindResult r = bind_text("require a: EA_CG_z <= 1250 * Gamma[5][1][5] + 95.7\n"
                                 "require b: Coupling[TX][RY] <= 10 and f[1] > 0\n"
                                 "require c: Gamma[RY][TX][5] < \"my col\"\n");
  ASSERT_TRUE(r.rules) << render_text(r.diagnostics);
  EXPECT_EQ(r.rules->columns, (std::vector<std::string>{"EA_CG_z", "Gamma_RY_TX_RY", "Coupling_TX_RY", "f_TX",
                                                         "my col", "VDV"}));
  EXPECT_EQ(r.rules->metric, "VDV");
  EXPECT_EQ(r.rules->requirements.size(), 3u);
}

TEST(Binder, NumericSuffixColumnsAreAcceptedToo) {
  const grammar::ParseResult p = grammar::parse_rules("require a: Gamma[5][1][5] < 1\n", "t.req");
  const BindResult r = expr::bind(p.file, {{"VDV", true}, {"Gamma_5_1_5", true}});
  ASSERT_TRUE(r.rules) << render_text(r.diagnostics);
  EXPECT_EQ(r.rules->columns[0], "Gamma_5_1_5");
}

TEST(Binder, ParamsFoldAndOverride) {
  BindOptions opt;
  opt.overrides["q"] = 10.0;
  const BindResult r = bind_text("param m = 2 * 3\nparam q = 1\nrequire a: EA_CG_z <= m * q + 1\n", opt);
  ASSERT_TRUE(r.rules);
  ASSERT_EQ(r.rules->params.size(), 2u);
  EXPECT_EQ(r.rules->params[0].value, 6.0);
  EXPECT_EQ(r.rules->params[1].value, 10.0);
  EXPECT_TRUE(r.rules->params[1].overridden);
  // m * q + 1 folds to one constant: the comparison's right side.
  const BoundExpr& cond = r.rules->requirements[0].condition;
  ASSERT_EQ(cond.op, Op::le);
  ASSERT_TRUE(cond.args[1].is_constant());
  EXPECT_EQ(cond.args[1].value, 61.0);
}

TEST(Binder, UnknownNameSuggestsTheClosest) {
  const Diagnostic d = only_error(bind_text("require a: Gama[5][1][5] <= 1\n"));
  EXPECT_EQ(d.code, "unknown-name");
  EXPECT_EQ(d.hint, "did you mean 'Gamma'?");
  EXPECT_EQ(d.span.line, 1u);
  EXPECT_EQ(d.span.column, 12u);
  const Diagnostic e = only_error(bind_text("require a: EA_CG_zz <= 1\n"));
  EXPECT_EQ(e.hint, "did you mean 'EA_CG_z'?");
}

TEST(Binder, EveryBindingErrorHasItsCode) {
  struct Case {
    const char* text;
    const char* code;
  } cases[] = {
      {"require a: Gamma[7][1][1] < 1\n", "index-out-of-range"},
      {"require a: Gamma[5][1] < 1\n", "wrong-index-count"},
      {"require a: Coupling[TX][XX] < 1\n", "bad-index"},
      {"require a: EA_CG_z[1] < 1\n", "bad-index"},
      {"require a: EA_CG_z + 1\n", "not-a-condition"},
      {"require a: EA_CG_z < 1\nrequire a: EA_CG_z < 2\n", "duplicate-label"},
      {"param p = 1\nparam p = 2\nrequire a: EA_CG_z < p\n", "duplicate-name"},
      {"param p = EA_CG_z\nrequire a: EA_CG_z < 1\n", "param-not-constant"},
      {"require a: sqr(EA_CG_z) < 1\n", "unknown-function"},
      {"require a: hypot(EA_CG_z) < 1\n", "wrong-arity"},
      {"require a: (EA_CG_z < 1) + 1 < 2\n", "type-mismatch"},
      {"require a: EA_CG_z and f[1] < 1\n", "type-mismatch"},
      {"require a: status < 1\n", "not-numeric"},
      {"metric VDX\nrequire a: EA_CG_z < 1\n", "unknown-name"},
      {"metric VDV\nmetric VDV\nrequire a: EA_CG_z < 1\n", "duplicate-metric"},
      {"param p = 1\n", "no-requirements"},
  };
  for (const auto& c : cases) {
    const BindResult r = bind_text(c.text);
    EXPECT_FALSE(r.rules) << c.text;
    ASSERT_FALSE(r.diagnostics.empty()) << c.text;
    EXPECT_EQ(r.diagnostics.items()[0].code, c.code) << c.text;
  }
}

TEST(Binder, UnknownSetIsReportedWithCandidates) {
  BindOptions opt;
  opt.overrides["qq"] = 1.0;
  const BindResult r = bind_text("param q = 1\nrequire a: EA_CG_z < q\n", opt);
  const Diagnostic d = only_error(r);
  EXPECT_EQ(d.code, "unknown-param");
  EXPECT_EQ(d.hint, "did you mean 'q'?");
}

TEST(Binder, SeveralErrorsInOneRun) {
  const BindResult r = bind_text("require a: Gama[1][1][1] < 1\nrequire b: EA_CG < 2\nrequire c: f[9] > 0\n");
  EXPECT_EQ(r.diagnostics.size(), 3u);
}

TEST(Binder, EveryUnknownNameOfAStatementIsReported) {
  const BindResult r = bind_text("require line: EA_CG_Z <= m*Gama[5][1][5] + q\n");
  ASSERT_EQ(r.diagnostics.size(), 4u) << render_text(r.diagnostics);
  const auto& d = r.diagnostics.items();
  EXPECT_EQ(d[0].message, "no column, param or let 'EA_CG_Z'");
  EXPECT_EQ(d[0].hint, "did you mean 'EA_CG_z'?");
  EXPECT_EQ(d[1].message, "no column, param or let 'm'");
  EXPECT_EQ(d[2].message, "no column, param or let 'Gama'");
  EXPECT_EQ(d[2].hint, "did you mean 'Gamma'?");
  EXPECT_EQ(d[3].message, "no column, param or let 'q'");
  for (const auto& e : d) EXPECT_EQ(e.code, "unknown-name");
}

TEST(Binder, AnUndeclaredConstantIsToldToDeclareIt) {
  // 'q' is one edit from the family 'f', but a family needs indices: the hint is the
  // declaration the rule file lacks.
  const Diagnostic d = only_error(bind_text("require line: EA_CG_z <= q\n"));
  EXPECT_EQ(d.code, "unknown-name");
  EXPECT_EQ(d.hint.rfind("declare it: `param q = ...`", 0), 0u) << d.hint;
  // Nor is another one-letter name a typo of it.
  const Diagnostic m = only_error(bind_text("param q = 1\nrequire line: EA_CG_z <= m + q\n"));
  EXPECT_EQ(m.hint.rfind("declare it: `param m = ...`", 0), 0u) << m.hint;
  // A name with indices still gets the family it resembles.
  EXPECT_EQ(only_error(bind_text("require a: zta[1] < 1\n")).hint, "did you mean 'zeta'?");
  // A column that differs only in case is still suggested.
  EXPECT_EQ(only_error(bind_text("require a: vdv < 1\n")).hint, "did you mean 'VDV'?");
}

TEST(Binder, EachStatementIsBoundOnItsOwn) {
  // A not-a-condition (or a param error) does not hide the errors of the next lines.
  const BindResult r = bind_text(
      "require a: EA_CG_z + 1\nrequire b: (EA_CG_z < 1) + 2 < 3\nparam p = EA_CG_z\nrequire c: EA_CG_z and f[1] < 1\n");
  std::vector<std::string> codes;
  for (const auto& d : r.diagnostics) codes.push_back(d.code);
  EXPECT_EQ(codes, (std::vector<std::string>{"not-a-condition", "type-mismatch", "param-not-constant",
                                             "type-mismatch"}));
}

TEST(Binder, StatementsThatParsedAreBoundDespiteASyntaxError) {
  const grammar::ParseResult p = grammar::parse_rules(
      "param q = 1 +\nrequire a: EA_CG_z < q\nrequire b: EA_CG < 1\nlet = 2\n", "t.req");
  ASSERT_FALSE(p.ok());
  const BindResult r = expr::bind(p, columns());
  EXPECT_FALSE(r.rules);
  std::vector<std::string> codes;
  for (const auto& d : r.diagnostics) codes.push_back(d.code + "@" + std::to_string(d.span.line));
  // q's line failed, so its use is not reported again; EA_CG on line 3 is.
  EXPECT_EQ(codes, (std::vector<std::string>{"rule-syntax@1", "rule-syntax@4", "unknown-name@3"}));
  // A failed require line is no reason to report `no-requirements`.
  const grammar::ParseResult only_bad = grammar::parse_rules("require a: EA_CG_z <=\n", "t.req");
  EXPECT_EQ(expr::bind(only_bad, columns()).diagnostics.size(), 1u);
}

TEST(Binder, LetsAreSubstitutedAndChainsBecomeConjunctions) {
  const BindResult r = bind_text("let e = EA_CG_z - 10\nrequire a: 0 <= e <= 40\n");
  ASSERT_TRUE(r.rules);
  const BoundExpr& c = r.rules->requirements[0].condition;
  EXPECT_EQ(c.op, Op::and_);
  EXPECT_EQ(c.args[0].op, Op::le);
  EXPECT_EQ(c.args[1].op, Op::le);
  EXPECT_EQ(c.args[0].args[1].op, Op::sub);
}

TEST(Binder, FamilyColumnNames) {
  EXPECT_EQ(family_column("Gamma", {5, 1, 5}), "Gamma_RY_TX_RY");
  EXPECT_EQ(family_column("Coupling", {1, 5}), "Coupling_TX_RY");
  EXPECT_EQ(family_column("Impurity", {6}), "Impurity_RZ");
  EXPECT_EQ(family_column("Gamma", {5, 1}), "");
  EXPECT_EQ(family_column("Gamma", {0, 1, 1}), "");
}

}  // namespace
}  // namespace mountscreen::expr
