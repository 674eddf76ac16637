// Computes what the report shows (bins, samples, boundaries) from the screening run
// and the dataset; report_page.cpp lays it out as HTML.
#include "engine/report/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <ctime>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <span>

#include "engine/diag/diagnostic.hpp"
#include "engine/diag/suggest.hpp"
#include "engine/expr/reference.hpp"
#include "engine/report/json_number.hpp"
#include "report_page.hpp"

namespace mountscreen::report {

namespace {

using json = nlohmann::ordered_json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Slots in order of first appearance.
void collect_slots(const expr::BoundExpr& e, std::vector<int>& out) {
  if (e.op == expr::Op::column && std::find(out.begin(), out.end(), e.slot) == out.end())
    out.push_back(e.slot);
  for (const auto& a : e.args) collect_slots(a, out);
}

std::vector<std::string> columns_of(const expr::RuleSet& rules, const expr::BoundExpr& e) {
  std::vector<int> slots;
  collect_slots(e, slots);
  std::vector<std::string> names;
  for (int s : slots) names.push_back(rules.columns[static_cast<std::size_t>(s)]);
  return names;
}

// A "nice" bin width (1, 2, 2.5 or 5 times a power of ten) near range/target.
double nice_step(double range, int target) {
  if (!(range > 0.0)) return 1.0;
  const double raw = range / target;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

// splitmix64: a fixed, seedless hash that orders rows for sampling reproducibly.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The k rows of `rows` with the smallest hashes (a uniform sample without replacement).
std::vector<std::size_t> take(std::vector<std::size_t> rows, std::size_t k) {
  if (rows.size() <= k) return rows;
  std::nth_element(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(k), rows.end(),
                   [](std::size_t a, std::size_t b) { return mix(a) < mix(b); });
  rows.resize(k);
  return rows;
}

double median_abs(std::vector<double> v) {
  std::erase_if(v, [](double x) { return !std::isfinite(x); });
  if (v.empty()) return 1.0;
  for (auto& x : v) x = std::abs(x);
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid > 0.0 ? *mid : 1.0;
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t a = bytes[i], b = i + 1 < bytes.size() ? bytes[i + 1] : 0u,
                        c = i + 2 < bytes.size() ? bytes[i + 2] : 0u;
    const std::uint32_t w = (a << 16) | (b << 8) | c;
    out += kAlphabet[(w >> 18) & 63];
    out += kAlphabet[(w >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(w >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[w & 63] : '=';
  }
  return out;
}

// A sample column for the page, compact: each value as a 16-bit code over [lo, hi]
// (value = lo + code * (hi - lo) / 65534; 65535 = missing), little-endian, base64.
// The grid is 1/65534 of the plotted range, a hundredth of a pixel at the chart's
// width; the page rebuilds the rows from the columns.
constexpr std::uint16_t kMissingCode = 65535;
constexpr double kCodes = 65534.0;

json quantised(const std::vector<double>& v) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double x : v) {
    if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  }
  if (!std::isfinite(lo)) lo = hi = 0.0;
  std::vector<std::uint8_t> bytes;
  bytes.reserve(2 * v.size());
  for (double x : v) {
    const auto code = !std::isfinite(x) ? kMissingCode
                      : hi > lo
                          ? static_cast<std::uint16_t>(std::lround((x - lo) / (hi - lo) * kCodes))
                          : std::uint16_t{0};
    bytes.push_back(static_cast<std::uint8_t>(code & 0xff));
    bytes.push_back(static_cast<std::uint8_t>(code >> 8));
  }
  return {{"lo", lo}, {"hi", hi}, {"codes", base64(bytes)}};
}

// The f-quantile of the finite values (the colour scale's clamp range).
double quantile(std::vector<double> v, double f) {
  std::erase_if(v, [](double x) { return !std::isfinite(x); });
  if (v.empty()) return kNaN;
  const std::size_t k = std::min(
      v.size() - 1, static_cast<std::size_t>(std::floor(f * static_cast<double>(v.size()))));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

// Where a requirement's condition flips in the (x, y) plane, as line segments:
// the margin (expr::margin, positive = holds) is sampled along y at fixed x (and
// along x when the condition depends on x only), and every sign change is refined by
// bisection. Requirements that read other columns cannot be drawn in this plane.
json boundary(const expr::RuleSet& rules, const expr::Requirement& req, const ScatterPair& p,
              double x0, double x1, double y0, double y1) {
  const auto names = columns_of(rules, req.condition);
  bool uses_x = false, uses_y = false;
  for (const auto& n : names) {
    if (n == p.x)
      uses_x = true;
    else if (n == p.y)
      uses_y = true;
    else
      return nullptr;
  }
  if (!uses_x && !uses_y) return nullptr;
  std::vector<double> row(rules.columns.size(), kNaN);
  auto f = [&](double x, double y) {
    for (std::size_t s = 0; s < rules.columns.size(); ++s) {
      if (rules.columns[s] == p.x)
        row[s] = x;
      else if (rules.columns[s] == p.y)
        row[s] = y;
    }
    return expr::margin(req.condition, row);
  };
  // Roots of g on [a, b], scanned in n steps.
  auto roots = [](auto&& g, double a, double b, int n) {
    std::vector<double> out;
    double prev_t = a, prev = g(a);
    for (int i = 1; i <= n; ++i) {
      const double t = a + (b - a) * i / n;
      const double v = g(t);
      if (std::isfinite(prev) && std::isfinite(v) && ((prev > 0) != (v > 0))) {
        double lo = prev_t, hi = t, glo = prev;
        for (int k = 0; k < 60; ++k) {
          const double mid = 0.5 * (lo + hi);
          const double gm = g(mid);
          if ((gm > 0) == (glo > 0))
            lo = mid, glo = gm;
          else
            hi = mid;
        }
        out.push_back(0.5 * (lo + hi));
      }
      prev_t = t, prev = v;
    }
    return out;
  };
  json pts = json::array();
  auto add = [&](int seg, double x, double y) {
    pts.push_back({{"seg", seg}, {"x", x}, {"y", y}});
  };
  if (!uses_y) {  // vertical lines
    int seg = 0;
    for (double r : roots([&](double x) { return f(x, 0.5 * (y0 + y1)); }, x0, x1, 400)) {
      add(seg, r, y0), add(seg, r, y1), ++seg;
    }
  } else {
    constexpr int kColumns = 240;
    int epoch = 0;
    std::size_t prev_count = 0;
    for (int i = 0; i <= kColumns; ++i) {
      const double x = x0 + (x1 - x0) * i / kColumns;
      const auto rs = roots([&](double y) { return f(x, y); }, y0, y1, 200);
      if (rs.size() != prev_count) ++epoch, prev_count = rs.size();
      for (std::size_t j = 0; j < rs.size(); ++j) add(epoch * 64 + static_cast<int>(j), x, rs[j]);
    }
  }
  if (pts.empty()) return nullptr;
  std::string text = req.span.end > req.span.begin && req.span.end <= rules.text.size()
                         ? rules.text.substr(req.span.begin, req.span.end - req.span.begin)
                         : req.label;
  return {{"label", req.label}, {"text", text}, {"points", std::move(pts)}};
}

std::string trim_path(const std::string& p) {
  const auto slash = p.find_last_of('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

// The spellings of one indexed-family column: the rule language's Gamma[5][1][5] or
// a dataset's Gamma_RY_TX_RY / Gamma_5_1_5, as {family, indices}; nullopt for a name
// that is not written as a family column.
struct FamilyName {
  std::string family;
  std::vector<int> indices;  // 1..6
};

std::optional<FamilyName> family_name(const std::string& name) {
  static const std::vector<std::string> dofs = {"TX", "TY", "TZ", "RX", "RY", "RZ"};
  auto index_of = [&](const std::string& part) -> int {
    const auto d = std::find(dofs.begin(), dofs.end(), part);
    if (d != dofs.end()) return static_cast<int>(d - dofs.begin()) + 1;
    return part.size() == 1 && part[0] >= '1' && part[0] <= '6' ? part[0] - '0' : 0;
  };
  FamilyName out;
  if (const auto open = name.find('['); open != std::string::npos) {  // Gamma[5][1][5]
    if (open == 0 || name.back() != ']') return std::nullopt;
    for (std::size_t pos = open; pos < name.size();) {
      const auto close = name.find(']', pos);
      if (name[pos] != '[' || close == std::string::npos) return std::nullopt;
      const int i = index_of(name.substr(pos + 1, close - pos - 1));
      if (i == 0) return std::nullopt;
      out.indices.push_back(i);
      pos = close + 1;
    }
    out.family = name.substr(0, open);
    return out;
  }
  std::string rest = name;  // Gamma_RY_TX_RY, Gamma_5_1_5: index suffixes from the end
  for (auto us = rest.rfind('_'); us != std::string::npos && us > 0 && out.indices.size() < 3;
       us = rest.rfind('_')) {
    const int i = index_of(rest.substr(us + 1));
    if (i == 0) break;
    out.indices.insert(out.indices.begin(), i);
    rest.resize(us);
  }
  if (out.indices.empty()) return std::nullopt;
  out.family = rest;
  return out;
}

// The names a --scatter name may stand for, in the order tried: as written, then as a
// family column with DOF and with numeric suffixes.
std::vector<std::string> spellings(const std::string& name) {
  static const std::vector<std::string> dofs = {"TX", "TY", "TZ", "RX", "RY", "RZ"};
  std::vector<std::string> out{name};
  if (const auto f = family_name(name)) {
    std::string by_dof = f->family, numeric = f->family;
    for (int i : f->indices)
      by_dof += "_" + dofs[static_cast<std::size_t>(i - 1)], numeric += "_" + std::to_string(i);
    for (auto& s : {by_dof, numeric}) {
      if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
    }
  }
  return out;
}

// A --scatter name as the rule language writes it (Gamma[5][1][5], Coupling[TX][RY])
// or as a dataset does (Gamma_RY_TX_RY, Gamma_5_1_5): the dataset's column, empty
// when none.
std::string resolve_column(const std::string& name, const io::Dataset& data) {
  for (const auto& s : spellings(name)) {
    if (data.has_column(s)) return s;
  }
  return {};
}

// report-unknown-column for `name`, with the closest column of the dataset (under any
// spelling of the name) as "did you mean".
Diagnostic unknown_column(const std::string& name, const io::Dataset& data) {
  std::vector<std::string> columns;
  for (const auto& c : data.columns()) columns.push_back(c.name);
  std::optional<std::string> best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const auto& s : spellings(name)) {
    if (auto m = closest_match(s, columns); m && edit_distance(s, *m) < best_distance) {
      best = m, best_distance = edit_distance(s, *m);
    }
  }
  // A family column is suggested in the spelling the user chose (Gamma[5][1][5] for
  // Gama[5][1][5], Gamma_5_1_5 for Gama_5_1_5), which resolves to the same column.
  const auto typed = family_name(name);
  const auto found = best ? family_name(*best) : std::nullopt;
  if (typed && found && typed->indices == found->indices)
    best = found->family + name.substr(typed->family.size());
  Diagnostic d;
  d.code = "report-unknown-column";
  d.message = fmt::format("no column '{}' in {}", name, data.path());
  d.hint =
      best ? fmt::format("did you mean '{}'?", *best)
           : "`screen inspect DATA` lists the columns; Gamma[5][1][5] and Gamma_RY_TX_RY both work";
  if (best) d.candidates = {*best};
  return d;
}

// "X,Y" split at its comma, each name trimmed of blanks, with its offset in `text`;
// nullopt unless there are exactly two non-empty names.
struct SplitPair {
  std::string x, y;
  std::size_t x_at = 0, y_at = 0;
};

std::optional<SplitPair> split_scatter(const std::string& text) {
  const auto comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos)
    return std::nullopt;
  auto trimmed = [&](std::size_t b, std::size_t e, std::string& out, std::size_t& at) {
    while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
    out = text.substr(b, e - b), at = b;
    return !out.empty();
  };
  SplitPair p;
  if (!trimmed(0, comma, p.x, p.x_at) || !trimmed(comma + 1, text.size(), p.y, p.y_at))
    return std::nullopt;
  return p;
}

Diagnostic bad_scatter(const std::string& text) {
  Diagnostic d;
  d.code = "bad-scatter";
  d.message = fmt::format("--scatter '{}' is not X,Y (two column names)", text);
  d.hint = "e.g. --scatter 'Gamma[5][1][5],EA_CG_z'";
  return d;
}

}  // namespace

ScatterPair parse_scatter(const std::string& text) {
  const auto p = split_scatter(text);
  if (!p) throw InputError(bad_scatter(text));
  return {p->x, p->y};
}

std::vector<ScatterPair> resolve_scatter(const std::vector<std::string>& options,
                                         const io::Dataset& data) {
  constexpr std::string_view kOption = "--scatter ";
  std::vector<ScatterPair> out;
  Diagnostics problems;
  std::string command_line;  // one line per --scatter, so each diagnostic points into its own
  for (std::size_t k = 0; k < options.size(); ++k) {
    const std::string& text = options[k];
    command_line += fmt::format("{}{}\n", kOption, text);
    auto at = [&](Diagnostic d, std::size_t offset, std::size_t length) {
      d.span.file = "command line";
      d.span.line = static_cast<std::uint32_t>(k + 1);
      d.span.column = static_cast<std::uint32_t>(kOption.size() + offset + 1);
      d.span.length = static_cast<std::uint32_t>(std::max<std::size_t>(1, length));
      problems.add(std::move(d));
    };
    const auto p = split_scatter(text);
    if (!p) {
      at(bad_scatter(text), 0, text.size());
      continue;
    }
    const ScatterPair r{resolve_column(p->x, data), resolve_column(p->y, data)};
    if (r.x.empty()) at(unknown_column(p->x, data), p->x_at, p->x.size());
    if (r.y.empty()) at(unknown_column(p->y, data), p->y_at, p->y.size());
    if (!r.x.empty() && !r.y.empty()) out.push_back(r);
  }
  if (!problems.empty()) throw InputError(std::move(problems), std::move(command_line));
  return out;
}

ScatterPair default_scatter(const expr::RuleSet& rules) {
  std::vector<std::string> names;
  auto add_from = [&](const expr::BoundExpr& e) {
    for (auto& n : columns_of(rules, e)) {
      if (n != rules.metric && std::find(names.begin(), names.end(), n) == names.end())
        names.push_back(n);
    }
  };
  for (const auto& q : rules.requirements) {
    add_from(q.condition);
    if (names.size() >= 2) break;
  }
  if (names.empty()) return {};
  if (names.size() == 1) return {rules.metric, names[0]};
  return {names[1], names[0]};
}

std::string render_html(const screen::ScreenRun& run, const std::vector<const expr::RuleSet*>& sets,
                        const io::Dataset& data, const ReportOptions& options) {
  std::vector<ScatterPair> wanted;
  for (const auto& p : options.scatter) {
    const ScatterPair r{resolve_column(p.x, data), resolve_column(p.y, data)};
    if (r.x.empty()) throw InputError(unknown_column(p.x, data));
    if (r.y.empty()) throw InputError(unknown_column(p.y, data));
    wanted.push_back(r);
  }
  const std::size_t n = static_cast<std::size_t>(data.num_rows());
  const std::string metric = sets.front()->metric;

  // Every column anyone needs, read once.
  std::vector<std::string> names{metric};
  auto need = [&](const std::string& c) {
    if (!c.empty() && std::find(names.begin(), names.end(), c) == names.end()) names.push_back(c);
  };
  std::vector<std::vector<ScatterPair>> planes;
  for (const auto* s : sets) {
    for (const auto& c : s->columns) need(c);
    std::vector<ScatterPair> ps = wanted;
    if (ps.empty()) {
      const ScatterPair d = default_scatter(*s);
      if (!d.x.empty()) ps.push_back(d);
    }
    for (const auto& p : ps) need(p.x), need(p.y);
    planes.push_back(std::move(ps));
  }
  std::map<std::string, std::vector<double>> col;
  for (const auto& c : names) col[c].reserve(n);
  for (std::size_t b = 0; b < data.num_batches(); ++b) {
    const io::DoubleBatch batch = data.read(b, names);
    for (std::size_t c = 0; c < names.size(); ++c) {
      auto& dst = col[names[c]];
      const auto& v = batch.values[c];
      const auto& ok = batch.validity[c];
      for (std::size_t i = 0; i < batch.rows; ++i) dst.push_back(ok.empty() || ok[i] ? v[i] : kNaN);
    }
  }

  // Histogram bins over the whole dataset (every row with a metric value), shared by
  // all rule sets; the thresholds are kept inside the axis.
  const auto& m = col[metric];
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : m) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  for (const auto& rs : run.report.rule_sets) {
    if (std::isfinite(run.report.limit))
      lo = std::min(lo, run.report.limit), hi = std::max(hi, run.report.limit);
    if (rs.switchover.defined)
      lo = std::min(lo, rs.switchover.at.threshold), hi = std::max(hi, rs.switchover.at.threshold);
  }
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  const double step = nice_step(hi - lo, options.target_bins);
  const double start = std::floor(lo / step) * step;
  const int nbins = std::max(1, static_cast<int>(std::floor((hi - start) / step)) + 1);
  auto bin_of = [&](double v) {
    return std::clamp(static_cast<int>(std::floor((v - start) / step)), 0, nbins - 1);
  };
  std::vector<std::int64_t> all(static_cast<std::size_t>(nbins), 0);
  for (double v : m) {
    if (std::isfinite(v)) ++all[static_cast<std::size_t>(bin_of(v))];
  }

  json model;
  model["metric"] = metric;
  model["dataset"] = run.report.dataset;
  model["rows"] = run.report.rows;
  model["limit"] = {{"value", json_number(run.report.limit)}, {"source", run.report.limit_source}};
  model["bins"] = {{"start", start}, {"step", step}, {"count", nbins}, {"all", all}};
  model["max_points"] = options.max_points;
  model["rule_sets"] = json::array();

  for (std::size_t si = 0; si < sets.size(); ++si) {
    const expr::RuleSet& rules = *sets[si];
    const screen::RuleSetRows& rows = run.rows[si];
    const screen::RuleSetReport& rep = run.report.rule_sets[si];
    std::vector<std::int64_t> inc(static_cast<std::size_t>(nbins), 0),
        exc(static_cast<std::size_t>(nbins), 0);
    for (std::size_t i = 0; i < n; ++i) {
      if (!(rows.flags[i] & screen::kValid)) continue;
      auto& h = (rows.flags[i] & screen::kIncluded) ? inc : exc;
      ++h[static_cast<std::size_t>(bin_of(rows.metric[i]))];
    }
    json js;
    js["path"] = rules.path;
    js["name"] = trim_path(rules.path);
    js["included"] = rep.counts.included;
    js["excluded"] = rep.counts.excluded;
    js["switch_over"] =
        rep.switchover.defined ? json_number(rep.switchover.at.threshold) : json(nullptr);
    js["hist"] = {{"included", inc}, {"excluded", exc}};

    // Stratified sample: the rows nearest the boundary (smallest |normalised margin|,
    // the closest tenth of the valid rows) get half the budget, the rest the other half.
    std::vector<std::vector<double>> margins(rules.requirements.size());
    std::vector<double> rowv(rules.columns.size());
    std::vector<std::size_t> valid_rows;
    for (std::size_t i = 0; i < n; ++i) {
      if (rows.flags[i] & screen::kValid) valid_rows.push_back(i);
    }
    std::vector<double> key(n, kNaN);
    const std::size_t budget = options.max_points;
    std::vector<std::size_t> sample;
    std::size_t band_size = 0, band_taken = 0, rest_size = 0, rest_taken = 0;
    if (valid_rows.size() <= budget) {
      sample = valid_rows;
      rest_size = rest_taken = sample.size();
    } else {
      for (auto& mq : margins) mq.reserve(valid_rows.size());
      for (std::size_t i : valid_rows) {
        for (std::size_t s = 0; s < rules.columns.size(); ++s) rowv[s] = col[rules.columns[s]][i];
        for (std::size_t q = 0; q < rules.requirements.size(); ++q) {
          margins[q].push_back(expr::margin(rules.requirements[q].condition, rowv));
        }
      }
      std::vector<double> scale;
      for (const auto& mq : margins) scale.push_back(median_abs(mq));
      for (std::size_t k = 0; k < valid_rows.size(); ++k) {
        double v = std::numeric_limits<double>::infinity();
        for (std::size_t q = 0; q < margins.size(); ++q) v = std::min(v, margins[q][k] / scale[q]);
        key[valid_rows[k]] =
            std::isfinite(v) ? std::abs(v) : std::numeric_limits<double>::infinity();
      }
      std::vector<std::size_t> by_key = valid_rows;
      const std::size_t band_n = by_key.size() / 10;
      std::nth_element(by_key.begin(), by_key.begin() + static_cast<std::ptrdiff_t>(band_n),
                       by_key.end(), [&](std::size_t a, std::size_t b) {
                         return key[a] < key[b] || (key[a] == key[b] && a < b);
                       });
      std::vector<std::size_t> band(by_key.begin(),
                                    by_key.begin() + static_cast<std::ptrdiff_t>(band_n));
      std::vector<std::size_t> rest(by_key.begin() + static_cast<std::ptrdiff_t>(band_n),
                                    by_key.end());
      band_size = band.size(), rest_size = rest.size();
      const auto b = take(std::move(band), budget / 2);
      const auto r = take(std::move(rest), budget - b.size());
      band_taken = b.size(), rest_taken = r.size();
      sample = b;
      sample.insert(sample.end(), r.begin(), r.end());
      std::sort(sample.begin(), sample.end());
    }
    js["sample"] = {{"valid", valid_rows.size()}, {"shown", sample.size()},
                    {"band_size", band_size},     {"band_taken", band_taken},
                    {"rest_size", rest_size},     {"rest_taken", rest_taken}};
    json scat = json::array();
    for (const auto& p : planes[si]) {
      std::vector<double> xs, ys, vs;
      std::vector<std::uint8_t> is;
      double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
      const auto& cx = col[p.x];
      const auto& cy = col[p.y];
      for (std::size_t i : sample) {
        if (!std::isfinite(cx[i]) || !std::isfinite(cy[i])) continue;
        xs.push_back(cx[i]);
        ys.push_back(cy[i]);
        vs.push_back(rows.metric[i]);
        is.push_back((rows.flags[i] & screen::kIncluded) ? 1 : 0);
        x0 = std::min(x0, cx[i]), x1 = std::max(x1, cx[i]), y0 = std::min(y0, cy[i]),
        y1 = std::max(y1, cy[i]);
      }
      json bounds = json::array();
      if (std::isfinite(x0) && x1 > x0 && y1 > y0) {
        for (const auto& q : rules.requirements) {
          json bl = boundary(rules, q, p, x0, x1, y0, y1);
          if (!bl.is_null()) bounds.push_back(std::move(bl));
        }
      }
      scat.push_back(
          {{"x", p.x},
           {"y", p.y},
           {"n", xs.size()},
           {"xs", quantised(xs)},
           {"ys", quantised(ys)},
           {"v", quantised(vs)},
           {"v_domain", {json_number(quantile(vs, 0.02)), json_number(quantile(vs, 0.98))}},
           {"inc", base64(is)},
           {"boundaries", std::move(bounds)},
           {"domain",
            {{"x", {json_number(x0), json_number(x1)}},
             {"y", {json_number(y0), json_number(y1)}}}}});
    }
    js["scatter"] = std::move(scat);
    model["rule_sets"].push_back(std::move(js));
  }

  if (!options.ranking.empty()) {
    json bars = json::array();
    for (const auto& b : options.ranking)
      bars.push_back({{"label", b.label}, {"kind", b.kind}, {"rpi", json_number(b.rpi)}});
    model["ranking"] = {{"title", options.ranking_title},
                        {"subtitle", options.ranking_subtitle},
                        {"axis", options.ranking_axis},
                        {"bars", std::move(bars)}};
  }

  PageInput page;
  page.ranking = !options.ranking.empty();
  page.discovery_html = options.discovery_html;
  // ASCII only (\u escapes): one character beyond Latin-1 would make Chromium hold the
  // page's text as two-byte strings, which parse slower (ascii_scripts.mjs).
  page.model = model.dump(-1, ' ', true);
  page.run = &run;
  page.sets = &sets;
  page.metadata = data.metadata();
  page.version = options.program_version;
  page.generated_at = options.generated_at.empty() ? utc_now() : options.generated_at;
  return render_page(page);
}

}  // namespace mountscreen::report
