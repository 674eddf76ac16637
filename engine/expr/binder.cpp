#include "engine/expr/binder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <set>

#include "engine/diag/suggest.hpp"
#include "engine/expr/scalar_ops.hpp"

namespace mountscreen::expr {

namespace {

using grammar::Expr;
using grammar::ExprKind;
using grammar::TextSpan;

constexpr std::array<const char*, 6> kDofs = {"TX", "TY", "TZ", "RX", "RY", "RZ"};

struct Family {
  const char* name;
  int indices;
  const char* pattern;  // how to write it, for messages
};
constexpr std::array<Family, 6> kFamilies = {{{"Gamma", 3, "Gamma[mode][out][in]"},
                                              {"Coupling", 2, "Coupling[mode][dof]"},
                                              {"f", 1, "f[mode]"},
                                              {"fd", 1, "fd[mode]"},
                                              {"zeta", 1, "zeta[mode]"},
                                              {"Impurity", 1, "Impurity[mode]"}}};

const Family* find_family(const std::string& name) {
  for (const auto& f : kFamilies) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

struct Function {
  const char* name;
  Op op;
  int min_args, max_args;  // max -1: any
};
constexpr std::array<Function, 8> kFunctions = {{{"abs", Op::abs, 1, 1},
                                                 {"sqrt", Op::sqrt, 1, 1},
                                                 {"exp", Op::exp, 1, 1},
                                                 {"log", Op::log, 1, 1},
                                                 {"min", Op::min, 2, -1},
                                                 {"max", Op::max, 2, -1},
                                                 {"pow", Op::pow, 2, 2},
                                                 {"hypot", Op::hypot, 2, 2}}};

std::string type_name(Type t) { return t == Type::number ? "a number" : "a condition"; }

BoundExpr constant(double v, Type t, TextSpan span) {
  BoundExpr e;
  e.op = Op::constant;
  e.type = t;
  e.value = v;
  e.span = span;
  return e;
}

// Folds a node whose arguments are all constant.
BoundExpr fold(BoundExpr e) {
  if (e.args.empty() || !std::all_of(e.args.begin(), e.args.end(), [](const BoundExpr& a) { return a.is_constant(); })) {
    return e;
  }
  double v;
  if (is_unary(e.op)) {
    v = apply_unary(e.op, e.args[0].value);
  } else {
    v = e.args[0].value;
    for (std::size_t i = 1; i < e.args.size(); ++i) v = apply_binary(e.op, v, e.args[i].value);
  }
  return constant(v, e.type, e.span);
}

}  // namespace

std::string family_column(const std::string& family, const std::vector<int>& idx) {
  const Family* f = find_family(family);
  if (f == nullptr || static_cast<int>(idx.size()) != f->indices) return {};
  for (int i : idx) {
    if (i < 1 || i > 6) return {};
  }
  std::string out = family;
  for (int i : idx) out += fmt::format("_{}", kDofs[i - 1]);
  return out;
}

namespace {

class Binder {
 public:
  Binder(const grammar::RuleFile& file, const std::vector<ColumnInfo>& columns, const BindOptions& options)
      : file_(file), options_(options) {
    for (const auto& c : columns) {
      catalog_[c.name] = c.numeric;
      column_names_.push_back(c.name);
    }
    unparsed_.insert(file.unparsed_names.begin(), file.unparsed_names.end());
  }

  BindResult run() {
    out_.path = file_.path;
    out_.text = file_.text;
    out_.metric = options_.default_metric;
    out_.source = file_;
    std::set<std::string> labels;
    std::optional<TextSpan> metric_span;
    for (const auto& st : file_.statements) {
      // Each statement is bound on its own: an error in one never hides another's.
      failed_ = false;
      switch (st.kind) {
        case grammar::StatementKind::metric:
          if (metric_span) {
            error("duplicate-metric", st.span, "a rule set has one metric; this is the second",
                  fmt::format("the first is at line {}", metric_span->line));
            break;
          }
          metric_span = st.name_span;
          out_.metric = st.name;
          break;
        case grammar::StatementKind::param: {
          if (!claim_name(st)) break;
          BoundExpr e = bind_expr(st.expr);
          if (failed_) {
            failed_ = false;
            break;
          }
          if (!e.is_constant()) {
            error("param-not-constant", st.expr.span,
                  fmt::format("param '{}' must be a constant expression", st.name),
                  "use `let` for a per-setup quantity that reads columns");
            break;
          }
          if (e.type != Type::number) {
            error("type-mismatch", st.expr.span, fmt::format("param '{}' must be a number", st.name));
            break;
          }
          Param p;
          p.name = st.name;
          p.value = e.value;
          p.span = st.name_span;
          if (auto it = options_.overrides.find(st.name); it != options_.overrides.end()) {
            p.value = it->second;
            p.overridden = true;
          }
          params_[st.name] = out_.params.size();
          out_.params.push_back(p);
          break;
        }
        case grammar::StatementKind::let: {
          if (!claim_name(st)) break;
          BoundExpr e = bind_expr(st.expr);
          if (failed_) {
            failed_ = false;
            lets_failed_.insert(st.name);
            break;
          }
          lets_[st.name] = std::move(e);
          break;
        }
        case grammar::StatementKind::require: {
          if (!labels.insert(st.name).second) {
            error("duplicate-label", st.name_span, fmt::format("requirement label '{}' is used twice", st.name),
                  "give each requirement its own label; reports name them");
          }
          BoundExpr e = bind_expr(st.expr);
          if (failed_) {
            failed_ = false;
            break;
          }
          if (e.type != Type::boolean) {
            error("not-a-condition", st.expr.span,
                  fmt::format("requirement '{}' must be a condition, found a number", st.name),
                  "write a comparison, e.g. `EA_CG_z <= 60`");
            break;
          }
          out_.requirements.push_back({st.name, std::move(e), st.span});
          break;
        }
      }
    }
    for (const auto& [name, value] : options_.overrides) {
      if (params_.count(name) == 0) {
        std::vector<std::string> names;
        for (const auto& p : out_.params) names.push_back(p.name);
        Diagnostic d;
        d.code = "unknown-param";
        d.span.file = file_.path;
        d.message = fmt::format("--set {}={}: the rule file has no param '{}'", name, value, name);
        if (auto m = closest_match(name, names)) d.hint = fmt::format("did you mean '{}'?", *m);
        else if (!names.empty()) d.hint = fmt::format("params of this file: {}", fmt::join(names, ", "));
        d.candidates = names;
        diags_.add(std::move(d));
      }
    }
    // The metric.
    const TextSpan mspan = metric_span.value_or(TextSpan{});
    const auto it = catalog_.find(out_.metric);
    if (!metric_span && file_.unparsed_metric) {
      // The metric line has a syntax error, already reported.
    } else if (it == catalog_.end()) {
      std::string hint;
      if (auto m = closest_match(out_.metric, column_names_)) hint = fmt::format("did you mean '{}'?", *m);
      else hint = "name the performance column with `metric NAME`";
      error("unknown-name", mspan, fmt::format("the dataset has no metric column '{}'", out_.metric), hint);
    } else if (!it->second) {
      error("not-numeric", mspan, fmt::format("metric column '{}' is not numeric", out_.metric));
    } else {
      out_.metric_slot = slot(out_.metric);
    }
    if (out_.requirements.empty() && !diags_.has_errors() && !file_.unparsed_require && !unreported_) {
      Diagnostic d;
      d.code = "no-requirements";
      d.span.file = file_.path;
      d.span.line = 1;
      d.span.column = 1;
      d.message = "the rule file has no `require` statement";
      d.hint = "add one, e.g. `require ea: EA_CG_z <= 60`";
      diags_.add(std::move(d));
    }
    BindResult r;
    r.diagnostics = std::move(diags_);
    if (!r.diagnostics.has_errors()) r.rules = std::move(out_);
    return r;
  }

 private:
  void error(std::string code, TextSpan span, std::string message, std::string hint = {},
             std::vector<std::string> candidates = {}) {
    Diagnostic d;
    d.code = std::move(code);
    d.span.file = file_.path;
    d.span.line = span.line;
    d.span.column = span.column;
    d.span.length = span.length();
    d.message = std::move(message);
    d.hint = std::move(hint);
    d.candidates = std::move(candidates);
    diags_.add(std::move(d));
    failed_ = true;
  }

  bool claim_name(const grammar::Statement& st) {
    if (params_.count(st.name) || lets_.count(st.name) || lets_failed_.count(st.name)) {
      error("duplicate-name", st.name_span, fmt::format("'{}' is already defined", st.name),
            "params and lets are defined once; pick another name");
      failed_ = false;
      return false;
    }
    if (find_family(st.name) != nullptr) {
      error("duplicate-name", st.name_span,
            fmt::format("'{}' is an indexed family of the dataset and cannot be redefined", st.name));
      failed_ = false;
      return false;
    }
    return true;
  }

  int slot(const std::string& column) {
    auto [it, inserted] = slots_.try_emplace(column, static_cast<int>(out_.columns.size()));
    if (inserted) out_.columns.push_back(column);
    return it->second;
  }

  std::optional<BoundExpr> column_ref(const std::string& name, TextSpan span) {
    const auto it = catalog_.find(name);
    if (it == catalog_.end()) return std::nullopt;
    if (!it->second) {
      error("not-numeric", span, fmt::format("column '{}' is not numeric", name),
            "requirements compare numbers; string columns cannot be used");
      return BoundExpr{};
    }
    BoundExpr e;
    e.op = Op::column;
    e.type = Type::number;
    e.slot = slot(name);
    e.span = span;
    return e;
  }

  std::vector<std::string> visible_names() const {
    std::vector<std::string> names = column_names_;
    for (const auto& p : out_.params) names.push_back(p.name);
    for (const auto& [n, e] : lets_) names.push_back(n);
    for (const auto& f : kFamilies) names.push_back(f.name);
    return names;
  }

  // `indexed`: the name was written with indices. A plain name is never an indexed
  // family (a family needs indices), so families are no candidates for it; a plain
  // lowercase name that matches nothing reads as a constant the file forgot to declare.
  void unknown_name(const std::string& name, TextSpan span, bool indexed) {
    if (unparsed_.count(name)) {
      failed_ = true;  // declared on a line whose syntax error is reported
      unreported_ = true;
      return;
    }
    std::vector<std::string> names = visible_names();
    if (!indexed) {
      std::erase_if(names, [](const std::string& n) { return find_family(n) != nullptr; });
    }
    // A candidate that shares no letter with a short name (`m` for `q`) is no typo of it.
    std::optional<std::string> m = closest_match(name, names);
    const auto lower = [](std::string s) {
      for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return s;
    };
    if (m && edit_distance(name, *m) >= name.size() && lower(name) != lower(*m)) m.reset();
    std::string hint;
    if (m) {
      hint = fmt::format("did you mean '{}'?", *m);
    } else if (!indexed && std::none_of(name.begin(), name.end(), [](char c) { return c >= 'A' && c <= 'Z'; })) {
      hint = fmt::format("declare it: `param {0} = ...` for a constant, or `let {0} = ...` for a "
                         "quantity per setup",
                         name);
    } else {
      hint = "a name is a dataset column, a param or a let defined above; quote odd column names: \"my col\"";
    }
    if (lets_failed_.count(name)) hint = fmt::format("the let '{}' above has an error", name);
    error("unknown-name", span, fmt::format("no column, param or let '{}'", name), hint);
  }

  // Binds an operand with its own failure state and checks its type, so that the
  // other operands are still bound and every error of a statement is reported.
  // Sets `any_failed` when this operand failed.
  BoundExpr operand(const Expr& c, Type want, const std::string& what, bool& any_failed) {
    failed_ = false;
    BoundExpr e = expect(bind_expr(c), want, c, what);
    any_failed = any_failed || failed_;
    failed_ = false;
    return e;
  }

  BoundExpr bind_family(const Expr& e, const Family& f) {
    if (static_cast<int>(e.indices.size()) != f.indices) {
      error("wrong-index-count", e.span,
            fmt::format("{} takes {} ind{}, found {}", f.name, f.indices, f.indices == 1 ? "ex" : "ices",
                        e.indices.size()),
            fmt::format("write {}", f.pattern));
      return {};
    }
    std::vector<int> idx;
    std::string numeric = f.name;
    for (const auto& ix : e.indices) {
      int v = 0;
      if (ix.is_name) {
        const auto pos = std::find(kDofs.begin(), kDofs.end(), ix.name);
        if (pos == kDofs.end()) {
          std::vector<std::string> dofs(kDofs.begin(), kDofs.end());
          auto m = closest_match(ix.name, dofs);
          error("bad-index", ix.span, fmt::format("'{}' is not a DOF name", ix.name),
                m ? fmt::format("did you mean '{}'? (indices are 1..6 or TX, TY, TZ, RX, RY, RZ)", *m)
                  : "indices are 1..6 or TX, TY, TZ, RX, RY, RZ",
                dofs);
          return {};
        }
        v = static_cast<int>(pos - kDofs.begin()) + 1;
      } else {
        if (ix.number < 1 || ix.number > 6) {
          error("index-out-of-range", ix.span, fmt::format("index {} of {} is out of range", ix.number, f.name),
                "indices are 1..6 (1 = TX ... 6 = RZ)");
          return {};
        }
        v = static_cast<int>(ix.number);
      }
      idx.push_back(v);
      numeric += fmt::format("_{}", v);
    }
    const std::string canonical = family_column(f.name, idx);
    if (auto c = column_ref(canonical, e.span)) return *c;
    if (auto c = column_ref(numeric, e.span)) return *c;
    error("unknown-name", e.span, fmt::format("the dataset has no column '{}' for this {}", canonical, f.pattern),
          "generate the dataset with `screen generate`, or check the column names with `screen inspect`");
    return {};
  }

  BoundExpr bind_expr(const Expr& e) {
    switch (e.kind) {
      case ExprKind::number:
        return constant(e.number, Type::number, e.span);
      case ExprKind::name: {
        if (e.quoted) {
          if (auto c = column_ref(e.name, e.span)) return *c;
          std::string hint;
          if (auto m = closest_match(e.name, column_names_)) hint = fmt::format("did you mean '{}'?", *m);
          error("unknown-name", e.span, fmt::format("the dataset has no column \"{}\"", e.name), hint);
          return {};
        }
        if (const Family* f = find_family(e.name); f != nullptr && (!e.indices.empty() || !catalog_.count(e.name))) {
          if (e.indices.empty()) {
            error("wrong-index-count", e.span, fmt::format("{} needs {} ind{}", f->name, f->indices, f->indices == 1 ? "ex" : "ices"),
                  fmt::format("write {}", f->pattern));
            return {};
          }
          return bind_family(e, *f);
        }
        if (!e.indices.empty()) {
          if (catalog_.count(e.name) || params_.count(e.name) || lets_.count(e.name)) {
            error("bad-index", e.span, fmt::format("'{}' is not an indexed family", e.name),
                  "indices apply to Gamma, Coupling, f, fd, zeta and Impurity");
          } else {
            unknown_name(e.name, e.name_span.line ? e.name_span : e.span, true);
          }
          return {};
        }
        if (auto it = lets_.find(e.name); it != lets_.end()) {
          BoundExpr copy = it->second;
          copy.span = e.span;
          return copy;
        }
        if (auto it = params_.find(e.name); it != params_.end()) {
          return constant(out_.params[it->second].value, Type::number, e.span);
        }
        if (auto c = column_ref(e.name, e.span)) return *c;
        unknown_name(e.name, e.name_span.line ? e.name_span : e.span, false);
        return {};
      }
      case ExprKind::call: {
        const Function* fn = nullptr;
        for (const auto& f : kFunctions) {
          if (e.name == f.name) fn = &f;
        }
        if (fn == nullptr) {
          std::vector<std::string> names;
          for (const auto& f : kFunctions) names.emplace_back(f.name);
          auto m = closest_match(e.name, names);
          error("unknown-function", e.name_span.line ? e.name_span : e.span, fmt::format("no function '{}'", e.name),
                m ? fmt::format("did you mean '{}'?", *m) : fmt::format("functions: {}", fmt::join(names, ", ")),
                names);
          return {};
        }
        const int n = static_cast<int>(e.children.size());
        if (n < fn->min_args || (fn->max_args >= 0 && n > fn->max_args)) {
          error("wrong-arity", e.span,
                fmt::format("{}() takes {} argument{}, found {}", fn->name,
                            fn->max_args < 0 ? fmt::format("at least {}", fn->min_args)
                                             : std::to_string(fn->min_args),
                            fn->min_args == 1 && fn->max_args == 1 ? "" : "s", n));
          return {};
        }
        std::vector<BoundExpr> args;
        bool bad = false;
        for (const auto& c : e.children) {
          args.push_back(operand(c, Type::number, fmt::format("an argument of {}()", fn->name), bad));
        }
        if (bad) {
          failed_ = true;
          return {};
        }
        if (fn->max_args < 0 && args.size() > 2) {
          // min/max of many: a left fold of binary nodes.
          BoundExpr acc = std::move(args[0]);
          for (std::size_t i = 1; i < args.size(); ++i) {
            BoundExpr node;
            node.op = fn->op;
            node.type = Type::number;
            node.span = e.span;
            node.args = {std::move(acc), std::move(args[i])};
            acc = fold(std::move(node));
          }
          return acc;
        }
        BoundExpr node;
        node.op = fn->op;
        node.type = Type::number;
        node.span = e.span;
        node.args = std::move(args);
        return fold(std::move(node));
      }
      case ExprKind::unary: {
        if (e.children.size() != 1) return {};
        BoundExpr a = bind_expr(e.children[0]);
        if (failed_) return {};
        if (e.op == "not") {
          a = expect(std::move(a), Type::boolean, e.children[0], "the operand of 'not'");
          if (failed_) return {};
          return fold(node1(Op::not_, Type::boolean, std::move(a), e.span));
        }
        a = expect(std::move(a), Type::number, e.children[0], fmt::format("the operand of unary '{}'", e.op));
        if (failed_) return {};
        if (e.op == "+") return a;
        return fold(node1(Op::neg, Type::number, std::move(a), e.span));
      }
      case ExprKind::binary: {
        if (e.children.size() != 2) return {};
        const bool logical = e.op == "and" || e.op == "or";
        const Type want = logical ? Type::boolean : Type::number;
        const std::string what = fmt::format("each side of '{}'", e.op);
        bool bad = false;
        BoundExpr a = operand(e.children[0], want, what, bad);
        BoundExpr b = operand(e.children[1], want, what, bad);
        if (bad) {
          failed_ = true;
          return {};
        }
        Op op = Op::add;
        if (e.op == "+") op = Op::add;
        else if (e.op == "-") op = Op::sub;
        else if (e.op == "*") op = Op::mul;
        else if (e.op == "/") op = Op::div;
        else if (e.op == "^") op = Op::pow;
        else if (e.op == "and") op = Op::and_;
        else if (e.op == "or") op = Op::or_;
        BoundExpr node;
        node.op = op;
        node.type = want;
        node.span = e.span;
        node.args = {std::move(a), std::move(b)};
        return fold(std::move(node));
      }
      case ExprKind::compare: {
        std::vector<BoundExpr> operands;
        bool bad = false;
        for (const auto& c : e.children) operands.push_back(operand(c, Type::number, "each side of a comparison", bad));
        if (bad) {
          failed_ = true;
          return {};
        }
        BoundExpr result;
        for (std::size_t i = 0; i + 1 < operands.size() && i < e.ops.size(); ++i) {
          const std::string& o = e.ops[i];
          const Op op = o == "<" ? Op::lt : o == "<=" ? Op::le : o == ">" ? Op::gt : o == ">=" ? Op::ge
                      : o == "==" ? Op::eq : Op::ne;
          BoundExpr cmp;
          cmp.op = op;
          cmp.type = Type::boolean;
          cmp.span = e.span;
          cmp.args = {operands[i], operands[i + 1]};
          cmp = fold(std::move(cmp));
          if (i == 0) {
            result = std::move(cmp);
          } else {
            BoundExpr both;
            both.op = Op::and_;
            both.type = Type::boolean;
            both.span = e.span;
            both.args = {std::move(result), std::move(cmp)};
            result = fold(std::move(both));
          }
        }
        return result;
      }
    }
    return {};
  }

  BoundExpr node1(Op op, Type t, BoundExpr a, TextSpan span) {
    BoundExpr n;
    n.op = op;
    n.type = t;
    n.span = span;
    n.args.push_back(std::move(a));
    return n;
  }

  BoundExpr expect(BoundExpr e, Type want, const Expr& src, const std::string& what) {
    if (failed_ || e.type == want) return e;
    error("type-mismatch", src.span,
          fmt::format("{} must be {}, found {}", what, type_name(want), type_name(e.type)),
          want == Type::boolean ? "combine conditions with and/or/not, e.g. `a <= 1 and b > 2`"
                                : "conditions cannot be used as numbers");
    return e;
  }

  const grammar::RuleFile& file_;
  const BindOptions& options_;
  std::map<std::string, bool> catalog_;
  std::vector<std::string> column_names_;
  std::map<std::string, std::size_t> params_;
  std::map<std::string, BoundExpr> lets_;
  std::set<std::string> lets_failed_;
  std::set<std::string> unparsed_;  // declared on lines with a syntax error
  bool unreported_ = false;         // a use of one of them failed a statement
  std::map<std::string, int> slots_;
  RuleSet out_;
  Diagnostics diags_;
  bool failed_ = false;
};

}  // namespace

BindResult bind(const grammar::RuleFile& file, const std::vector<ColumnInfo>& columns, const BindOptions& options) {
  return Binder(file, columns, options).run();
}

BindResult bind(const grammar::ParseResult& parsed, const std::vector<ColumnInfo>& columns,
                const BindOptions& options) {
  if (parsed.ok()) return bind(parsed.file, columns, options);
  BindResult r;
  r.diagnostics = parsed.diagnostics;
  // An unreadable or oversized file has no text whose statements could be bound.
  if (!parsed.file.text.empty()) r.diagnostics.append(bind(parsed.file, columns, options).diagnostics);
  return r;
}

}  // namespace mountscreen::expr
