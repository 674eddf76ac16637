#include "engine/discover/rank.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

namespace mountscreen::discover {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kGroup = 16;  // columns read per pass over the dataset

bool counted(const RowMask& mask, std::size_t i) { return mask.empty() || mask[i] != 0; }

// Average ranks (1-based; ties share the mean of their ranks) of v.
std::vector<double> average_ranks(const std::vector<double>& v) {
  std::vector<std::uint32_t> order(v.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i + 1;
    while (j < order.size() && v[order[j]] == v[order[i]]) ++j;
    const double mean = (static_cast<double>(i + 1) + static_cast<double>(j)) / 2.0;
    for (std::size_t k = i; k < j; ++k) r[order[k]] = mean;
    i = j;
  }
  return r;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const auto n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : kNaN;
}

// The better of two objective values (lower RPI; NaN is worst).
bool better(double a, double b) { return !std::isnan(a) && (std::isnan(b) || a < b); }

// Columns equal row for row up to rounding (the symmetric Gamma entries are computed
// apart and agree to about 1e-15): both NaN, or within 1e-9 of the larger magnitude.
bool equal_rows(const std::vector<double>& a, const std::vector<double>& b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) {
      if (std::isnan(a[i]) != std::isnan(b[i])) return false;
      continue;
    }
    if (std::abs(a[i] - b[i]) > 1e-9 * std::max(std::abs(a[i]), std::abs(b[i]))) return false;
  }
  return true;
}

// Entries that twins would share: the same included set gives the same counts.
bool same_figures(const RankEntry& a, const RankEntry& b) {
  const auto& x = a.figures;
  const auto& y = b.figures;
  const bool so = x.switch_over.defined == y.switch_over.defined &&
                  (!x.switch_over.defined || (x.switch_over.at.at_i == y.switch_over.at.at_i &&
                                              x.switch_over.at.bt_e == y.switch_over.at.bt_e));
  const bool li = x.limit.has_value() == y.limit.has_value() &&
                  (!x.limit || (x.limit->at_i == y.limit->at_i && x.limit->bt_e == y.limit->bt_e));
  return a.direction == b.direction && x.counts.included == y.counts.included && so && li &&
         std::abs(a.spearman - b.spearman) <= 1e-9;
}

}  // namespace

std::string objective_name(Objective o) { return o == Objective::limit ? "limit" : "switch-over"; }

double RankEntry::objective(Objective o) const {
  if (o == Objective::limit) return figures.limit ? figures.limit->rpi : kNaN;
  return figures.switch_over.defined ? figures.switch_over.at.rpi : kNaN;
}

double spearman(const std::vector<double>& a, const std::vector<double>& b, const RowMask& mask) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (counted(mask, i) && !std::isnan(a[i]) && !std::isnan(b[i])) {
      x.push_back(a[i]);
      y.push_back(b[i]);
    }
  }
  if (x.size() < 2) return kNaN;
  return pearson(average_ranks(x), average_ranks(y));
}

RankEntry rank_column(const std::string& name, const std::vector<double>& values,
                      const std::vector<double>& metric, const RowMask& mask, std::int64_t n,
                      double limit, Objective objective, std::string* skipped) {
  RankEntry e;
  e.column = name;
  Scorer scorer(metric);
  std::uint8_t* flags = scorer.flags();
  std::vector<double> v;
  v.reserve(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const bool ok = counted(mask, i) && !std::isnan(values[i]) && !std::isnan(metric[i]);
    flags[i] = ok ? screen::kValid : 0;
    if (ok) v.push_back(values[i]);
  }
  const auto valid = static_cast<std::int64_t>(v.size());
  if (valid < 2 || n < 1 || n >= valid) {
    *skipped = fmt::format("{} valid rows: cannot include {}", valid, n);
    return e;
  }
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  if (*lo == *hi) {
    *skipped = "constant";
    return e;
  }
  // The n-th smallest and the one after it (for <=), the n-th largest and the one
  // before it (for >=), by selection.
  const auto k = static_cast<std::size_t>(n);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k - 1), v.end());
  const double le_in = v[k - 1];
  const double le_out = *std::min_element(v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  const std::size_t g = v.size() - k;  // rank of the n-th largest
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(g), v.end());
  const double ge_in = v[g];
  const double ge_out = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(g));
  const double t_le = le_in == le_out ? le_in : le_in + (le_out - le_in) / 2.0;
  const double t_ge = ge_in == ge_out ? ge_in : ge_out + (ge_in - ge_out) / 2.0;

  auto measure = [&](bool le, double t) {
    for (std::size_t i = 0; i < values.size(); ++i) {
      const bool in = le ? values[i] <= t : values[i] >= t;
      flags[i] = static_cast<std::uint8_t>((flags[i] & screen::kValid) | (in && (flags[i] & screen::kValid) ? screen::kIncluded : 0));
    }
    return scorer.score(limit);
  };
  RankEntry le = e, ge = e;
  le.direction = "<=";
  le.threshold = t_le;
  le.figures = measure(true, t_le);
  ge.direction = ">=";
  ge.threshold = t_ge;
  ge.figures = measure(false, t_ge);
  RankEntry best = better(ge.objective(objective), le.objective(objective)) ? ge : le;
  best.spearman = spearman(values, metric, mask);
  return best;
}

RankResult rank(const screen::Dataset& data, const RankRequest& request) {
  RankResult r;
  r.dataset = data.path();
  r.n_rows = data.num_rows();
  r.target = request.target;
  r.target.reference_flags.clear();  // not needed by the renderers
  r.objective = request.objective;
  const std::vector<std::string> names =
      request.columns.empty() ? candidate_columns(data, request.target.metric, request.params) : request.columns;
  std::vector<std::vector<double>> metric;
  read_columns(data, {request.target.metric}, metric);

  struct Slot {
    RankEntry entry;
    std::string skipped;
  };
  std::vector<Slot> slots(names.size());
  for (std::size_t g0 = 0; g0 < names.size(); g0 += kGroup) {
    const std::vector<std::string> group(names.begin() + static_cast<std::ptrdiff_t>(g0),
                                         names.begin() + static_cast<std::ptrdiff_t>(std::min(names.size(), g0 + kGroup)));
    std::vector<std::vector<double>> cols;
    read_columns(data, group, cols);
    parallel_for(group.size(), request.threads, [&](std::size_t k) {
      Slot& s = slots[g0 + k];
      s.entry = rank_column(group[k], cols[k], metric[0], request.rows, request.target.n,
                            request.target.limit, request.objective, &s.skipped);
    });
  }
  // Twins: a column equal row for row to an earlier one is listed under it. Candidates
  // share their figures; both are read again to compare them.
  std::vector<std::size_t> kept;  // slot indices of r.columns' entries
  for (std::size_t i = 0; i < slots.size(); ++i) {
    Slot& s = slots[i];
    if (!s.skipped.empty()) {
      r.skipped.push_back({names[i], s.skipped});
      continue;
    }
    bool twin = false;
    for (std::size_t k = 0; k < kept.size() && !twin; ++k) {
      if (!same_figures(r.columns[k], s.entry)) continue;
      std::vector<std::vector<double>> both;
      read_columns(data, {names[kept[k]], names[i]}, both);
      if (equal_rows(both[0], both[1])) {
        r.columns[k].twins.push_back(names[i]);
        twin = true;
      }
    }
    if (twin) continue;
    kept.push_back(i);
    r.columns.push_back(std::move(s.entry));
  }
  std::stable_sort(r.columns.begin(), r.columns.end(), [&](const RankEntry& a, const RankEntry& b) {
    return better(a.objective(r.objective), b.objective(r.objective));
  });
  return r;
}

namespace {

nlohmann::ordered_json number(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json at_json(const std::optional<screen::AtThreshold>& a) {
  if (!a) return {{"value", nullptr}, {"RPI", nullptr}};
  return {{"value", number(a->threshold)}, {"RPI", number(a->rpi)}};
}

std::string fixed(double v, int digits) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "-"; }

}  // namespace

std::string render_json(const RankResult& r, std::size_t top) {
  nlohmann::ordered_json j;
  j["dataset"] = r.dataset;
  j["metric"] = r.target.metric;
  j["n_rows"] = r.n_rows;
  j["n_included"] = r.target.n;
  j["inclusion"] = r.target.n_source;
  j["limit"] = {{"value", number(r.target.limit)}, {"source", r.target.limit_source}};
  j["objective"] = objective_name(r.objective);
  auto& cols = j["columns"] = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < r.columns.size() && i < top; ++i) {
    const RankEntry& e = r.columns[i];
    const auto& f = e.figures;
    std::optional<screen::AtThreshold> so;
    if (f.switch_over.defined) so = f.switch_over.at;
    cols.push_back({{"column", e.column},
                    {"twins", e.twins},
                    {"direction", e.direction},
                    {"threshold", number(e.threshold)},
                    {"n_included", f.counts.included},
                    {"switch_over", at_json(so)},
                    {"limit", at_json(f.limit)},
                    {"spearman", number(e.spearman)}});
  }
  auto& sk = j["skipped"] = nlohmann::ordered_json::array();
  for (const auto& s : r.skipped) sk.push_back({{"column", s.column}, {"reason", s.reason}});
  return j.dump(2) + "\n";
}

std::string render_text(const RankResult& r, std::size_t top) {
  std::string out = fmt::format("rank: {} columns of {} by the {} RPI of the best single limit, at {} included ({})\n",
                                r.columns.size(), r.dataset, objective_name(r.objective), r.target.n, r.target.n_source);
  if (!std::isnan(r.target.limit))
    out += fmt::format("limit threshold {:.6g} ({})\n", r.target.limit, r.target.limit_source);
  out += fmt::format("\n{:>4}  {:<42} {:>9} {:>10} {:>8} {:>10} {:>8} {:>9}\n", "rank", "requirement", "included",
                     "switch-over", "RPI", "limit", "RPI", "spearman");
  for (std::size_t i = 0; i < r.columns.size() && i < top; ++i) {
    const RankEntry& e = r.columns[i];
    const auto& f = e.figures;
    const std::string req = fmt::format("{} {} {:.6g}", e.column, e.direction, e.threshold);
    out += fmt::format("{:>4}  {:<42} {:>9} {:>10} {:>8} {:>10} {:>8} {:>9}\n", i + 1, req, f.counts.included,
                       f.switch_over.defined ? fmt::format("{:.6g}", f.switch_over.at.threshold) : "-",
                       f.switch_over.defined ? fixed(f.switch_over.at.rpi, 4) : "-",
                       f.limit ? fmt::format("{:.6g}", f.limit->threshold) : "-",
                       f.limit ? fixed(f.limit->rpi, 4) : "-", fixed(e.spearman, 3));
    if (!e.twins.empty()) {
      std::string t;
      for (const auto& n : e.twins) t += (t.empty() ? "" : ", ") + n;
      out += fmt::format("      (equal row for row: {})\n", t);
    }
  }
  if (r.columns.size() > top) out += fmt::format("  ... {} more (--top K)\n", r.columns.size() - top);
  if (!r.skipped.empty()) {
    std::size_t constant = 0;
    for (const auto& s : r.skipped) constant += s.reason == "constant" ? 1 : 0;
    out += fmt::format("skipped: {} constant column(s), {} other(s)\n", constant, r.skipped.size() - constant);
  }
  return out;
}

}  // namespace mountscreen::discover
