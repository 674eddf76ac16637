#include "engine/screen/tune.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>

#include "engine/diag/suggest.hpp"
#include "engine/expr/reference.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/screen/breakpoints.hpp"
#include "grammar/parser.hpp"

namespace mountscreen::screen {

namespace {

using grammar::Expr;
using grammar::ExprKind;
constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void fail(std::string code, std::string message, std::string hint = {}) {
  throw_input_error(std::move(code), std::move(message), std::move(hint));
}

[[noreturn]] void impossible(const TuneGoal& goal, const std::string& why) {
  fail("tune-impossible-goal",
       fmt::format("{}: no value of the param includes {} setups",
                   goal.asked.empty() ? "the goal" : goal.asked, goal.included),
       why);
}

expr::RuleSet bind_at(const grammar::RuleFile& file, const io::Dataset& data,
                      const std::map<std::string, double>& ov) {
  expr::BindOptions bo;
  bo.overrides = ov;
  expr::BindResult b = expr::bind(file, rule_columns(data), bo);
  if (!b.rules) throw InputError(std::move(b.diagnostics), file.text);
  return std::move(*b.rules);
}

// Structural affinity of an expression in the param q.
struct Affine {
  bool has_q = false;
  bool ok = true;        // affine in q with a constant coefficient
  bool constant = true;  // no column and no q
};

class AffineCheck {
 public:
  AffineCheck(const grammar::RuleFile& f, std::string q) : q_(std::move(q)) {
    for (const auto& s : f.statements) {
      if (s.kind == grammar::StatementKind::let) lets_[s.name] = &s.expr;
      if (s.kind == grammar::StatementKind::param) params_.insert(s.name);
    }
  }

  Affine of(const Expr& e) const {
    switch (e.kind) {
      case ExprKind::number:
        return {};
      case ExprKind::name: {
        if (e.quoted || !e.indices.empty()) return {false, true, false};
        if (e.name == q_) return {true, true, false};
        if (auto it = lets_.find(e.name); it != lets_.end()) return of(*it->second);
        if (params_.count(e.name)) return {};
        return {false, true, false};
      }
      case ExprKind::unary: {
        Affine a = of(e.children[0]);
        if (e.op == "not" && a.has_q) a.ok = false;
        return a;
      }
      case ExprKind::binary: {
        const Affine a = of(e.children[0]), b = of(e.children[1]);
        Affine r{a.has_q || b.has_q, a.ok && b.ok, a.constant && b.constant};
        if (e.op == "+" || e.op == "-") return r;
        if (e.op == "*") {
          if (a.has_q && b.has_q) r.ok = false;
          if (a.has_q && !b.constant) r.ok = false;
          if (b.has_q && !a.constant) r.ok = false;
          return r;
        }
        if (e.op == "/") {
          if (b.has_q || (a.has_q && !b.constant)) r.ok = false;
          return r;
        }
        if (r.has_q) r.ok = false;  // ^, and, or
        return r;
      }
      case ExprKind::call:
      case ExprKind::compare: {
        Affine r;
        for (const auto& c : e.children) {
          const Affine a = of(c);
          r.has_q |= a.has_q;
          r.constant &= a.constant;
        }
        if (r.has_q) r.ok = false;
        return r;
      }
    }
    return {};
  }

 private:
  std::string q_;
  std::map<std::string, const Expr*> lets_;
  std::set<std::string> params_;
};

// The index of the one requirement in which q is an additive term of a single
// comparison, or -1 when the exact sweep does not apply.
int additive_requirement(const grammar::RuleFile& f, const std::string& q) {
  const AffineCheck check(f, q);
  int found = -1, index = 0;
  for (const auto& s : f.statements) {
    if (s.kind != grammar::StatementKind::require) continue;
    const Affine a = check.of(s.expr);
    if (a.has_q) {
      if (found >= 0) return -1;
      const Expr& e = s.expr;
      if (e.kind != ExprKind::compare || e.children.size() != 2 || e.ops[0] == "==" ||
          e.ops[0] == "!=")
        return -1;
      const Affine l = check.of(e.children[0]), r = check.of(e.children[1]);
      if (!l.ok || !r.ok) return -1;
      found = index;
    }
    ++index;
  }
  return found;
}

EvaluateOptions scan_options(const TuneSpec& spec) {
  EvaluateOptions o;
  o.executor = spec.executor;
  return o;
}

// A full evaluation of every rank's rows, keeping only their counts and the rows near
// the thresholds (run_screen). Collective.
ScreenRun screen_all(const TuneSpec& spec, const io::Dataset& data, const expr::RuleSet& rules,
                     const LimitSpec& limit) {
  ScreenOptions o;
  o.keep_rows = false;
  o.executor = spec.executor;
  o.reducer = spec.reducer;
  return run_screen({&rules}, data, limit, o);
}

struct Verified {
  std::int64_t included = 0;
  double rpi = 0.0;
};

Verified verify(const TuneSpec& spec, const grammar::RuleFile& f, const io::Dataset& data,
                std::map<std::string, double> ov, double limit) {
  const expr::RuleSet rs = bind_at(f, data, ov);
  LimitSpec at;
  at.value = limit;
  const RuleSetReport r = screen_all(spec, data, rs, at).report.rule_sets.front();
  return {r.counts.included, r.limit.rpi};
}

// The first of the ranks' values in rank order (= row order), NaN when none has one.
// Collective.
double first_of_ranks(dist::Reducer& reducer, std::optional<double> mine) {
  std::string bytes;
  if (mine) bytes.assign(reinterpret_cast<const char*>(&*mine), sizeof(double));
  for (const std::string& b : reducer.all_gather(bytes)) {
    if (b.size() != sizeof(double)) continue;
    double v = 0.0;
    std::memcpy(&v, b.data(), sizeof v);
    return v;
  }
  return std::nan("");
}

struct Solved {
  double value = 0.0, lo = 0.0, hi = 0.0;
  bool achieved = true;
  std::string method;
};

// Exact sweep: s = sign(a) q, every eligible row is included iff b_r <= s.
Solved solve_exact(const TuneSpec& spec, const grammar::RuleFile& f, const io::Dataset& data,
                   std::map<std::string, double> ov, int req, double limit) {
  ov[spec.param] = 0.0;
  const expr::RuleSet r0 = bind_at(f, data, ov);
  ov[spec.param] = 1.0;
  const expr::RuleSet r1 = bind_at(f, data, ov);
  expr::RuleSet others = r0;
  others.requirements.erase(others.requirements.begin() + req);
  dist::Reducer& reducer = *spec.reducer;

  // This rank's rows under the rule set and under the other requirements, and the q
  // requirement's margins at q = 0 and q = 1, row by row.
  std::vector<RuleSetRows> rows;
  std::vector<double> m0, m1;
  reducer.settled([&] {
    rows = evaluate({&r0, &others}, data, scan_options(spec));
    std::vector<double> row(r0.columns.size());
    for (std::size_t b = 0; b < data.num_batches(); ++b) {
      const io::DoubleBatch batch = data.read(b, r0.columns);
      for (std::size_t i = 0; i < batch.rows; ++i) {
        for (std::size_t s = 0; s < row.size(); ++s) row[s] = batch.values[s][i];
        m0.push_back(expr::margin(r0.requirements[static_cast<std::size_t>(req)].condition, row));
        m1.push_back(expr::margin(r1.requirements[static_cast<std::size_t>(req)].condition, row));
      }
    }
  });
  // The coefficient of q from the dataset's first valid row, whichever rank holds it.
  std::optional<double> mine;
  for (std::size_t i = 0; i < m0.size() && !mine; ++i) {
    if ((rows[0].flags[i] & kValid) && std::isfinite(m1[i] - m0[i])) mine = m1[i] - m0[i];
  }
  const double a = first_of_ranks(reducer, mine);
  if (!(std::isfinite(a) && a != 0.0))
    fail("tune-no-effect", fmt::format("param '{}' does not change any row's margin", spec.param));
  const double sign = a > 0 ? 1.0 : -1.0;

  std::vector<double> breakpoints;
  std::vector<std::uint8_t> above;  // per breakpoint: its row's metric is above the limit
  std::vector<std::uint64_t> bt{0};
  for (std::size_t i = 0; i < m0.size(); ++i) {
    if (!(rows[0].flags[i] & kValid)) continue;
    const double metric = rows[0].metric[i];
    bt[0] += metric <= limit ? 1 : 0;
    if (rows[1].flags[i] & kIncluded) {
      breakpoints.push_back(sign * (-m0[i] / a));
      above.push_back(metric > limit ? 1 : 0);
    }
  }
  rows = {};
  m0 = m1 = {};
  reducer.sum(bt);
  BreakpointSweep sweep(breakpoints, above, spec.executor, &reducer);
  breakpoints = {};
  above = {};
  const auto E = static_cast<std::size_t>(sweep.size());
  double slo = -kInf, shi = kInf;
  if (spec.range) {
    slo = std::min(sign * spec.range->first, sign * spec.range->second);
    shi = std::max(sign * spec.range->first, sign * spec.range->second);
  }
  // The gap [bp(k), bp(k+1)) includes exactly k rows (ties collapse gaps).
  auto pick = [&](std::size_t k) {
    const auto [at, next] = sweep.gap(k);
    double lo = std::max(at, slo), hi = std::min(next, shi);
    double s;
    if (std::isfinite(lo) && std::isfinite(hi))
      s = 0.5 * (lo + hi);
    else if (std::isfinite(lo))
      s = lo + std::max(1.0, std::abs(lo));
    else if (std::isfinite(hi))
      s = hi - std::max(1.0, std::abs(hi));
    else
      s = 0.0;
    return std::tuple{s, lo, hi};
  };

  Solved out;
  out.method = fmt::format("exact sweep over {} breakpoint{}", E, E == 1 ? "" : "s");
  std::size_t best_k = 0;
  if (spec.goal.kind == TuneGoal::Kind::included) {
    const auto want = static_cast<std::size_t>(std::max<std::int64_t>(0, spec.goal.included));
    if (want > E) {
      // Only the rows every other requirement passes can be included, whatever the param.
      impossible(spec.goal, fmt::format("{} of the valid setups pass the other requirements, "
                                        "so {} can include 0 to {} of them",
                                        E, spec.param, E));
    }
    best_k = want;
    out.achieved = sweep.usable(want, slo, shi);
    if (!out.achieved) best_k = static_cast<std::size_t>(sweep.nearest_usable(want, slo, shi));
  } else if (bt[0] > 0) {
    // RPI = (AT-I + BT-E) / BT: the fewest misjudged rows (BT fixed by the limit).
    best_k = static_cast<std::size_t>(sweep.fewest_misjudged(slo, shi));
  }
  const auto [s, lo, hi] = pick(best_k);
  // The shortest decimal inside the gap: what a person would write in the rule file.
  double chosen = s;
  for (int digits = 2; digits <= 17; ++digits) {
    const double v = std::stod(fmt::format("{:.{}g}", s, digits));
    if (v > lo && v < hi) {
      chosen = v;
      break;
    }
  }
  out.value = sign * chosen;
  out.lo = sign > 0 ? lo : -hi;
  out.hi = sign > 0 ? hi : -lo;
  return out;
}

// Bisection on the included count, or a grid scan of the RPI, each step a full evaluation.
Solved solve_search(const TuneSpec& spec, const grammar::RuleFile& f, const io::Dataset& data,
                    std::map<std::string, double> ov, double q0, double limit) {
  auto at = [&](double q) {
    ov[spec.param] = q;
    return verify(spec, f, data, ov, limit);
  };
  Solved out;
  if (spec.goal.kind == TuneGoal::Kind::min_rpi) {
    if (!spec.range)
      fail("tune-needs-range",
           fmt::format("param '{}' is not an additive offset: give --range LO:HI to scan",
                       spec.param));
    double lo = spec.range->first, hi = spec.range->second, best_q = lo, best = kInf;
    for (int pass = 0; pass < 2; ++pass) {
      constexpr int kSteps = 100;
      for (int i = 0; i <= kSteps; ++i) {
        const double q = lo + (hi - lo) * i / kSteps;
        const double rpi = at(q).rpi;
        if (rpi < best) {
          best = rpi;
          best_q = q;
        }
      }
      const double w = (hi - lo) / kSteps;
      lo = best_q - w;
      hi = best_q + w;
    }
    out.value = best_q;
    out.lo = out.hi = best_q;
    out.method = "grid scan (param is not an additive offset)";
    return out;
  }
  double lo, hi;
  if (spec.range) {
    lo = spec.range->first;
    hi = spec.range->second;
  } else {
    double step = std::max(1.0, std::abs(q0));
    lo = q0 - step;
    hi = q0 + step;
    for (int i = 0; i < 60; ++i) {
      const auto cl = at(lo).included, ch = at(hi).included;
      const auto want = spec.goal.included;
      if ((cl - want) * (ch - want) <= 0) break;
      step *= 2;
      lo = q0 - step;
      hi = q0 + step;
    }
  }
  const std::int64_t want = spec.goal.included;
  std::int64_t clo = at(lo).included;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * std::max(1.0, std::abs(lo)); ++i) {
    const double mid = 0.5 * (lo + hi);
    const std::int64_t c = at(mid).included;
    if (c == want) {
      lo = hi = mid;
      break;
    }
    if ((c - want > 0) == (clo - want > 0)) {
      lo = mid;
      clo = c;
    } else {
      hi = mid;
    }
  }
  out.value = 0.5 * (lo + hi);
  out.lo = lo;
  out.hi = hi;
  out.method = "bisection on the included count (param is not an additive offset)";
  out.achieved = at(out.value).included == want;
  return out;
}

}  // namespace

TuneResult tune(const TuneSpec& request, const io::Dataset& data) {
  TuneSpec spec = request;
  // One process is one rank: the same steps, every collective the identity.
  dist::LocalReducer alone;
  if (spec.reducer == nullptr) spec.reducer = &alone;
  const std::map<std::string, double>& overrides = spec.rules.overrides;
  grammar::ParseResult parsed;
  std::optional<expr::RuleSet> base, limit_from, match;
  std::vector<std::string> names;
  double q0 = 0.0;
  // A rule file that does not load fails on every rank alike: settled, printed once.
  spec.reducer->settled([&] {
    parsed = parse_rules(spec.rules);
    if (!parsed.ok()) {
      // The binding errors of the lines that parsed are reported with the syntax errors.
      expr::BindOptions bo;
      bo.overrides = overrides;
      expr::BindResult bound = expr::bind(parsed, rule_columns(data), bo);
      throw InputError(std::move(bound.diagnostics), parsed.file.text);
    }
    base = bind_at(parsed.file, data, overrides);
    if (spec.limit_from) limit_from = load_rules(*spec.limit_from, data);
    if (spec.goal.match) match = load_rules(*spec.goal.match, data);
    bool found = false;
    for (const auto& p : base->params) {
      names.push_back(p.name);
      if (p.name == spec.param) {
        q0 = p.value;
        found = true;
      }
    }
    if (!found) {
      auto m = closest_match(spec.param, names);
      fail("unknown-param", fmt::format("{} has no param '{}'", spec.rules.path, spec.param),
           m ? fmt::format("did you mean '{}'?", *m)
             : fmt::format("params: {}", fmt::join(names, ", ")));
    }
    if (spec.scan_param && std::find(names.begin(), names.end(), *spec.scan_param) == names.end()) {
      fail("unknown-param", fmt::format("{} has no param '{}'", spec.rules.path, *spec.scan_param));
    }
  });
  const grammar::RuleFile& f = parsed.file;
  if (match) {
    LimitSpec any;
    any.value = 0.0;
    spec.goal.included =
        screen_all(spec, data, *match, any).report.rule_sets.front().counts.included;
    spec.goal.asked =
        fmt::format("{} {} (which includes {})", spec.goal.asked, match->path, spec.goal.included);
  }
  LimitSpec limit_spec;
  limit_spec.value = spec.limit;
  limit_spec.reference = limit_from ? &*limit_from : nullptr;
  limit_spec.percentile = spec.percentile;

  // The limit threshold, held fixed while tuning: given, from a reference, or from
  // the rule set as written.
  std::string source;
  double limit;
  {
    const ScreenRun run = screen_all(spec, data, *base, limit_spec);
    limit = run.report.limit;
    source = run.report.limit_source;
    if (spec.goal.kind == TuneGoal::Kind::included) {
      // Nothing included leaves the switch-over undefined, and no count above the valid
      // rows exists: say so rather than search.
      const std::int64_t valid = run.report.rule_sets.front().counts.valid;
      if (spec.goal.included < 1 || spec.goal.included > valid) {
        impossible(spec.goal,
                   fmt::format("a count from 1 to {} (the valid setups of {}) can be asked for",
                               valid, data.path()));
      }
    }
  }

  TuneResult result;
  result.param = spec.param;
  result.limit_source = source;
  const int req = additive_requirement(f, spec.param);
  auto solve_one = [&](std::map<std::string, double> ov) {
    const Solved s = req >= 0 ? solve_exact(spec, f, data, ov, req, limit)
                              : solve_search(spec, f, data, ov, q0, limit);
    result.method = s.method;
    ov[spec.param] = s.value;
    const Verified v = verify(spec, f, data, ov, limit);
    TunePoint p;
    p.params = ov;
    p.lo = s.lo;
    p.hi = s.hi;
    p.included = v.included;
    p.rpi = v.rpi;
    p.limit = limit;
    p.achieved = spec.goal.kind == TuneGoal::Kind::min_rpi ||
                 (s.achieved && v.included == spec.goal.included);
    return p;
  };

  if (!spec.scan_param) {
    result.best = solve_one(overrides);
    return result;
  }
  bool have = false;
  for (int i = 0; i < std::max(1, spec.scan_steps); ++i) {
    const double m = spec.scan_steps <= 1
                         ? spec.scan_lo
                         : spec.scan_lo + (spec.scan_hi - spec.scan_lo) * i / (spec.scan_steps - 1);
    auto ov = overrides;
    ov[*spec.scan_param] = m;
    TunePoint p = solve_one(ov);
    result.scan.push_back(p);
    if (p.achieved && (!have || p.rpi < result.best.rpi)) {
      result.best = p;
      have = true;
    }
  }
  if (!have) result.best = result.scan.front();
  return result;
}

void write_params(const std::string& rules_path, const std::map<std::string, double>& values) {
  grammar::ParseResult parsed = grammar::parse_rule_file(rules_path);
  if (!parsed.ok()) throw InputError(std::move(parsed.diagnostics), parsed.file.text);
  std::string text = parsed.file.text;
  // Replace from the end so that earlier offsets stay valid.
  std::vector<std::pair<grammar::TextSpan, std::string>> edits;
  for (const auto& st : parsed.file.statements) {
    if (st.kind != grammar::StatementKind::param) continue;
    if (auto it = values.find(st.name); it != values.end())
      edits.emplace_back(st.expr.span, fmt::format("{}", it->second));
  }
  std::sort(edits.begin(), edits.end(),
            [](const auto& a, const auto& b) { return a.first.begin > b.first.begin; });
  for (const auto& [span, value] : edits) text.replace(span.begin, span.end - span.begin, value);
  io::write_file_atomically(rules_path, text);
}

}  // namespace mountscreen::screen
