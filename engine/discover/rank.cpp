#include "engine/discover/rank.hpp"

#include "engine/discover/row_order.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace mountscreen::discover {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kGroup = 16;  // columns read per pass over the dataset
constexpr std::size_t kAhead = 64;  // rows of prefetch ahead of a random read

// Average ranks (1-based; ties share the mean of their ranks) per row, from the order.
// Floats hold them exactly (k or k + 1/2 for k < 2^23).
void average_ranks(const std::vector<double>& v, const std::vector<std::uint32_t>& order,
                   std::vector<float>& r) {
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i + 1;
    while (j < order.size() && v[order[j]] == v[order[i]]) ++j;
    const auto mean =
        static_cast<float>((static_cast<double>(i + 1) + static_cast<double>(j)) / 2.0);
    for (std::size_t k = i; k < j; ++k) r[order[k]] = mean;
    i = j;
  }
}

// Spearman's rho from the rows in the order of v (`order`, with `keys` the sorted radix
// keys sort_rows left: equal values have equal keys, so a run is found without reading
// v but where two keys tie) and the other variable's average ranks per row. Both rank
// sets have the mean (rows + 1) / 2, so one pass gives the covariance.
double rank_correlation(const std::vector<double>& v, const std::vector<std::uint32_t>& order,
                        const std::vector<std::uint64_t>& keys,
                        const std::vector<float>& other_ranks) {
  const double mean = (static_cast<double>(order.size()) + 1.0) / 2.0;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i + 1;
    while (j < order.size() && (keys[j] >> 32) == (keys[i] >> 32) && v[order[j]] == v[order[i]])
      ++j;
    const double ra = (static_cast<double>(i + 1) + static_cast<double>(j)) / 2.0 - mean;
    double rb_sum = 0, rb2 = 0;
    for (std::size_t k = i; k < j; ++k) {
      // other_ranks is read in v's order, at random: ask for it early.
      if (k + kAhead < order.size()) __builtin_prefetch(&other_ranks[order[k + kAhead]]);
      const double rb = static_cast<double>(other_ranks[order[k]]) - mean;
      rb_sum += rb;
      rb2 += rb * rb;
    }
    sab += ra * rb_sum;
    saa += ra * ra * static_cast<double>(j - i);
    sbb += rb2;
    i = j;
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : kNaN;
}

struct Scratch {
  std::vector<std::uint64_t> a, b;
  std::vector<std::uint32_t> order, metric_order;
  std::vector<float> metric_ranks;
};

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
  Scratch w;
  sort_rows(a, b, mask, w.a, w.b, w.order);
  sort_rows(b, a, mask, w.a, w.b, w.metric_order);
  if (w.order.size() < 2) return kNaN;
  w.metric_ranks.resize(a.size());
  average_ranks(b, w.metric_order, w.metric_ranks);
  sort_rows(a, b, mask, w.a, w.b, w.order);  // again: w.a holds a's sorted keys
  return rank_correlation(a, w.order, w.a, w.metric_ranks);
}

RankContext::RankContext(const std::vector<double>& metric_values, RowMask rows,
                         std::int64_t n_included, double limit_threshold)
    : metric(metric_values), mask(std::move(rows)), n(n_included), limit(limit_threshold) {
  Scratch w;
  sort_rows(metric, metric, mask, w.a, w.b, w.order);
  valid = static_cast<std::int64_t>(w.order.size());
  metric_ranks.assign(metric.size(), std::numeric_limits<float>::quiet_NaN());
  average_ranks(metric, w.order, metric_ranks);
  if (n >= 1 && n <= valid) switch_over = metric[w.order[static_cast<std::size_t>(n - 1)]];
}

RankEntry rank_column(const std::string& name, const std::vector<double>& values,
                      const RankContext& ctx, Objective objective, std::string* skipped) {
  thread_local Scratch w;
  RankEntry e;
  e.column = name;
  sort_rows(values, ctx.metric, ctx.mask, w.a, w.b, w.order);
  const auto valid = static_cast<std::int64_t>(w.order.size());
  const std::int64_t n = ctx.n;
  if (valid < 2 || n < 1 || n >= valid) {
    *skipped = fmt::format("{} valid rows: cannot include {}", valid, n);
    return e;
  }
  const auto at = [&](std::int64_t k) { return values[w.order[static_cast<std::size_t>(k)]]; };
  if (at(0) == at(valid - 1)) {
    *skipped = "constant";
    return e;
  }
  // The n-th smallest and the one after it (for <=), the n-th largest and the one
  // before it (for >=).
  const double le_in = at(n - 1), le_out = at(n);
  const double ge_in = at(valid - n), ge_out = at(valid - n - 1);
  const double t_le = le_in == le_out ? le_in : le_in + (le_out - le_in) / 2.0;
  const double t_ge = ge_in == ge_out ? ge_in : ge_out + (ge_in - ge_out) / 2.0;

  // The switch-over threshold of the rows valid here: the shared one when they are the
  // metric's valid rows, else their own order statistic.
  const bool shared = valid == ctx.valid;
  double t_star = ctx.switch_over;
  const std::vector<float>* mranks = &ctx.metric_ranks;
  if (!shared) {
    sort_rows(ctx.metric, values, ctx.mask, w.a, w.b, w.metric_order);
    t_star = ctx.metric[w.metric_order[static_cast<std::size_t>(n - 1)]];
    w.metric_ranks.assign(values.size(), std::numeric_limits<float>::quiet_NaN());
    average_ranks(ctx.metric, w.metric_order, w.metric_ranks);
    mranks = &w.metric_ranks;
  }
  // One pass: the included and acceptable counts of both directions at both thresholds.
  std::int64_t bt = 0, bl = 0, in_le = 0, in_ge = 0, ok_le = 0, ok_ge = 0, okl_le = 0, okl_ge = 0;
  const bool has_limit = !std::isnan(ctx.limit);
  // In row order (sequential reads); the rows are those sort_rows kept.
  const bool masked = !ctx.mask.empty();
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double m = ctx.metric[i], v = values[i];
    if (std::isnan(m) || std::isnan(v) || (masked && !ctx.mask[i])) continue;
    const std::int64_t good = m <= t_star ? 1 : 0, good_l = m <= ctx.limit ? 1 : 0;
    const std::int64_t le = v <= t_le ? 1 : 0, ge = v >= t_ge ? 1 : 0;
    bt += good;
    bl += good_l;
    in_le += le;
    in_ge += ge;
    ok_le += le & good;
    ok_ge += ge & good;
    okl_le += le & good_l;
    okl_ge += ge & good_l;
  }
  auto figures = [&](bool is_le, std::int64_t included, std::int64_t ok, std::int64_t ok_l,
                     double t) {
    Figures f;
    f.counts.total = static_cast<std::int64_t>(values.size());
    f.counts.valid = valid;
    f.counts.invalid = f.counts.total - valid;
    f.counts.included = included;
    f.counts.excluded = valid - included;
    if (included == 0 || included == valid) {
      // A tie at the threshold took every row in: screen's own words for why.
      Scorer sc(ctx.metric);
      for (std::size_t i = 0; i < values.size(); ++i) sc.flags()[i] = 0;
      for (const std::uint32_t i : w.order) {
        const bool in = is_le ? values[i] <= t : values[i] >= t;
        sc.flags()[i] = static_cast<std::uint8_t>(screen::kValid | (in ? screen::kIncluded : 0));
      }
      return sc.score(ctx.limit);
    }
    // At equal inclusion the switch-over threshold is the order statistic of rank
    // #included among the valid rows (docs/screening.md): t_star when no tie moved it.
    double so = t_star;
    if (included != n) {
      std::vector<double> m;
      for (const std::uint32_t i : w.order) m.push_back(ctx.metric[i]);
      std::nth_element(m.begin(), m.begin() + (included - 1), m.end());
      so = m[static_cast<std::size_t>(included - 1)];
      std::int64_t b = 0, o = 0;
      for (const std::uint32_t i : w.order) {
        const bool in = is_le ? values[i] <= t : values[i] >= t;
        b += ctx.metric[i] <= so;
        o += in && ctx.metric[i] <= so;
      }
      f.switch_over.defined = true;
      f.switch_over.at = screen::at_from_counts(so, b, included, o);
    } else {
      f.switch_over.defined = true;
      f.switch_over.at = screen::at_from_counts(so, bt, included, ok);
    }
    if (has_limit) f.limit = screen::at_from_counts(ctx.limit, bl, included, ok_l);
    return f;
  };
  RankEntry le = e, ge = e;
  le.direction = "<=";
  le.threshold = t_le;
  le.figures = figures(true, in_le, ok_le, okl_le, t_le);
  ge.direction = ">=";
  ge.threshold = t_ge;
  ge.figures = figures(false, in_ge, ok_ge, okl_ge, t_ge);
  RankEntry best = better(ge.objective(objective), le.objective(objective)) ? ge : le;
  if (!shared)
    sort_rows(values, ctx.metric, ctx.mask, w.a, w.b, w.order);  // w.a: values' keys again
  best.spearman = rank_correlation(values, w.order, w.a, *mranks);
  return best;
}

RankResult rank(const io::Dataset& data, const RankRequest& request) {
  RankResult r;
  r.dataset = data.path();
  r.n_rows = data.num_rows();
  r.target = request.target;
  r.target.reference_flags.clear();  // not needed by the renderers
  r.objective = request.objective;
  const std::vector<std::string> names =
      request.columns.empty() ? candidate_columns(data, request.target.metric, request.params)
                              : request.columns;
  std::vector<std::vector<double>> metric;
  read_columns(data, {request.target.metric}, metric);
  const RankContext ctx(metric[0], request.rows, request.target.n, request.target.limit);

  struct Slot {
    RankEntry entry;
    std::string skipped;
  };
  std::vector<Slot> slots(names.size());
  for (std::size_t g0 = 0; g0 < names.size(); g0 += kGroup) {
    const std::vector<std::string> group(
        names.begin() + static_cast<std::ptrdiff_t>(g0),
        names.begin() + static_cast<std::ptrdiff_t>(std::min(names.size(), g0 + kGroup)));
    std::vector<std::vector<double>> cols;
    read_columns(data, group, cols);
    parallel_for(group.size(), request.executor, [&](std::size_t k) {
      Slot& s = slots[g0 + k];
      s.entry = rank_column(group[k], cols[k], ctx, request.objective, &s.skipped);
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

}  // namespace mountscreen::discover
