#include "grammar/parser.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "grammar/print.hpp"
#include "tests/support/files.hpp"

namespace mountscreen::grammar {
namespace {

std::string text_of(const RuleFile& f, const TextSpan& s) {
  return f.text.substr(s.begin, s.end - s.begin);
}

// By value: callers pass temporaries.
Diagnostic only_error(const ParseResult& r) {
  EXPECT_EQ(r.diagnostics.size(), 1u) << render_text(r.diagnostics, r.file.text);
  return r.diagnostics.items().at(0);
}

TEST(ParserRules, SpansOfStatementsNamesOperatorsAndIndices) {
  const std::string src =
      "param m = 1250\n"
      "require line: EA_CG_z <= m * Gamma[5][TX][5] + q  # the line\n";
  const ParseResult r = parse_rules(src, "new.req");
  ASSERT_TRUE(r.ok()) << render_text(r.diagnostics, src);
  ASSERT_EQ(r.file.statements.size(), 2u);
  EXPECT_EQ(r.file.path, "new.req");
  EXPECT_EQ(r.file.text, src);

  const Statement& s = r.file.statements[1];
  EXPECT_EQ(s.kind, StatementKind::require);
  EXPECT_EQ(s.name, "line");
  EXPECT_EQ(text_of(r.file, s.span), "require line: EA_CG_z <= m * Gamma[5][TX][5] + q");
  EXPECT_EQ(s.span.line, 2u);
  EXPECT_EQ(s.span.column, 1u);
  EXPECT_EQ(text_of(r.file, s.name_span), "line");
  EXPECT_EQ(s.name_span.column, 9u);

  const Expr& cmp = s.expr;
  ASSERT_EQ(cmp.kind, ExprKind::compare);
  EXPECT_EQ(text_of(r.file, cmp.span), "EA_CG_z <= m * Gamma[5][TX][5] + q");
  EXPECT_EQ(cmp.span.column, 15u);
  ASSERT_EQ(cmp.ops, std::vector<std::string>{"<="});
  ASSERT_EQ(cmp.op_spans.size(), 1u);
  EXPECT_EQ(cmp.op_spans[0].column, 23u);
  EXPECT_EQ(cmp.op_spans[0].length(), 2u);

  const Expr& sum = cmp.children.at(1);
  ASSERT_EQ(sum.kind, ExprKind::binary);
  EXPECT_EQ(sum.op, "+");
  EXPECT_EQ(text_of(r.file, sum.span), "m * Gamma[5][TX][5] + q");
  const Expr& gamma = sum.children.at(0).children.at(1);
  ASSERT_EQ(gamma.kind, ExprKind::name);
  EXPECT_EQ(gamma.name, "Gamma");
  EXPECT_FALSE(gamma.quoted);
  EXPECT_EQ(text_of(r.file, gamma.span), "Gamma[5][TX][5]");
  EXPECT_EQ(text_of(r.file, gamma.name_span), "Gamma");
  ASSERT_EQ(gamma.indices.size(), 3u);
  EXPECT_FALSE(gamma.indices[0].is_name);
  EXPECT_EQ(gamma.indices[0].number, 5);
  EXPECT_TRUE(gamma.indices[1].is_name);
  EXPECT_EQ(gamma.indices[1].name, "TX");
  EXPECT_EQ(text_of(r.file, gamma.indices[1].span), "TX");
  EXPECT_EQ(gamma.indices[1].span.line, 2u);
}

TEST(ParserRules, QuotedNamesCallsAndUnarySpans) {
  const std::string src = "let d = -abs(\"my odd column\", 2)\n";
  const ParseResult r = parse_rules(src, "x.req");
  ASSERT_TRUE(r.ok());
  const Expr& neg = r.file.statements.at(0).expr;
  ASSERT_EQ(neg.kind, ExprKind::unary);
  EXPECT_EQ(neg.op, "-");
  ASSERT_EQ(neg.op_spans.size(), 1u);
  EXPECT_EQ(neg.op_spans[0].column, 9u);
  const Expr& call = neg.children.at(0);
  ASSERT_EQ(call.kind, ExprKind::call);
  EXPECT_EQ(call.name, "abs");
  EXPECT_EQ(text_of(r.file, call.name_span), "abs");
  EXPECT_EQ(text_of(r.file, call.span), "abs(\"my odd column\", 2)");
  const Expr& q = call.children.at(0);
  EXPECT_TRUE(q.quoted);
  EXPECT_EQ(q.name, "my odd column");
  EXPECT_EQ(text_of(r.file, q.span), "\"my odd column\"");
}

TEST(ParserRules, MetricStatementHoldsANameExpression) {
  const ParseResult r = parse_rules("metric VDV\n", "x.req");
  ASSERT_TRUE(r.ok());
  const Statement& s = r.file.statements.at(0);
  EXPECT_EQ(s.kind, StatementKind::metric);
  EXPECT_EQ(s.name, "VDV");
  EXPECT_EQ(s.expr.kind, ExprKind::name);
  EXPECT_EQ(s.name_span.column, 8u);
}

TEST(ParserRules, CrlfLineEndingsAndNoFinalNewline) {
  const std::string src = "param a = 1\r\nrequire r: x < a\r\n\r\nlet b = 2";
  const ParseResult r = parse_rules(src, "crlf.req");
  ASSERT_TRUE(r.ok()) << render_text(r.diagnostics, src);
  ASSERT_EQ(r.file.statements.size(), 3u);
  EXPECT_EQ(text_of(r.file, r.file.statements[1].span), "require r: x < a");
  EXPECT_EQ(r.file.statements[2].span.line, 4u);
  EXPECT_EQ(to_sexpr(r.file), "(param a 1)\n(require r (< x a))\n(let b 2)\n");
}

TEST(ParserRules, ErrorPositionsAfterCrlf) {
  const ParseResult r = parse_rules("param a = 1\r\nrequire r: x <\r\n", "crlf.req");
  const Diagnostic d = only_error(r);
  EXPECT_EQ(d.span.line, 2u);
  EXPECT_EQ(d.span.column, 15u);
}

TEST(ParserRules, ByteOrderMarkIsSkipped) {
  const ParseResult r = parse_rules("\xEF\xBB\xBFparam a = 1\n", "bom.req");
  ASSERT_TRUE(r.ok()) << render_text(r.diagnostics);
  EXPECT_EQ(r.file.statements.at(0).span.column, 4u);  // columns count bytes
}

TEST(ParserRules, DiagnosticCarriesFileSpanMessageAndHint) {
  const std::string src = "param m = 1\n\nrequire bad: EA_CG_z <=\n";
  const ParseResult r = parse_rules(src, "rules.req");
  const Diagnostic d = only_error(r);
  EXPECT_EQ(d.code, "rule-syntax");
  EXPECT_EQ(d.span.file, "rules.req");
  EXPECT_EQ(d.span.line, 3u);
  EXPECT_EQ(d.span.column, 24u);
  EXPECT_FALSE(d.hint.empty());
  const std::string out = render_text(r.diagnostics, src);
  EXPECT_NE(out.find("rules.req:3:24: error[rule-syntax]: expected an expression after '<='"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("help: "), std::string::npos);
  // The good line is kept.
  EXPECT_EQ(r.file.statements.size(), 1u);
}

TEST(ParserRules, EveryBadLineIsReported) {
  const ParseResult r =
      parse_rules("requir a: x\nparam = 1\nrequire ok: x < 1\nlet y 2\nrequire z: (a\n", "r.req");
  ASSERT_EQ(r.diagnostics.size(), 4u);
  EXPECT_EQ(r.diagnostics.items()[0].span.line, 1u);
  EXPECT_EQ(r.diagnostics.items()[1].span.line, 2u);
  EXPECT_EQ(r.diagnostics.items()[2].span.line, 4u);
  EXPECT_EQ(r.diagnostics.items()[3].span.line, 5u);
  EXPECT_EQ(r.diagnostics.items()[3].code, "rule-unbalanced-parentheses");
  EXPECT_EQ(r.file.statements.size(), 1u);
}

TEST(ParserRules, UnknownStatementSuggestsTheKeyword) {
  const Diagnostic d = only_error(parse_rules("  requir x: y < 1\n", "r.req"));
  EXPECT_EQ(d.code, "rule-unknown-statement");
  EXPECT_EQ(d.span.column, 3u);
  EXPECT_EQ(d.span.length, 6u);
  EXPECT_NE(d.message.find("did you mean 'require'?"), std::string::npos);
  EXPECT_EQ(d.candidates, (std::vector<std::string>{"metric", "param", "let", "require"}));
}

TEST(ParserEncoding, ControlCharactersAreReportedAndTheNextLineParsed) {
  using namespace std::string_literals;
  for (const std::string& bad : {"require r: x\x01 < 1\n"s, "require r: x\0 < 1\n"s,
                                 std::string("require r: x\r < 1\n"), std::string("a\x7F\n")}) {
    const ParseResult r = parse_rules(bad + "param ok = 1\n", "c.req");
    const Diagnostic d = only_error(r);
    EXPECT_EQ(d.code, "rule-control-character") << d.message;
    EXPECT_EQ(d.span.line, 1u);
    EXPECT_EQ(r.file.statements.size(), 1u);
  }
}

TEST(ParserEncoding, InvalidUtf8IsReported) {
  for (const std::string& bad : {std::string("let a = \"\xFF\"\n"),              // never valid
                                 std::string("let a = \"\xC0\xAF\"\n"),          // overlong '/'
                                 std::string("let a = \"\xED\xA0\x80\"\n"),      // surrogate
                                 std::string("let a = \"\xF4\x90\x80\x80\"\n"),  // > U+10FFFF
                                 std::string("let a = \"\xE2\x82\n"),            // truncated
                                 std::string("# comment \x80\n")}) {
    const ParseResult r = parse_rules(bad, "u.req");
    const Diagnostic d = only_error(r);
    EXPECT_EQ(d.code, "rule-invalid-utf8") << d.message;
    EXPECT_NE(d.message.find("0x"), std::string::npos);
  }
}

TEST(ParserEncoding, ValidUtf8InQuotedNamesAndComments) {
  const ParseResult r = parse_rules("let a = \"µm ≤ 𝛼\" # ünïcödé\n", "u.req");
  ASSERT_TRUE(r.ok()) << render_text(r.diagnostics);
  EXPECT_EQ(r.file.statements.at(0).expr.name, "µm ≤ 𝛼");
}

TEST(ParserLimits, FileTooLarge) {
  ParseLimits limits;
  limits.max_file_bytes = 16;
  const ParseResult r = parse_rules("param a = 1\nparam b = 2\n", "big.req", limits);
  const Diagnostic d = only_error(r);
  EXPECT_EQ(d.code, "rule-file-too-large");
  EXPECT_EQ(d.span.file, "big.req");
  EXPECT_TRUE(r.file.statements.empty());
  EXPECT_TRUE(parse_rules(std::string(16, ' '), "ok.req", limits).ok());
}

TEST(ParserLimits, DepthLimitIsExact) {
  ParseLimits limits;
  limits.max_depth = 4;
  EXPECT_TRUE(parse_rules("let a = ((((x))))\n", "d.req", limits).ok());
  EXPECT_EQ(only_error(parse_rules("let a = (((((x)))))\n", "d.req", limits)).code,
            "rule-too-deep");
  EXPECT_TRUE(parse_rules("let a = - - - x\n", "d.req", limits).ok());  // height 4
  EXPECT_EQ(only_error(parse_rules("let a = - - - - x\n", "d.req", limits)).code, "rule-too-deep");
  // A flat chain is a deep tree: ((((a+b)+c)+d)+e) has height 5.
  EXPECT_TRUE(parse_rules("let a = a+b+c+d\n", "d.req", limits).ok());
  const Diagnostic d = only_error(parse_rules("let a = a+b+c+d+e\n", "d.req", limits));
  EXPECT_EQ(d.code, "rule-too-deep");
  EXPECT_EQ(d.span.column, 16u);  // the operator that went too deep
  // A comparison chain is one node, however long.
  EXPECT_TRUE(parse_rules("require r: a < b < c < d < e < f < g\n", "d.req", limits).ok());
}

TEST(ParserLimits, HostileNestingNeverExhaustsTheStack) {
  const std::size_t n = 100000;
  for (const std::string& body : {std::string(n, '('), std::string(n, '-'), std::string(n, '+'),
                                  [&] {
                                    std::string s;
                                    for (std::size_t i = 0; i < n; ++i) s += "not ";
                                    return s;
                                  }(),
                                  [&] {
                                    std::string s;
                                    for (std::size_t i = 0; i < n; ++i) s += "f(";
                                    return s;
                                  }(),
                                  [&] {
                                    std::string s = "x";
                                    for (std::size_t i = 0; i < n; ++i) s += "^x";
                                    return s;
                                  }(),
                                  [&] {
                                    std::string s = "x";
                                    for (std::size_t i = 0; i < n; ++i) s += "+x";
                                    return s;
                                  }(),
                                  [&] {
                                    std::string s = "x";
                                    for (std::size_t i = 0; i < n; ++i) s += " and x";
                                    return s;
                                  }()}) {
    const ParseResult r = parse_rules("require r: " + body + "x\n", "deep.req");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.diagnostics.items().at(0).code, "rule-too-deep") << body.substr(0, 10);
  }
}

TEST(ParserLimits, NameTooLong) {
  ParseLimits limits;
  limits.max_name_length = 8;
  const std::string ok = "abcdefgh";
  const std::string bad = "abcdefghi";
  EXPECT_TRUE(
      parse_rules("let " + ok + " = " + ok + "[" + ok + "] + \"" + ok + "\"\n", "n.req", limits)
          .ok());
  for (const std::string& src :
       {"let " + bad + " = 1\n", "require " + bad + ": x < 1\n", "let a = " + bad + "\n",
        "let a = \"" + bad + "\"\n", "let a = f[" + bad + "]\n", "let a = " + bad + "(1)\n",
        "metric " + bad + "\n"}) {
    const Diagnostic d = only_error(parse_rules(src, "n.req", limits));
    EXPECT_EQ(d.code, "rule-name-too-long") << src;
    EXPECT_NE(d.message.find("is 9 bytes long"), std::string::npos) << d.message;
  }
}

TEST(ParserFile, ReadsAFile) {
  const fixtures::TempDir tmp("parser");
  const auto path = tmp.path() / "rules.req";
  {
    std::ofstream out(path, std::ios::binary);
    out << "metric VDV\nrequire ea: EA_CG_z <= 60\n";
  }
  const ParseResult r = parse_rule_file(path.string());
  ASSERT_TRUE(r.ok()) << render_text(r.diagnostics);
  EXPECT_EQ(r.file.path, path.string());
  EXPECT_EQ(r.file.statements.size(), 2u);

  ParseLimits limits;
  limits.max_file_bytes = 10;
  EXPECT_EQ(only_error(parse_rule_file(path.string(), limits)).code, "rule-file-too-large");
}

TEST(ParserFile, UnreadableFile) {
  for (const std::string& path : {std::string("/nonexistent/dir/rules.req"),
                                  std::filesystem::temp_directory_path().string()}) {
    const ParseResult r = parse_rule_file(path);
    const Diagnostic d = only_error(r);
    EXPECT_EQ(d.code, "rule-file-unreadable") << path;
    EXPECT_EQ(d.span.file, path);
    EXPECT_FALSE(d.hint.empty());
  }
}

// The error catalogue cannot rot: every code the parser can emit is documented.
TEST(ParserDocs, EveryErrorCodeIsInTheCatalogue) {
  const auto read = [](const std::string& rel) {
    std::ifstream in(std::filesystem::path(MOUNTSCREEN_SOURCE_DIR) / rel);
    std::ostringstream buf;
    buf << in.rdbuf();
    return buf.str();
  };
  const std::string source = read("grammar/parser.cpp");
  const std::string catalogue = read("docs/errors.md");
  ASSERT_FALSE(source.empty());
  ASSERT_FALSE(catalogue.empty());
  const std::regex code("\"(rule-[a-z0-9-]+)\"");
  std::size_t n = 0;
  for (auto it = std::sregex_iterator(source.begin(), source.end(), code);
       it != std::sregex_iterator(); ++it, ++n) {
    const std::string c = (*it)[1].str();
    EXPECT_NE(catalogue.find("| `" + c + "` |"), std::string::npos) << c << " is not documented";
  }
  EXPECT_GE(n, 12u);
}

// The shipped rule file that the docs walk through is quoted as it is, so the two
// cannot drift apart (and it parses).
TEST(ParserDocs, ShippedNewRuleIsQuotedVerbatim) {
  const auto read = [](const std::string& rel) {
    std::ifstream in(std::filesystem::path(MOUNTSCREEN_SOURCE_DIR) / rel);
    std::ostringstream buf;
    buf << in.rdbuf();
    return buf.str();
  };
  const std::string rules = read("rules/new.req");
  ASSERT_FALSE(rules.empty());
  EXPECT_TRUE(parse_rules(rules, "new.req").ok());
  for (const char* doc : {"docs/rule-language.md", "docs/physics.md"}) {
    EXPECT_NE(read(doc).find("```\n" + rules + "```"), std::string::npos)
        << doc << " does not quote rules/new.req as it is";
  }
}

// Every input the fuzzer ever crashed on (tests/grammar/crashes/) and every seed it
// starts from (tests/fuzz/corpus/rules/) must parse without crashing. A missing folder,
// or no input at all, is a failure: a replay of nothing would pass whatever the parser does.
TEST(ParserCrashes, ReplayFuzzerFindings) {
  const std::filesystem::path root(MOUNTSCREEN_SOURCE_DIR);
  std::size_t seeds = 0, findings = 0;
  for (const auto& [dir, n] : {std::pair{root / "tests" / "fuzz" / "corpus" / "rules", &seeds},
                               std::pair{root / "tests" / "grammar" / "crashes", &findings}}) {
    ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir << " is missing";
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (!entry.is_regular_file() || entry.path().filename() == "README.md") continue;
      const std::string data = fixtures::read_file(entry.path());
      const ParseResult r = parse_rules(data, entry.path().filename().string());
      (void)to_sexpr(r.file);
      (void)render_text(r.diagnostics, r.file.text);
      ++*n;
    }
  }
  EXPECT_GE(seeds, 10u) << "the fuzzer's seed corpus tests/fuzz/corpus/rules/ is (nearly) empty";
  SUCCEED() << seeds << " seeds and " << findings << " findings replayed";
}

}  // namespace
}  // namespace mountscreen::grammar
