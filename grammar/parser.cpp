// The rule-file parser: a PEGTL grammar (the only PEGTL user in the project), a parse
// tree of the selected rules, and a conversion of that tree into the AST.
//
// Shape of the implementation, and why:
//  - The file is split into lines here, not in the grammar: statements are one per
//    line, so parsing each line on its own gives error recovery for free (a bad line
//    is reported and skipped) and keeps every failure local.
//  - Whitespace is consumed *before* operators, never after a node, so the span of
//    every parse-tree node ends exactly at its last token.
//  - Errors are raised at the point of commitment (`expect<Rule, Error>`): each Error
//    type describes itself from the input position, so messages can say what was
//    expected, after what, and what was found instead.
//  - Recursion depth is counted by a guard rule (`nested`) inside every rule that can
//    nest (parentheses, calls, unary signs, `not`, the exponent of `^`) and the parse
//    stops at the limit, so hostile input cannot exhaust the stack. The AST is checked
//    again (left-folded chains such as a+b+c+... are deep trees) while it is built.
#include "grammar/parser.hpp"

#include <tao/pegtl.hpp>
#include <tao/pegtl/contrib/parse_tree.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "engine/diag/suggest.hpp"

namespace mountscreen::grammar {
namespace {

namespace pegtl = tao::pegtl;

// ---------------------------------------------------------------------------------
// Failures and the state the error hooks read

// A syntax problem at a position of the current line. Thrown from inside the parse
// (PEGTL unwinds cleanly) and turned into a Diagnostic by to_diagnostic().
struct Failure {
  std::string code;
  std::string message;
  std::string hint;
  const char* at = nullptr;
  std::size_t length = 1;
};

struct ParseState {
  const char* line_begin = nullptr;
  const char* line_end = nullptr;
  int max_depth = 64;
  int depth = 0;
  std::vector<const char*> open;  // where the body of each open nesting level starts
};

bool is_name_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_name_char(char c) { return is_name_start(c) || (c >= '0' && c <= '9'); }

const std::array<std::string, 7> kKeywords = {"metric", "param", "let", "require",
                                              "and",    "or",    "not"};
const std::array<std::string, 4> kStatementKeywords = {"metric", "param", "let", "require"};

bool is_keyword(std::string_view w) {
  return std::find(kKeywords.begin(), kKeywords.end(), w) != kKeywords.end();
}

// The token that starts at `at`, for "found X" messages: a word, an operator, or one
// (whole UTF-8) character. Empty at the end of the line.
std::string_view token_at(const char* at, const char* end) {
  if (at >= end) return {};
  const char* p = at;
  if (is_name_char(*p)) {
    while (p < end && is_name_char(*p)) ++p;
  } else if (static_cast<unsigned char>(*p) >= 0x80) {
    // Lines are validated as UTF-8 before parsing, so the continuation bytes exist.
    ++p;
    while (p < end && (static_cast<unsigned char>(*p) & 0xC0) == 0x80) ++p;
  } else if (std::string_view("<>=!").find(*p) != std::string_view::npos) {
    ++p;
    if (p < end && *p == '=') ++p;
  } else {
    ++p;
  }
  return {at, static_cast<std::size_t>(p - at)};
}

std::string found(const char* at, const char* end) {
  while (at < end && (*at == ' ' || *at == '\t')) ++at;
  const std::string_view t = token_at(at, end);
  if (t.empty()) return "the end of the line";
  if (is_keyword(t)) return fmt::format("the reserved word '{}'", t);
  return fmt::format("'{}'", t);
}

// The token that ends just before `at` (skipping blanks), e.g. the operator an
// operand was expected after.
std::string_view token_before(const char* at, const char* begin) {
  const char* e = at;
  while (e > begin && (e[-1] == ' ' || e[-1] == '\t')) --e;
  const char* b = e;
  if (b > begin && is_name_char(b[-1])) {
    while (b > begin && is_name_char(b[-1])) --b;
  } else if (b > begin) {
    --b;
    if (*b == '=' && b > begin && std::string_view("<>=!").find(b[-1]) != std::string_view::npos) {
      --b;
    }
  }
  return {b, static_cast<std::size_t>(e - b)};
}

std::size_t token_length(const char* at, const char* end) {
  return std::max<std::size_t>(1, token_at(at, end).size());
}

const char* const kReservedHint =
    "metric, param, let, require, and, or and not are reserved words; a column with such "
    "a name can be written quoted, e.g. \"not\"";

// A name was expected at `at`: the failure is about a reserved word when one is there.
Failure name_expected(const char* at, const ParseState& ps, std::string message, std::string hint,
                      std::string_view what) {
  const std::string_view t = token_at(at, ps.line_end);
  if (is_keyword(t)) {
    return {"rule-reserved-word",
            fmt::format("'{}' is a reserved word and cannot be used as {}", t, what), kReservedHint,
            at, t.size()};
  }
  return {"rule-syntax", fmt::format("{}, found {}", message, found(at, ps.line_end)),
          std::move(hint), at, token_length(at, ps.line_end)};
}

// Characters (not bytes) in `s`, for the width of a caret underline.
std::size_t utf8_width(std::string_view s) {
  return static_cast<std::size_t>(std::count_if(
      s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

// An operator of another language where an operator may follow an operand: the
// Unicode comparison signs, `=<` / `=>` and C's `&&` / `||` get the spelling to use.
std::optional<Failure> foreign_operator(const char* at, const ParseState& ps) {
  while (at < ps.line_end && (*at == ' ' || *at == '\t')) ++at;
  const std::string_view rest(at, static_cast<std::size_t>(ps.line_end - at));
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 9> kForeign = {{
      {"\u2264", "<="}, {"\u2265", ">="}, {"\u2260", "!="}, {"=<", "<="}, {"=>", ">="},
      {"&&", "and"},  {"||", "or"},   {"&", "and"},   {"|", "or"}}};
  for (const auto& [written, ours] : kForeign) {
    if (!rest.starts_with(written)) continue;
    const bool logical = ours == "and" || ours == "or";
    return Failure{"rule-syntax",
                   fmt::format("'{}' is not an operator of the rule language: write `{}`", written,
                               ours),
                   logical ? "conditions combine with and, or, not"
                           : "comparisons are written < <= > >= == !=",
                   at, utf8_width(written)};
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------
// Error types: each describes the failure at the position where it was raised.
// They derive from pegtl::failure only so that PEGTL treats them as rules.

struct e_operand : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    const std::string_view before = token_before(at, ps.line_begin);
    const std::string_view t = token_at(at, ps.line_end);
    const std::string msg = fmt::format("expected an expression after '{}'", before);
    if (is_keyword(t)) {
      return {"rule-reserved-word", fmt::format("{}, found the reserved word '{}'", msg, t),
              t == "not" ? "'not' applies to a whole comparison; write it in parentheses, e.g. "
                           "a and (not b < c)"
                         : kReservedHint,
              at, t.size()};
    }
    return {"rule-syntax", fmt::format("{}, found {}", msg, found(at, ps.line_end)),
            "an expression is a number, a name, a call such as abs(x), or an expression in "
            "parentheses",
            at, token_length(at, ps.line_end)};
  }
};

// The '(' of the innermost open group: the guard recorded where its body starts.
const char* open_paren(const ParseState& ps) {
  const char* p = ps.open.empty() ? ps.line_begin + 1 : ps.open.back();
  while (p > ps.line_begin + 1 && p[-1] != '(') --p;
  return p - 1;
}

struct e_close_paren : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    if (auto f = foreign_operator(at, ps)) return *f;
    const auto col = open_paren(ps) - ps.line_begin + 1;
    if (at >= ps.line_end) {
      return {
          "rule-unbalanced-parentheses",
          fmt::format("unbalanced '(' at column {}: expected ')' before the end of the line", col),
          "add the missing ')' or remove the '('", at, 1};
    }
    return {"rule-syntax",
            fmt::format("expected ')' to close the '(' at column {}, found {}", col,
                        found(at, ps.line_end)),
            "an operator or the ')' is missing", at, token_length(at, ps.line_end)};
  }
};

struct e_close_call : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    if (auto f = foreign_operator(at, ps)) return *f;
    const std::string_view fn = token_before(open_paren(ps), ps.line_begin);
    if (at >= ps.line_end) {
      return {"rule-unbalanced-parentheses",
              fmt::format("unbalanced '(' in the call to '{}': expected ')' before the end of the "
                          "line",
                          fn),
              "add the missing ')'", at, 1};
    }
    return {"rule-syntax",
            fmt::format("expected ',' or ')' in the call to '{}', found {}", fn,
                        found(at, ps.line_end)),
            "arguments are separated by commas, e.g. max(a, b)", at, token_length(at, ps.line_end)};
  }
};

struct e_argument : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    return {"rule-syntax",
            fmt::format("expected an argument after ',', found {}", found(at, ps.line_end)),
            "remove the extra ',' or add the missing argument", at, token_length(at, ps.line_end)};
  }
};

struct e_index : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    return name_expected(at, ps, "expected an index after '['",
                         "an index is a positive integer or a DOF name (TX TY TZ RX RY RZ), "
                         "written literally: Gamma[5][1][5], Coupling[TX][RY]",
                         "an index");
  }
};

struct e_close_bracket : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    return {"rule-syntax",
            fmt::format("expected ']' after the index, found {}", found(at, ps.line_end)),
            "each index has its own brackets: Gamma[5][1][5]", at, token_length(at, ps.line_end)};
  }
};

struct e_unterminated : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    const char* quote = at;
    while (quote > ps.line_begin && *quote != '"') --quote;
    return {"rule-unterminated-quote", "unterminated quoted name",
            "close the name with '\"' on the same line", quote, 1};
  }
};

struct e_fraction : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    return {
        "rule-syntax",
        fmt::format("expected digits after the decimal point, found {}", found(at, ps.line_end)),
        "write 1.0 or 1, not 1.", at, token_length(at, ps.line_end)};
  }
};

struct e_exponent : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    return {"rule-syntax",
            fmt::format("expected digits in the exponent of the number, found {}",
                        found(at, ps.line_end)),
            "an exponent is written 1e-3 or 2.5E+4", at, token_length(at, ps.line_end)};
  }
};

struct e_metric_name : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    return name_expected(at, ps, "expected a column name after 'metric'", "write e.g. metric VDV",
                         "a metric name");
  }
};

template <bool Let>
struct e_decl_name : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    return name_expected(at, ps,
                         Let ? "expected a name after 'let'" : "expected a name after 'param'",
                         Let ? "write 'let NAME = EXPRESSION'" : "write 'param NAME = VALUE'",
                         Let ? "a let name" : "a param name");
  }
};

template <bool Let>
struct e_equals : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    const std::string_view name = token_before(at, ps.line_begin);
    return {"rule-syntax",
            fmt::format("expected '=' after the {} name '{}', found {}", Let ? "let" : "param",
                        name, found(at, ps.line_end)),
            Let ? fmt::format("write 'let {} = EXPRESSION'", name)
                : fmt::format("write 'param {} = VALUE'", name),
            at, token_length(at, ps.line_end)};
  }
};

struct e_label : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    return name_expected(at, ps, "expected a requirement label after 'require'",
                         "write 'require LABEL: CONDITION', e.g. require ea: EA_CG_z <= 60",
                         "a requirement label");
  }
};

struct e_colon : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    return {
        "rule-syntax",
        fmt::format("expected ':' after the requirement label, found {}", found(at, ps.line_end)),
        "write 'require LABEL: CONDITION', e.g. require ea: EA_CG_z <= 60", at,
        token_length(at, ps.line_end)};
  }
};

struct e_statement : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    const std::string_view t = token_at(at, ps.line_end);
    const char* const hint = "a statement starts with metric, param, let or require";
    if (t.empty() || !is_name_start(t.front())) {
      return {"rule-unknown-statement",
              fmt::format("expected a statement, found {}", found(at, ps.line_end)), hint, at,
              token_length(at, ps.line_end)};
    }
    Failure f{"rule-unknown-statement", fmt::format("unknown statement '{}'", t), hint, at,
              t.size()};
    if (const auto m = closest_match(t, kStatementKeywords)) {
      f.message += fmt::format(" \u2014 did you mean '{}'?", *m);
      return f;
    }
    const char* next = t.data() + t.size();
    while (next < ps.line_end && (*next == ' ' || *next == '\t')) ++next;
    if (next < ps.line_end && *next == ':') {
      f.hint = fmt::format("a requirement is written 'require {}: CONDITION'", t);
    } else if (next < ps.line_end && next[0] == '=' &&
               (next + 1 == ps.line_end || next[1] != '=')) {
      f.hint = fmt::format("declare it with 'param {0} = VALUE' or 'let {0} = EXPRESSION'", t);
    } else if (next < ps.line_end &&
               std::string_view("<>=!+-*/^([").find(*next) != std::string_view::npos) {
      f.message = fmt::format("expected a statement, found the expression '{}'",
                              std::string_view(at, static_cast<std::size_t>(ps.line_end - at)));
      f.hint = "a condition is written 'require LABEL: CONDITION'";
      f.length = static_cast<std::size_t>(ps.line_end - at);
    }
    return f;
  }
};

struct e_trailing : pegtl::failure {
  static Failure describe(const char* at, const ParseState& ps) {
    if (auto f = foreign_operator(at, ps)) return *f;
    const std::string_view t = token_at(at, ps.line_end);
    if (t == ")") {
      return {"rule-unbalanced-parentheses", "unbalanced ')': there is no '(' to close",
              "remove the ')' or add the missing '('", at, 1};
    }
    if (t == "=") {
      return {"rule-syntax", "unexpected '=' after the end of the statement",
              "compare with '==', or declare a value with 'param' or 'let'", at, 1};
    }
    if (at > ps.line_begin && (is_name_char(at[-1]) || at[-1] == '.') && is_name_start(*at)) {
      return {"rule-syntax", fmt::format("unexpected '{}' right after a number", t),
              "write a product with '*': 2*x, not 2x", at, t.size()};
    }
    return {"rule-syntax",
            fmt::format("unexpected {} after the end of the statement", found(at, ps.line_end)),
            "one statement per line; an operator may be missing, and comments start with '#'", at,
            t.size()};
  }
};

// ---------------------------------------------------------------------------------
// The grammar (see the comment in ast.hpp)

using pegtl::digit;
using pegtl::eof;
using pegtl::not_at;
using pegtl::not_one;
using pegtl::one;
using pegtl::opt;
using pegtl::plus;
using pegtl::ranges;
using pegtl::seq;
using pegtl::sor;
using pegtl::star;
using pegtl::string;

// The depth guard: wraps the part of a nesting rule that follows its commitment point
// (after '(' or an operator), so that speculative attempts such as trying `call` on a
// plain name never count. It is a rule rather than a control hook because the parse
// tree's control does not forward start/failure of unselected rules.
template <typename Rule>
struct nested {
  using rule_t = nested;
  using subs_t = pegtl::type_list<Rule>;

  template <pegtl::apply_mode A, pegtl::rewind_mode M, template <typename...> class Action,
            template <typename...> class Control, typename ParseInput, typename... States>
  [[nodiscard]] static bool match(ParseInput& in, ParseState& ps, States&&... st) {
    if (ps.depth >= ps.max_depth) {
      // Point at what opened the level: the '(', the sign, 'not' or '^'.
      const std::string_view opener = token_before(in.current(), ps.line_begin);
      throw Failure{
          "rule-too-deep",
          fmt::format("the expression is nested too deeply (more than {} levels)", ps.max_depth),
          "split it with 'let' statements", opener.data(), std::max<std::size_t>(1, opener.size())};
    }
    ++ps.depth;
    ps.open.push_back(in.current());
    const bool ok = pegtl::match<Rule, A, M, Action, Control>(in, ps, st...);
    // Failures propagate as exceptions that end the line's parse, so no unwinding of
    // the counters is needed on that path.
    ps.open.pop_back();
    --ps.depth;
    return ok;
  }
};

template <typename Rule, typename Error>
struct expect : sor<Rule, pegtl::raise<Error>> {};

struct ws : star<one<' ', '\t'>> {};
struct name_start : ranges<'a', 'z', 'A', 'Z', '_'> {};
struct name_char : ranges<'a', 'z', 'A', 'Z', '0', '9', '_'> {};
struct identifier : seq<name_start, star<name_char>> {};
template <typename Word>
struct keyword : seq<Word, not_at<name_char>> {};

struct kw_metric : keyword<TAO_PEGTL_STRING("metric")> {};
struct kw_param : keyword<TAO_PEGTL_STRING("param")> {};
struct kw_let : keyword<TAO_PEGTL_STRING("let")> {};
struct kw_require : keyword<TAO_PEGTL_STRING("require")> {};
struct op_and : keyword<TAO_PEGTL_STRING("and")> {};
struct op_or : keyword<TAO_PEGTL_STRING("or")> {};
struct op_not : keyword<TAO_PEGTL_STRING("not")> {};
struct any_keyword : sor<kw_metric, kw_param, kw_let, kw_require, op_and, op_or, op_not> {};
struct name : seq<not_at<any_keyword>, identifier> {};

struct plain_name : name {};
struct func_name : name {};
struct index_name : name {};
struct decl_name : name {};
struct label : name {};

struct digits : plus<digit> {};
struct fraction : seq<one<'.'>, expect<digits, e_fraction>> {};
struct exponent : seq<one<'e', 'E'>, opt<one<'+', '-'>>, expect<digits, e_exponent>> {};
struct number : seq<sor<seq<digits, opt<fraction>>, seq<one<'.'>, digits>>, opt<exponent>> {};

struct quoted_name
    : seq<one<'"'>, star<not_one<'"', '\r', '\n'>>, expect<one<'"'>, e_unterminated>> {};

struct index_int : digits {};
struct index : seq<one<'['>, ws, expect<sor<index_int, index_name>, e_index>, ws,
                   expect<one<']'>, e_close_bracket>> {};
struct name_ref : seq<plain_name, star<ws, index>> {};

struct expr;
struct args : seq<expr, star<ws, one<','>, ws, expect<expr, e_argument>>> {};
struct call
    : seq<func_name, ws, one<'('>, nested<seq<ws, opt<args>, ws, expect<one<')'>, e_close_call>>>> {
};
struct paren
    : seq<one<'('>, nested<seq<ws, expect<expr, e_operand>, ws, expect<one<')'>, e_close_paren>>>> {
};
struct primary : sor<number, call, name_ref, quoted_name, paren> {};

struct unary;
struct op_pow : one<'^'> {};
struct pow_tail : seq<ws, op_pow, ws, nested<expect<unary, e_operand>>> {};
struct power : seq<primary, opt<pow_tail>> {};
struct op_sign : one<'-', '+'> {};
struct unary_app : seq<op_sign, ws, nested<expect<unary, e_operand>>> {};
struct unary : sor<unary_app, power> {};
struct op_mul : one<'*', '/'> {};
struct product : seq<unary, star<ws, op_mul, ws, expect<unary, e_operand>>> {};
struct op_add : one<'+', '-'> {};
struct sum : seq<product, star<ws, op_add, ws, expect<product, e_operand>>> {};
struct op_cmp : sor<string<'<', '='>, string<'>', '='>, string<'=', '='>, string<'!', '='>,
                    one<'<'>, one<'>'>> {};
struct comparison : seq<sum, star<ws, op_cmp, ws, expect<sum, e_operand>>> {};
struct not_expr;
struct not_app : seq<op_not, ws, nested<expect<not_expr, e_operand>>> {};
struct not_expr : sor<not_app, comparison> {};
struct and_expr : seq<not_expr, star<ws, op_and, ws, expect<not_expr, e_operand>>> {};
struct or_expr : seq<and_expr, star<ws, op_or, ws, expect<and_expr, e_operand>>> {};
struct expr : seq<or_expr> {};  // contains (not derives from) or_expr, so or_expr gets its node

struct metric_stmt : seq<kw_metric, ws, expect<sor<plain_name, quoted_name>, e_metric_name>> {};
struct param_stmt : seq<kw_param, ws, expect<decl_name, e_decl_name<false>>, ws,
                        expect<one<'='>, e_equals<false>>, ws, expect<expr, e_operand>> {};
struct let_stmt : seq<kw_let, ws, expect<decl_name, e_decl_name<true>>, ws,
                      expect<one<'='>, e_equals<true>>, ws, expect<expr, e_operand>> {};
struct require_stmt : seq<kw_require, ws, expect<label, e_label>, ws, expect<one<':'>, e_colon>, ws,
                          expect<expr, e_operand>> {};
struct statement : sor<metric_stmt, param_stmt, let_stmt, require_stmt, pegtl::raise<e_statement>> {
};
struct comment : seq<one<'#'>, star<pegtl::any>> {};
// One line, without its terminator.
struct line
    : seq<ws, sor<eof, comment, seq<statement, ws, opt<comment>, expect<eof, e_trailing>>>> {};

template <typename Rule>
using selector = pegtl::parse_tree::selector<
    Rule, pegtl::parse_tree::store_content::on<
              metric_stmt, param_stmt, let_stmt, require_stmt, plain_name, func_name, index_name,
              decl_name, label, number, quoted_name, index_int, name_ref, call, paren, op_pow,
              power, op_sign, unary_app, op_mul, product, op_add, sum, op_cmp, comparison, op_not,
              not_app, op_and, and_expr, op_or, or_expr>>;

template <typename Rule>
struct control : pegtl::normal<Rule> {
  template <typename Input>
  [[noreturn]] static void raise(const Input& in, ParseState& ps) {
    if constexpr (requires { Rule::describe(in.current(), ps); }) {
      throw Rule::describe(in.current(), ps);
    } else {
      throw Failure{"rule-syntax", "syntax error", {}, in.current(), 1};
    }
  }
};

// ---------------------------------------------------------------------------------
// Parse tree -> AST

using Node = pegtl::parse_tree::node;

class Converter {
 public:
  Converter(std::string_view text, std::uint32_t line, const char* line_begin,
            const ParseLimits& limits)
      : text_(text), line_(line), line_begin_(line_begin), limits_(limits) {}

  TextSpan span(const char* b, const char* e) const {
    TextSpan s;
    s.begin = static_cast<std::uint32_t>(b - text_.data());
    s.end = static_cast<std::uint32_t>(e - text_.data());
    s.line = line_;
    s.column = static_cast<std::uint32_t>(b - line_begin_ + 1);
    return s;
  }
  TextSpan span(const Node& n) const { return span(n.m_begin.data, n.m_end.data); }

  Statement statement(const Node& n) {
    Statement s;
    s.span = span(n);
    if (n.is_type<metric_stmt>()) {
      s.kind = StatementKind::metric;
      s.expr = expr(*n.children.at(0)).e;
      s.name = s.expr.name;
      s.name_span = s.expr.name_span;
      return s;
    }
    s.kind = n.is_type<param_stmt>() ? StatementKind::param
             : n.is_type<let_stmt>() ? StatementKind::let
                                     : StatementKind::require;
    const Node& nm = *n.children.at(0);
    s.name = checked_name(nm.string_view(), nm.m_begin.data);
    s.name_span = span(nm);
    s.expr = expr(*n.children.at(1)).e;
    return s;
  }

 private:
  struct Built {
    Expr e;
    int height = 1;  // of the tree: the depth later recursive passes will reach
  };

  std::string checked_name(std::string_view nm, const char* at) const {
    if (nm.size() > limits_.max_name_length) {
      throw Failure{"rule-name-too-long",
                    fmt::format("this name is {} bytes long; the limit is {}", nm.size(),
                                limits_.max_name_length),
                    "use a shorter name", at, nm.size()};
    }
    return std::string(nm);
  }

  void check_height(int height, const Node& n) const {
    if (height > limits_.max_depth) {
      throw Failure{"rule-too-deep",
                    fmt::format("the expression is nested too deeply (more than {} levels)",
                                limits_.max_depth),
                    "split it with 'let' statements", n.m_begin.data, 1};
    }
  }

  // Left-associative chain: children c0 op c1 op c2 ... -> ((c0 op c1) op c2) ...
  Built left_fold(const Node& n, const std::string& op) {
    Built acc = expr(*n.children.at(0));
    for (std::size_t i = 1; i + 1 < n.children.size(); i += 2) {
      Built rhs = expr(*n.children[i + 1]);
      const Node& opn = *n.children[i];
      Built b;
      b.e.kind = ExprKind::binary;
      b.e.op = op.empty() ? opn.string() : op;
      b.e.op_spans.push_back(span(opn));
      b.e.span = span(n.m_begin.data, n.children[i + 1]->m_end.data);
      b.height = std::max(acc.height, rhs.height) + 1;
      check_height(b.height, opn);
      b.e.children.push_back(std::move(acc.e));
      b.e.children.push_back(std::move(rhs.e));
      acc = std::move(b);
    }
    return acc;
  }

  Built prefix(const Node& n, std::string op) {
    Built inner = expr(*n.children.at(1));
    Built b;
    b.e.kind = ExprKind::unary;
    b.e.op = std::move(op);
    b.e.op_spans.push_back(span(*n.children[0]));
    b.e.span = span(n);
    b.height = inner.height + 1;
    check_height(b.height, n);
    b.e.children.push_back(std::move(inner.e));
    return b;
  }

  Built number_node(const Node& n) {
    const std::string_view t = n.string_view();
    Built b;
    b.e.kind = ExprKind::number;
    b.e.span = span(n);
    double v = 0.0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec == std::errc::result_out_of_range) {
      // from_chars reports underflow and overflow alike; only overflow is an error
      // (1e-400 is a fine way to write 0).
      v = std::strtod(std::string(t).c_str(), nullptr);
    }
    if (!std::isfinite(v)) {
      throw Failure{"rule-number-out-of-range",
                    fmt::format("the number {} is too large for a double", t),
                    "the largest finite value is about 1.8e308", n.m_begin.data, t.size()};
    }
    b.e.number = v;
    return b;
  }

  Built name_node(const Node& n) {
    Built b;
    b.e.kind = ExprKind::name;
    b.e.span = span(n);
    if (n.is_type<quoted_name>()) {
      const std::string_view t = n.string_view();
      const std::string_view inner = t.substr(1, t.size() - 2);
      if (inner.empty()) {
        throw Failure{"rule-syntax", "empty quoted name",
                      "write the column's name between the quotes", n.m_begin.data, 2};
      }
      b.e.quoted = true;
      b.e.name = checked_name(inner, n.m_begin.data);
      b.e.name_span = span(n);
      return b;
    }
    // name_ref or a bare plain_name (metric)
    const Node& nm = n.is_type<name_ref>() ? *n.children.at(0) : n;
    b.e.name = checked_name(nm.string_view(), nm.m_begin.data);
    b.e.name_span = span(nm);
    if (n.is_type<name_ref>()) {
      for (std::size_t i = 1; i < n.children.size(); ++i) {
        const Node& ix = *n.children[i];
        IndexArg a;
        a.span = span(ix);
        const std::string_view t = ix.string_view();
        if (ix.is_type<index_name>()) {
          a.is_name = true;
          a.name = checked_name(t, ix.m_begin.data);
        } else {
          const auto r = std::from_chars(t.data(), t.data() + t.size(), a.number);
          if (r.ec != std::errc()) {
            throw Failure{"rule-number-out-of-range", fmt::format("the index {} is too large", t),
                          "indices are small: 1 to 6", ix.m_begin.data, t.size()};
          }
        }
        b.e.indices.push_back(std::move(a));
      }
    }
    return b;
  }

  Built expr(const Node& n) {
    if (n.is_type<number>()) return number_node(n);
    if (n.is_type<name_ref>() || n.is_type<quoted_name>() || n.is_type<plain_name>()) {
      return name_node(n);
    }
    if (n.is_type<paren>()) return expr(*n.children.at(0));
    if (n.is_type<call>()) {
      Built b;
      b.e.kind = ExprKind::call;
      b.e.span = span(n);
      const Node& fn = *n.children.at(0);
      b.e.name = checked_name(fn.string_view(), fn.m_begin.data);
      b.e.name_span = span(fn);
      for (std::size_t i = 1; i < n.children.size(); ++i) {
        Built a = expr(*n.children[i]);
        b.height = std::max(b.height, a.height + 1);
        b.e.children.push_back(std::move(a.e));
      }
      check_height(b.height, n);
      return b;
    }
    if (n.is_type<unary_app>()) return prefix(n, n.children.at(0)->string());
    if (n.is_type<not_app>()) return prefix(n, "not");
    if (n.children.size() == 1) return expr(*n.children[0]);  // a level with no operator
    if (n.is_type<power>()) {
      // power := primary pow_tail; pow_tail is not selected, so its op and operand
      // are children here: primary '^' unary.
      return left_fold(n, "^");
    }
    if (n.is_type<product>() || n.is_type<sum>()) return left_fold(n, "");
    if (n.is_type<and_expr>()) return left_fold(n, "and");
    if (n.is_type<or_expr>()) return left_fold(n, "or");
    if (n.is_type<comparison>()) {
      Built b;
      b.e.kind = ExprKind::compare;
      b.e.span = span(n);
      for (std::size_t i = 0; i < n.children.size(); ++i) {
        const Node& c = *n.children[i];
        if (i % 2 == 1) {
          b.e.ops.push_back(c.string());
          b.e.op_spans.push_back(span(c));
        } else {
          Built operand = expr(c);
          b.height = std::max(b.height, operand.height + 1);
          b.e.children.push_back(std::move(operand.e));
        }
      }
      check_height(b.height, n);
      return b;
    }
    throw Failure{"rule-syntax", "syntax error", {}, n.m_begin.data, 1};
  }

  std::string_view text_;
  std::uint32_t line_;
  const char* line_begin_;
  const ParseLimits& limits_;
};

// ---------------------------------------------------------------------------------
// Encoding checks, done before the grammar sees a line so that the grammar only ever
// deals with valid UTF-8 and no control characters.

// Length of the valid UTF-8 sequence at p, or 0 (overlong forms, surrogates and code
// points above U+10FFFF are invalid).
std::size_t utf8_sequence(const unsigned char* p, const unsigned char* end) {
  const unsigned char c = p[0];
  std::size_t n = 0;
  std::uint32_t cp = 0;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
    cp = c & 0x1Fu;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    cp = c & 0x0Fu;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    cp = c & 0x07u;
  } else {
    return 0;
  }
  if (static_cast<std::size_t>(end - p) < n) return 0;
  for (std::size_t i = 1; i < n; ++i) {
    if ((p[i] & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (p[i] & 0x3Fu);
  }
  if ((n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000) || cp > 0x10FFFF ||
      (cp >= 0xD800 && cp <= 0xDFFF)) {
    return 0;
  }
  return n;
}

// The first encoding problem of a line, if any.
std::optional<Failure> check_encoding(const char* b, const char* e) {
  const auto* p = reinterpret_cast<const unsigned char*>(b);
  const auto* end = reinterpret_cast<const unsigned char*>(e);
  while (p < end) {
    const unsigned char c = *p;
    if (c < 0x80) {
      if ((c < 0x20 && c != '\t') || c == 0x7F) {
        return Failure{
            "rule-control-character", fmt::format("control character U+{:04X} in the rule text", c),
            "rule files are plain text; remove the character", reinterpret_cast<const char*>(p), 1};
      }
      ++p;
      continue;
    }
    const std::size_t n = utf8_sequence(p, end);
    if (n == 0) {
      return Failure{"rule-invalid-utf8", fmt::format("invalid UTF-8 byte 0x{:02X}", c),
                     "save the rule file as UTF-8", reinterpret_cast<const char*>(p), 1};
    }
    p += n;
  }
  return std::nullopt;
}

Diagnostic to_diagnostic(const Failure& f, const std::string& path, std::string_view text,
                         std::uint32_t line, const char* line_begin, const char* line_end) {
  Diagnostic d;
  d.code = f.code;
  d.span.file = path;
  d.span.line = line;
  const char* at = std::clamp(f.at, line_begin, line_end);
  d.span.column = static_cast<std::uint32_t>(at - line_begin + 1);
  const std::size_t room = std::max<std::size_t>(1, static_cast<std::size_t>(line_end - at));
  d.span.length = static_cast<std::uint32_t>(std::clamp<std::size_t>(f.length, 1, room));
  d.span.byte_offset = static_cast<std::uint64_t>(at - text.data());
  d.message = f.message;
  d.hint = f.hint;
  if (f.code == "rule-unknown-statement") {
    d.candidates.assign(kStatementKeywords.begin(), kStatementKeywords.end());
  }
  return d;
}

// Records what a line that failed to parse was meant to declare (see RuleFile).
void note_unparsed(const char* b, const char* e, RuleFile& file) {
  auto word = [&](const char*& p) {
    while (p < e && (*p == ' ' || *p == '\t')) ++p;
    const char* start = p;
    if (p < e && is_name_start(*p)) {
      while (p < e && is_name_char(*p)) ++p;
    }
    return std::string_view(start, static_cast<std::size_t>(p - start));
  };
  const char* p = b;
  const std::string_view kw = word(p);
  if (kw == "metric") file.unparsed_metric = true;
  if (kw == "require") file.unparsed_require = true;
  if (kw == "param" || kw == "let") {
    const std::string_view n = word(p);
    if (!n.empty() && !is_keyword(n)) file.unparsed_names.emplace_back(n);
  }
}

// Spans hold 32-bit offsets, so no limit can admit a file of 4 GiB or more.
std::size_t effective_max_bytes(const ParseLimits& limits) {
  return std::min<std::size_t>(limits.max_file_bytes, std::numeric_limits<std::uint32_t>::max());
}

}  // namespace

ParseResult parse_rules(std::string_view text, std::string path, const ParseLimits& limits) {
  ParseResult result;
  result.file.path = path;
  const std::size_t max_bytes = effective_max_bytes(limits);
  if (text.size() > max_bytes) {
    Diagnostic d;
    d.code = "rule-file-too-large";
    d.span.file = path;
    d.message = fmt::format("the rule file is {} bytes; the limit is {}", text.size(), max_bytes);
    d.hint = "rule files are small; is this the right file?";
    result.diagnostics.add(std::move(d));
    return result;  // the text is not kept: it may be anything, and large
  }
  result.file.text = std::string(text);
  const std::string_view src = result.file.text;  // spans point into the stored copy

  std::size_t pos = 0;
  // A UTF-8 byte order mark is an editor artefact, not content.
  if (src.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;
  std::uint32_t line_no = 0;
  while (pos < src.size() || (pos == src.size() && line_no == 0)) {
    ++line_no;
    const std::size_t nl = src.find('\n', pos);
    const std::size_t stop = nl == std::string_view::npos ? src.size() : nl;
    std::size_t content_end = stop;
    if (content_end > pos && src[content_end - 1] == '\r') --content_end;  // CRLF
    const char* b = src.data() + pos;
    const char* e = src.data() + content_end;
    // Columns count from the start of the physical line (after a BOM on line 1 too).
    const char* line_begin = src.data() + (line_no == 1 ? 0 : pos);
    pos = stop + 1;

    if (auto bad = check_encoding(b, e)) {
      result.diagnostics.add(to_diagnostic(*bad, path, src, line_no, line_begin, e));
      note_unparsed(b, e, result.file);
      continue;
    }
    ParseState ps;
    ps.line_begin = line_begin;
    ps.line_end = e;
    ps.max_depth = limits.max_depth;
    try {
      pegtl::memory_input<pegtl::tracking_mode::lazy, pegtl::eol::lf_crlf, std::string_view> in(
          b, e, std::string_view(path));
      auto root = pegtl::parse_tree::parse<line, selector, pegtl::nothing, control>(in, ps);
      if (!root || root->children.empty()) continue;  // blank or comment-only line
      Converter conv(src, line_no, line_begin, limits);
      result.file.statements.push_back(conv.statement(*root->children.front()));
    } catch (const Failure& f) {
      result.diagnostics.add(to_diagnostic(f, path, src, line_no, line_begin, e));
      note_unparsed(b, e, result.file);
    }
    if (nl == std::string_view::npos) break;
  }
  return result;
}

ParseResult parse_rule_file(const std::string& path, const ParseLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  std::string text;
  if (in) {
    // Read at most one byte past the limit: enough to know the file is too large
    // without reading a huge file into memory. In small steps: a rule file is a few
    // hundred bytes, and a buffer of the whole limit would be zeroed for nothing.
    const std::size_t cap = effective_max_bytes(limits) + 1;
    char buf[4096];
    while (text.size() < cap && in) {
      in.read(buf, static_cast<std::streamsize>(std::min(sizeof buf, cap - text.size())));
      text.append(buf, static_cast<std::size_t>(in.gcount()));
    }
  }
  if (!in && !in.eof()) {
    ParseResult r;
    r.file.path = path;
    Diagnostic d;
    d.code = "rule-file-unreadable";
    d.span.file = path;
    d.message = "cannot read the rule file";
    d.hint = "check that the file exists and is readable";
    r.diagnostics.add(std::move(d));
    return r;
  }
  if (text.size() > effective_max_bytes(limits)) {
    ParseResult r;
    r.file.path = path;
    Diagnostic d;
    d.code = "rule-file-too-large";
    d.span.file = path;
    d.message = fmt::format("the rule file is larger than the limit of {} bytes",
                            effective_max_bytes(limits));
    d.hint = "rule files are small; is this the right file?";
    r.diagnostics.add(std::move(d));
    return r;
  }
  return parse_rules(text, path, limits);
}

}  // namespace mountscreen::grammar
