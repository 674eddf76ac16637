// The abstract syntax tree of a rule file (.req). Produced by parse_rules()
// (grammar/parser.hpp), consumed by the binder (engine/expr/). Every node keeps the
// span of the text it came from, so that diagnostics can point at it at any stage.
//
//   file       := { statement? comment? NEWLINE }
//   statement  := 'metric' NAME
//              |  'param' NAME '=' expr
//              |  'let' NAME '=' expr
//              |  'require' LABEL ':' expr
//   expr       := or                                   (lowest precedence first)
//   or         := and { 'or' and }
//   and        := not { 'and' not }
//   not        := 'not' not | comparison
//   comparison := sum { ('<' | '<=' | '>' | '>=' | '==' | '!=') sum }   (chains: a <= x <= b)
//   sum        := product { ('+' | '-') product }
//   product    := unary { ('*' | '/') unary }
//   unary      := '-' unary | '+' unary | power
//   power      := primary [ '^' unary ]                 (right-associative; -x^2 = -(x^2))
//   primary    := NUMBER | NAME { '[' INDEX ']' } | NAME '(' [ expr { ',' expr } ] ')'
//              |  QUOTED_NAME | '(' expr ')'
//   INDEX      := INTEGER | NAME                         (1-based, or a DOF name TX..RZ)
//   NUMBER     := digits ['.' digits] [exponent] | '.' digits [exponent]    (1e-3, .5)
//   NAME       := [A-Za-z_][A-Za-z0-9_]*                 (keywords are reserved)
//   QUOTED_NAME:= '"' any characters but '"' and newline '"'
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mountscreen::grammar {

// A range of the rule text: byte offsets [begin, end) and the 1-based line and
// column of `begin` (columns count bytes).
struct TextSpan {
  std::uint32_t begin = 0;
  std::uint32_t end = 0;
  std::uint32_t line = 0;
  std::uint32_t column = 0;
  [[nodiscard]] std::uint32_t length() const { return end > begin ? end - begin : 1; }
};

enum class ExprKind {
  number,     // `number`
  name,       // `name`: a column, param or let; `indices` may follow (Gamma[5][1][5])
  call,       // `name`(`children`...)
  unary,      // `op` is "-", "+" or "not"; one child
  binary,     // `op` is "+", "-", "*", "/", "^", "and", "or"; two children
  compare,    // a chain: children c0 op0 c1 op1 c2 ...; `ops` has children.size() - 1 entries
};

struct IndexArg {
  bool is_name = false;
  std::int64_t number = 0;  // when !is_name, as written (1-based)
  std::string name;         // when is_name, e.g. "TX"
  TextSpan span;
};

struct Expr {
  ExprKind kind = ExprKind::number;
  TextSpan span;            // the whole expression
  double number = 0.0;      // kind == number
  std::string name;         // kind == name (unquoted text) or call (function name)
  bool quoted = false;      // kind == name written as "quoted name"
  TextSpan name_span;       // the name alone
  std::vector<IndexArg> indices;  // kind == name
  std::string op;           // kind == unary or binary
  std::vector<std::string> ops;   // kind == compare
  std::vector<TextSpan> op_spans; // kind == compare (one per op), unary/binary (one)
  std::vector<Expr> children;
};

enum class StatementKind { metric, param, let, require };

struct Statement {
  StatementKind kind = StatementKind::require;
  TextSpan span;            // the whole statement
  std::string name;         // metric column, param/let name, or require label
  TextSpan name_span;
  Expr expr;                // param, let, require (metric: a name expression)
};

struct RuleFile {
  std::string path;         // as given, for diagnostics
  std::string text;         // the full source
  std::vector<Statement> statements;
  // What the lines with a syntax error were meant to declare, so that binding the
  // statements that did parse does not report their uses as unknown: the names of
  // `param NAME` / `let NAME` lines, and whether a metric or require line failed.
  std::vector<std::string> unparsed_names;
  bool unparsed_metric = false;
  bool unparsed_require = false;
};

}  // namespace mountscreen::grammar
