#include "engine/discover/suggest.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>

#include "engine/io/atomic_file.hpp"

namespace mountscreen::discover {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::size_t kSampleRows = 12000;
constexpr std::size_t kRefinedPairs = 12;

// The rows of one pair (x, y valid, metric valid, in the part), standardised, each
// row's s buffer and whether it is good (metric <= the threshold scored at).
struct PairRows {
  std::vector<double> x, y;  // standardised
  std::vector<std::uint8_t> good;
  std::vector<std::uint8_t> pass;  // --terms 2: the extra limit holds (empty: all)
  double mx = 0, sx = 1, my = 0, sy = 1;
  std::int64_t bt = 0;  // good rows
};

struct Scored {
  double theta = 0.0;
  std::int64_t g = -1;
};

// The threshold scored at over these metric values at inclusion n (the n-th smallest
// for the switch-over; the limit otherwise).
double good_threshold(std::vector<double> m, std::size_t n, Objective o, double limit) {
  if (o == Objective::limit) return limit;
  std::nth_element(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(n - 1), m.end());
  return m[n - 1];
}

PairRows gather(const Table& t, std::size_t a, std::size_t b, const std::vector<std::size_t>& rows,
                const std::vector<double>* extra = nullptr) {
  PairRows p;
  const auto& xa = t.values[a];
  const auto& yb = t.values[b];
  for (const std::size_t i : rows) {
    if (std::isnan(xa[i]) || std::isnan(yb[i]) || std::isnan(t.metric[i])) continue;
    if (extra != nullptr && std::isnan((*extra)[i])) continue;
    p.x.push_back(xa[i]);
    p.y.push_back(yb[i]);
  }
  auto standardise = [](std::vector<double>& v, double& mean, double& sd) {
    double s = 0, ss = 0;
    for (const double x : v) s += x;
    mean = s / static_cast<double>(v.size());
    for (const double x : v) ss += (x - mean) * (x - mean);
    sd = std::sqrt(ss / static_cast<double>(v.size()));
    if (!(sd > 0)) sd = 1;
    for (double& x : v) x = (x - mean) / sd;
  };
  if (p.x.size() < 2) return p;
  standardise(p.x, p.mx, p.sx);
  standardise(p.y, p.my, p.sy);
  return p;
}

void mark_good(PairRows& p, const Table& t, std::size_t a, std::size_t b,
               const std::vector<std::size_t>& rows, double threshold,
               const std::vector<double>* extra) {
  p.good.clear();
  p.bt = 0;
  for (const std::size_t i : rows) {
    if (std::isnan(t.values[a][i]) || std::isnan(t.values[b][i]) || std::isnan(t.metric[i]))
      continue;
    if (extra != nullptr && std::isnan((*extra)[i])) continue;
    const bool g = t.metric[i] <= threshold;
    p.good.push_back(g ? 1 : 0);
    p.bt += g ? 1 : 0;
  }
}

// G at direction theta: among the rows passing the extra limit, the n smallest s.
std::int64_t score_theta(const PairRows& p, double theta, std::size_t n, std::vector<double>& buf) {
  const double c = std::cos(theta), s = std::sin(theta);
  const std::size_t rows = p.x.size();
  buf.resize(rows);
  std::size_t k = 0;
  if (p.pass.empty()) {
    for (std::size_t i = 0; i < rows; ++i)
      buf[i] = with_flag(c * p.y[i] - s * p.x[i], p.good[i] != 0);
    k = rows;
  } else {
    for (std::size_t i = 0; i < rows; ++i) {
      if (p.pass[i]) buf[k++] = with_flag(c * p.y[i] - s * p.x[i], p.good[i] != 0);
    }
  }
  buf.resize(k);
  if (buf.size() <= n) return -1;
  return included_good(buf, n);
}

Scored sweep(const PairRows& p, std::size_t n, double from, double to, double step,
             std::vector<double>& buf) {
  Scored best;
  for (double th = from; th <= to + 1e-12; th += step) {
    const std::int64_t g = score_theta(p, th, n, buf);
    if (g > best.g) best = {th, g};
  }
  return best;
}

double rpi_of(std::int64_t g, std::int64_t n, std::int64_t bt) {
  return bt > 0 ? static_cast<double>(n + bt - 2 * g) / static_cast<double>(bt) : kNaN;
}

// The shortest decimal strictly between lo and hi (lo < hi), else their midpoint.
double shortest_between(double lo, double hi) {
  for (int digits = 1; digits <= 17; ++digits) {
    for (const double mid : {lo + (hi - lo) / 2.0}) {
      const double v = std::stod(fmt::format("{:.{}g}", mid, digits));
      if (v > lo && v < hi) return v;
    }
  }
  return lo + (hi - lo) / 2.0;
}

double round_significant(double v, int digits) {
  return std::stod(fmt::format("{:.{}g}", v, digits));
}

// The line over columns a (x) and b (y) at theta, in the form whose slope is the
// smaller: y direction m x + q, or x direction m y + q. q is solved afterwards.
Line line_at(const Table& t, std::size_t a, std::size_t b, const PairRows& p, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Line l;
  if (std::abs(c) >= std::abs(s)) {
    l.y = t.names[b];
    l.x = t.names[a];
    l.m = round_significant(p.sy / p.sx * s / c, 5);
    l.direction = c > 0 ? "<=" : ">=";
  } else {
    l.y = t.names[a];
    l.x = t.names[b];
    l.m = round_significant(p.sx / p.sy * c / s, 5);
    l.direction = s < 0 ? "<=" : ">=";
  }
  return l;
}

bool extra_holds(const ExtraLimit& e, double v) {
  return e.direction == "<=" ? v <= e.threshold : v >= e.threshold;
}

// q such that the line includes exactly n of the rows (metric, x, y, extra valid; the
// extra limit holding), or false when the rows cannot give n.
bool solve_q(const Table& t, Line& l, const std::optional<ExtraLimit>& extra, std::int64_t n) {
  const auto& y = t.column(l.y);
  const auto& x = t.column(l.x);
  const std::vector<double>* e = extra ? &t.column(extra->column) : nullptr;
  std::vector<double> d;
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (std::isnan(y[i]) || std::isnan(x[i]) || std::isnan(t.metric[i])) continue;
    if (e != nullptr && (std::isnan((*e)[i]) || !extra_holds(*extra, (*e)[i]))) continue;
    d.push_back(y[i] - l.m * x[i]);  // the rule holds when y <= m*x + q, i.e. d <= q
  }
  const auto k = static_cast<std::size_t>(n);
  if (n < 1 || k >= d.size()) return false;
  if (l.direction == "<=") {
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k - 1), d.end());
    const double in = d[k - 1];
    const double out = *std::min_element(d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    l.q = in < out ? shortest_between(in, out) : in;
  } else {
    const std::size_t g = d.size() - k;
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(g), d.end());
    const double in = d[g];
    const double out = *std::max_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(g));
    l.q = out < in ? shortest_between(out, in) : in;
  }
  return true;
}

// The figures of the rows of `rows` restricted to a mask (1: counted).
Figures part_figures(const screen::RuleSetRows& rows, const RowMask& mask, double limit) {
  screen::RuleSetRows r;
  r.n_rows = rows.n_rows;
  r.metric.assign(rows.metric.begin(), rows.metric.end());
  r.flags.resize(rows.flags.size());
  for (std::size_t i = 0; i < rows.flags.size(); ++i)
    r.flags[i] = mask.empty() || mask[i] ? rows.flags[i] : 0;
  Figures f;
  f.counts = screen::count(r);
  f.switch_over = screen::switchover(r);
  if (!std::isnan(limit)) f.limit = screen::at_threshold(r, limit);
  return f;
}

std::optional<Interval> interval(std::vector<double> v) {
  std::erase_if(v, [](double x) { return std::isnan(x); });
  if (v.empty()) return std::nullopt;
  return Interval{screen::percentile(v, 2.5), screen::percentile(v, 97.5)};
}

Bootstrap bootstrap(const screen::RuleSetRows& rule, const screen::RuleSetRows* ref, double limit,
                    int resamples, std::uint64_t seed, exec::Executor* executor) {
  Bootstrap b;
  b.resamples = resamples;
  if (resamples <= 0) return b;
  const std::size_t n = rule.flags.size();
  std::vector<double> so(static_cast<std::size_t>(resamples), kNaN), li(so), dso(so), dli(so);
  parallel_for(static_cast<std::size_t>(resamples), executor, [&](std::size_t k) {
    std::mt19937_64 rng(seed * 1000003u + k);
    std::uniform_int_distribution<std::size_t> pick(0, n - 1);
    screen::RuleSetRows a, r;
    a.n_rows = r.n_rows = n;
    a.metric.resize(n);
    a.flags.resize(n);
    if (ref != nullptr) {
      r.metric.resize(n);
      r.flags.resize(n);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = pick(rng);
      a.metric[i] = rule.metric[j];
      a.flags[i] = rule.flags[j];
      if (ref != nullptr) {
        r.metric[i] = ref->metric[j];
        r.flags[i] = ref->flags[j];
      }
    }
    const auto s = screen::switchover(a);
    so[k] = s.defined ? s.at.rpi : kNaN;
    if (!std::isnan(limit)) li[k] = screen::at_threshold(a, limit).rpi;
    if (ref != nullptr) {
      const auto sr = screen::switchover(r);
      dso[k] = sr.defined ? so[k] - sr.at.rpi : kNaN;
      if (!std::isnan(limit)) dli[k] = li[k] - screen::at_threshold(r, limit).rpi;
    }
  });
  b.switch_over_rpi = interval(so);
  b.limit_rpi = interval(li);
  if (ref != nullptr) {
    b.switch_over_delta = interval(dso);
    b.limit_delta = interval(dli);
  }
  return b;
}

std::string fmt_num(double v) { return fmt::format("{}", v); }

}  // namespace

std::string line_text(const Line& l) {
  return fmt::format("{} {} {} * {} {} {}", l.y, l.direction, fmt_num(l.m), l.x,
                     l.q < 0 ? "-" : "+", fmt_num(std::abs(l.q)));
}

std::string rpi_text(const Figures& f, bool limit) {
  if (limit) return f.limit ? fmt::format("{:.4f}", f.limit->rpi) : "-";
  return f.switch_over.defined ? fmt::format("{:.4f}", f.switch_over.at.rpi) : "-";
}

std::string candidate_text(const Candidate& c) {
  std::string s = line_text(c.line);
  if (c.extra)
    s += fmt::format(" and {} {} {}", c.extra->column, c.extra->direction,
                     fmt_num(c.extra->threshold));
  return s;
}

double with_flag(double s, bool good) {
  const std::uint64_t bits =
      (std::bit_cast<std::uint64_t>(s) & ~std::uint64_t{1}) | (good ? 1u : 0u);
  return std::bit_cast<double>(bits);
}

std::int64_t included_good(std::vector<double>& s, std::size_t n) {
  std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(n - 1), s.end());
  std::int64_t g = 0;
  for (std::size_t i = 0; i < n; ++i)
    g += static_cast<std::int64_t>(std::bit_cast<std::uint64_t>(s[i]) & 1u);
  return g;
}

std::string rule_text(const std::string& metric, const Line& line,
                      const std::optional<ExtraLimit>& extra,
                      const std::vector<std::string>& comments, const std::string& unit_y,
                      const std::string& unit_x) {
  std::string out;
  for (const auto& c : comments) out += c.empty() ? "#\n" : "# " + c + "\n";
  out += fmt::format("metric {}\n", metric);
  const std::string per = unit_y.empty() && unit_x.empty()
                              ? ""
                              : fmt::format("{} per {}: ", unit_y.empty() ? "1" : unit_y,
                                            unit_x.empty() ? "1" : unit_x);
  out += fmt::format("param m = {}  # {}slope of the line\n", fmt_num(line.m), per);
  out += fmt::format("param q = {}  # {}offset of the line\n", fmt_num(line.q),
                     unit_y.empty() ? "" : unit_y + ": ");
  if (extra)
    out +=
        fmt::format("param t = {}  # threshold of the single limit\n", fmt_num(extra->threshold));
  out += fmt::format("require line: {} {} m * {} + q\n", line.y, line.direction, line.x);
  if (extra) out += fmt::format("require limit: {} {} t\n", extra->column, extra->direction);
  return out;
}

SuggestResult suggest(const io::Dataset& data, const SuggestRequest& req) {
  SuggestResult res;
  res.dataset = data.path();
  res.n_rows = data.num_rows();
  res.target = req.target;
  res.objective = req.objective;
  res.terms = req.terms;
  const Target& target = req.target;

  // The split, by id.
  Table ids = read_table(data, target.metric, {});
  const std::size_t rows = ids.metric.size();
  RowMask search(rows, 1), check(rows, 0);
  std::int64_t search_valid = 0, all_valid = 0, search_ref = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    if (req.holdout > 0 && in_check_part(ids.ids[i], req.holdout, req.seed)) {
      search[i] = 0;
      check[i] = 1;
    }
    const bool valid = !std::isnan(ids.metric[i]);
    all_valid += valid ? 1 : 0;
    search_valid += valid && search[i] ? 1 : 0;
    if (!target.reference_flags.empty() && search[i] &&
        (target.reference_flags[i] & screen::kIncluded))
      ++search_ref;
  }
  res.search_n = target.reference_flags.empty()
                     ? static_cast<std::int64_t>(std::llround(
                           static_cast<double>(target.n) * static_cast<double>(search_valid) /
                           static_cast<double>(std::max<std::int64_t>(all_valid, 1))))
                     : search_ref;
  check_inclusion(res.search_n, search_valid, "on the search part");

  // The columns: the top K of the ranking on the search part.
  RankRequest rr;
  rr.target = target;
  rr.target.n = res.search_n;
  rr.params = req.params;
  rr.objective = req.objective;
  rr.executor = req.executor;
  rr.rows = search;
  res.ranking = rank(data, rr);
  std::vector<std::string> names;
  for (std::size_t i = 0; i < res.ranking.columns.size() && i < req.top_k; ++i)
    names.push_back(res.ranking.columns[i].column);
  if (names.size() < 2) {
    bad_input("discover-no-column",
              fmt::format("{} has fewer than two columns to pair", data.path()),
              "a line needs two non-constant numeric columns");
  }
  const Table t = read_table(data, target.metric, names);

  // The rows of the search part and its sample.
  std::vector<std::size_t> search_rows, sample_rows;
  const double share = static_cast<double>(kSampleRows) /
                       static_cast<double>(std::max<std::int64_t>(search_valid, 1));
  for (std::size_t i = 0; i < rows; ++i) {
    if (!search[i] || std::isnan(t.metric[i])) continue;
    search_rows.push_back(i);
    if (share >= 1.0 || id_uniform(t.ids[i], req.seed + 1) < share) sample_rows.push_back(i);
  }
  const auto n_of = [&](std::size_t part_rows) {
    return static_cast<std::size_t>(std::max<std::int64_t>(
        1, std::llround(static_cast<double>(res.search_n) * static_cast<double>(part_rows) /
                        static_cast<double>(search_rows.size()))));
  };

  // Stage 1: every pair on the sample.
  struct PairScore {
    std::size_t a = 0, b = 0;
    Scored best;
    double rpi = kNaN;
  };
  std::vector<PairScore> pairs;
  for (std::size_t a = 0; a < names.size(); ++a)
    for (std::size_t b = a + 1; b < names.size(); ++b) pairs.push_back({a, b, {}, kNaN});
  res.pairs = pairs.size();
  res.columns = names.size();
  res.searched = names;
  parallel_for(pairs.size(), req.executor, [&](std::size_t k) {
    PairScore& ps = pairs[k];
    PairRows p = gather(t, ps.a, ps.b, sample_rows);
    if (p.x.size() < 3) return;
    const std::size_t n = std::min(n_of(p.x.size()), p.x.size() - 1);
    std::vector<double> m;
    for (const std::size_t i : sample_rows)
      if (!std::isnan(t.values[ps.a][i]) && !std::isnan(t.values[ps.b][i]))
        m.push_back(t.metric[i]);
    mark_good(p, t, ps.a, ps.b, sample_rows, good_threshold(m, n, req.objective, target.limit),
              nullptr);
    std::vector<double> buf;
    const Scored coarse = sweep(p, n, 0.0, 2 * std::numbers::pi - 4 * kDeg, 4 * kDeg, buf);
    ps.best = sweep(p, n, coarse.theta - 3.5 * kDeg, coarse.theta + 3.5 * kDeg, 0.5 * kDeg, buf);
    ps.rpi = rpi_of(ps.best.g, static_cast<std::int64_t>(n), p.bt);
  });
  std::stable_sort(pairs.begin(), pairs.end(), [](const PairScore& x, const PairScore& y) {
    return !std::isnan(x.rpi) && (std::isnan(y.rpi) || x.rpi < y.rpi);
  });

  // Stage 2: the best pairs on the whole search part.
  const std::size_t refined = std::min(std::max(kRefinedPairs, req.candidates), pairs.size());
  struct Refined {
    std::size_t a = 0, b = 0;
    Scored best;
    std::int64_t n = 0, bt = 0;
    double rpi = kNaN;
    PairRows rows;
  };
  std::vector<Refined> fine(refined);
  parallel_for(refined, req.executor, [&](std::size_t k) {
    Refined& f = fine[k];
    f.a = pairs[k].a;
    f.b = pairs[k].b;
    if (pairs[k].best.g < 0) return;
    PairRows p = gather(t, f.a, f.b, search_rows);
    std::vector<double> m;
    for (const std::size_t i : search_rows)
      if (!std::isnan(t.values[f.a][i]) && !std::isnan(t.values[f.b][i])) m.push_back(t.metric[i]);
    const auto n = static_cast<std::size_t>(res.search_n);
    if (n >= p.x.size()) return;
    mark_good(p, t, f.a, f.b, search_rows, good_threshold(m, n, req.objective, target.limit),
              nullptr);
    std::vector<double> buf;
    const double th = pairs[k].best.theta;
    const Scored s1 = sweep(p, n, th - 1.5 * kDeg, th + 1.5 * kDeg, 0.1 * kDeg, buf);
    f.best = sweep(p, n, s1.theta - 0.1 * kDeg, s1.theta + 0.1 * kDeg, 0.01 * kDeg, buf);
    f.n = static_cast<std::int64_t>(n);
    f.bt = p.bt;
    f.rpi = rpi_of(f.best.g, f.n, f.bt);
    f.rows = std::move(p);
  });
  std::stable_sort(fine.begin(), fine.end(), [](const Refined& x, const Refined& y) {
    return !std::isnan(x.rpi) && (std::isnan(y.rpi) || x.rpi < y.rpi);
  });
  // Only the candidates' directions and scales are needed from here on (and the
  // winner's rows for --terms 2).
  for (std::size_t k = 1; k < fine.size(); ++k) {
    fine[k].rows.x = {};
    fine[k].rows.y = {};
    fine[k].rows.good = {};
  }
  if (fine.empty() || std::isnan(fine.front().rpi)) {
    bad_input("discover-no-column", "no pair of columns can include the target number of setups",
              "check the inclusion (--included, --match-included) against the valid rows");
  }

  // --terms 2: the winner's line and one single limit on another column.
  std::optional<ExtraLimit> extra;
  double extra_theta = fine.front().best.theta;
  if (req.terms >= 2) {
    Refined& w = fine.front();
    double best_rpi = w.rpi;
    const auto n = static_cast<std::size_t>(w.n);
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (c == w.a || c == w.b) continue;
      // The column over the pair's rows (a NaN there: the row fails the limit).
      std::vector<double> v;
      for (const std::size_t i : search_rows)
        if (!std::isnan(t.values[w.a][i]) && !std::isnan(t.values[w.b][i]))
          v.push_back(t.values[c][i]);
      std::vector<double> sorted;
      for (const double x : v)
        if (!std::isnan(x)) sorted.push_back(x);
      std::sort(sorted.begin(), sorted.end());
      if (sorted.size() <= n) continue;
      for (const char* dir : {"<=", ">="}) {
        for (const double keep : {0.995, 0.99, 0.98, 0.96, 0.93, 0.9, 0.85, 0.8, 0.7}) {
          const auto kept = static_cast<std::size_t>(keep * static_cast<double>(sorted.size()));
          if (kept <= n || kept >= sorted.size()) continue;
          const bool le = std::string(dir) == "<=";
          const double thr =
              le ? sorted[kept - 1] + (sorted[kept] - sorted[kept - 1]) / 2.0
                 : sorted[sorted.size() - kept - 1] +
                       (sorted[sorted.size() - kept] - sorted[sorted.size() - kept - 1]) / 2.0;
          const ExtraLimit e{names[c], dir, thr};
          w.rows.pass.assign(v.size(), 0);
          for (std::size_t i = 0; i < v.size(); ++i)
            w.rows.pass[i] = !std::isnan(v[i]) && extra_holds(e, v[i]);
          std::vector<double> buf;
          const Scored s = sweep(w.rows, n, w.best.theta - 1.0 * kDeg, w.best.theta + 1.0 * kDeg,
                                 0.25 * kDeg, buf);
          const double rpi = rpi_of(s.g, w.n, w.bt);
          if (!std::isnan(rpi) && rpi < best_rpi - 1e-12) {
            best_rpi = rpi;
            extra = e;
            extra_theta = s.theta;
          }
        }
      }
    }
    w.rows.pass.clear();
  }

  // The candidates: lines, q solved on the whole dataset at n.
  for (std::size_t k = 0; k < fine.size() && res.candidates.size() < req.candidates; ++k) {
    const Refined& f = fine[k];
    if (std::isnan(f.rpi)) continue;
    Candidate c;
    c.theta = k == 0 ? extra_theta : f.best.theta;
    c.line = line_at(t, f.a, f.b, f.rows, c.theta);
    if (k == 0) c.extra = extra;
    if (!solve_q(t, c.line, c.extra, target.n)) continue;
    // Figures on the search part (exact, with screen's metrics).
    Scorer sc(t.metric);
    const auto& yv = t.column(c.line.y);
    const auto& xv = t.column(c.line.x);
    const std::vector<double>* ev = c.extra ? &t.column(c.extra->column) : nullptr;
    for (std::size_t i = 0; i < rows; ++i) {
      const bool valid = search[i] && !std::isnan(t.metric[i]) && !std::isnan(yv[i]) &&
                         !std::isnan(xv[i]) && (ev == nullptr || !std::isnan((*ev)[i]));
      const double rhs = c.line.m * xv[i] + c.line.q;
      bool in = c.line.direction == "<=" ? yv[i] <= rhs : yv[i] >= rhs;
      if (ev != nullptr) in = in && extra_holds(*c.extra, (*ev)[i]);
      sc.flags()[i] =
          static_cast<std::uint8_t>(valid ? screen::kValid | (in ? screen::kIncluded : 0) : 0);
    }
    c.search = sc.score(target.limit);
    // A pair of twins (or of columns proportional row for row) gives the same included
    // set again: listed once.
    const bool again =
        std::any_of(res.candidates.begin(), res.candidates.end(), [&](const Candidate& o) {
          return o.search.counts.included == c.search.counts.included &&
                 o.search.switch_over.at.at_i == c.search.switch_over.at.at_i &&
                 o.search.switch_over.at.bt_e == c.search.switch_over.at.bt_e &&
                 (!o.search.limit || o.search.limit->at_i == c.search.limit->at_i);
        });
    if (!again) res.candidates.push_back(std::move(c));
  }
  if (res.candidates.empty()) {
    bad_input("discover-no-column",
              "no line over the searched pairs includes the target number of setups",
              "check the inclusion against the valid rows");
  }

  // The winner, written and measured as `screen compare REF.req it DATA --limit-from REF.req`.
  const Candidate& w = res.candidates.front();
  std::vector<std::string> comments = {
      "Suggested by `screen suggest` (docs/discovery.md): the line over a pair of quantities that",
      fmt::format("includes {} setups ({}) with the lowest {} RPI found.", target.n,
                  target.n_source, objective_name(req.objective)),
      fmt::format("Dataset: {} ({} rows); searched {} pairs of the top {} ranked columns",
                  data.path(), res.n_rows, res.pairs, names.size()),
      fmt::format("on the search part ({} of the rows by id, seed {}; --holdout {:g}).",
                  1.0 - req.holdout, req.seed, req.holdout),
  };
  if (!req.command.empty()) comments.push_back("  " + req.command);
  comments.emplace_back("");
  comments.emplace_back("Runners-up (switch-over RPI / limit RPI on the search part):");
  for (std::size_t k = 1; k < res.candidates.size() && k < 6; ++k) {
    const Candidate& c = res.candidates[k];
    comments.push_back(fmt::format("  {}   {} / {}", line_text(c.line), rpi_text(c.search, false),
                                   rpi_text(c.search, true)));
  }
  const std::string head = rule_text(target.metric, w.line, w.extra, comments,
                                     column_unit(data, w.line.y), column_unit(data, w.line.x));
  io::write_file_atomically(req.rule_path, head);
  expr::RuleSet rule = screen::load_rules(req.rule_path, data);
  std::optional<expr::RuleSet> ref;
  std::vector<const expr::RuleSet*> sets;
  if (!target.reference.empty()) {
    ref = screen::load_rules(target.reference, data);
    sets.push_back(&*ref);
  }
  sets.push_back(&rule);
  // The limit as `--limit-from` or `--limit` gives it, so the figures (and the words for
  // the limit's source) are those compare prints.
  screen::LimitSpec ls;
  std::optional<expr::RuleSet> limit_ref;
  if (!target.limit_reference.empty()) {
    limit_ref = screen::load_rules(target.limit_reference, data);
    ls.reference = &*limit_ref;
    ls.percentile = target.percentile;
  } else if (!std::isnan(target.limit)) {
    ls.value = target.limit;
  }
  screen::ScreenOptions so;
  so.executor = req.executor;
  screen::ScreenRun run = screen::run_screen(sets, data, ls, so);
  // Figures on each part, and the comments with them.
  const screen::RuleSetRows& rule_rows = run.rows.back();
  const screen::RuleSetRows* ref_rows = ref ? &run.rows.front() : nullptr;
  std::vector<std::pair<std::string, const RowMask*>> masks = {{"search", &search}};
  if (req.holdout > 0) masks.emplace_back("check", &check);
  const RowMask all;
  masks.emplace_back("whole", &all);
  std::string figures = "\n# Figures (included; switch-over T* and RPI; limit RPI";
  figures += ref ? fmt::format("; {} beside):\n", target.reference) : "):\n";
  for (const auto& [name, mask] : masks) {
    PartFigures pf;
    pf.part = name;
    pf.rule = part_figures(rule_rows, *mask, target.limit);
    pf.rows = mask->empty() ? static_cast<std::int64_t>(rows)
                            : static_cast<std::int64_t>(std::count(mask->begin(), mask->end(), 1));
    if (ref_rows != nullptr) pf.reference = part_figures(*ref_rows, *mask, target.limit);
    auto line = [&](const Figures& f) {
      return fmt::format(
          "{} incl, T* {}, RPI {}, limit RPI {}", f.counts.included,
          f.switch_over.defined ? fmt::format("{:.6g}", f.switch_over.at.threshold) : "-",
          rpi_text(f, false), rpi_text(f, true));
    };
    figures += fmt::format("#   {:<6} {:>8} rows: {}", name, pf.rows, line(pf.rule));
    if (pf.reference) figures += fmt::format("   (reference: {})", line(*pf.reference));
    figures += "\n";
    res.parts.push_back(std::move(pf));
  }
  res.bootstrap =
      bootstrap(rule_rows, ref_rows, target.limit, req.bootstrap, req.seed, req.executor);
  if (res.bootstrap.switch_over_rpi) {
    figures += fmt::format(
        "#   bootstrap ({} resamples), 95 % interval of the switch-over RPI: [{:.4f}, {:.4f}]\n",
        res.bootstrap.resamples, res.bootstrap.switch_over_rpi->lo,
        res.bootstrap.switch_over_rpi->hi);
  }
  // The figures go after the rule's first comment block, before `metric`.
  const auto at = head.find("\nmetric ");
  res.rule_text = head.substr(0, at) + figures.substr(0, figures.size() - 1) + head.substr(at);
  io::write_file_atomically(req.rule_path, res.rule_text);
  res.compare = std::move(run.report);
  for (auto& rs : res.compare.rule_sets)
    rs.path = rs.path == req.rule_path ? req.rule_path : rs.path;
  res.target.reference_flags.clear();
  return res;
}

}  // namespace mountscreen::discover
