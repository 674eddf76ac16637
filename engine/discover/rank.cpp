#include "engine/discover/rank.hpp"

#include "engine/discover/row_order.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <utility>

namespace mountscreen::discover {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// One column's valid rows in the order of its values: the sorted items of
// sort_positions (key << 32 | metric position). A run of equal keys holds equal values
// unless the keys are not exact; such a run is put in exact order (by value, then
// item) when it is reached, reading the values through the metric order's rows.
class SortedColumn {
 public:
  SortedColumn(const std::vector<double>& values, const MetricOrder& ord, bool exact,
               RankScratch& w)
      : values_(values), ord_(ord), exact_(exact), w_(w), a_(w.items) {}
  [[nodiscard]] std::size_t size() const { return a_.size(); }
  [[nodiscard]] std::uint64_t item(std::size_t k) const { return a_[k]; }
  [[nodiscard]] double value(std::size_t k) const { return values_[row(k)]; }
  [[nodiscard]] std::uint32_t row(std::size_t k) const {
    return ord_.row[static_cast<std::uint32_t>(a_[k])];
  }
  [[nodiscard]] const MetricOrder& order() const { return ord_; }
  [[nodiscard]] bool exact() const { return exact_; }

  // [begin, end) of the run of equal keys holding position k.
  [[nodiscard]] std::pair<std::size_t, std::size_t> run_of(std::size_t k) const {
    const std::uint64_t key = a_[k] >> 32;
    std::size_t b = k, e = k + 1;
    while (b > 0 && (a_[b - 1] >> 32) == key) --b;
    while (e < a_.size() && (a_[e] >> 32) == key) ++e;
    return {b, e};
  }
  // Puts the run [b, e) of equal keys in exact order; w.run then holds its values and
  // items (when the keys are not exact). Ordering an ordered run again changes nothing.
  void fix(std::size_t b, std::size_t e) {
    auto& run = w_.run;
    run.clear();
    if (exact_ || e - b < 2) return;
    bool mixed = false;
    for (std::size_t k = b; k < e; ++k) {
      run.emplace_back(value(k), a_[k]);
      mixed = mixed || run.back().first != run.front().first;
    }
    if (!mixed) return;
    std::sort(run.begin(), run.end(), [](const auto& x, const auto& y) {
      return x.first < y.first || (x.first == y.first && x.second < y.second);
    });
    for (std::size_t k = b; k < e; ++k) a_[k] = run[k - b].second;
  }
  // The value at position b + k of the run fix(b, e) ordered last (keys not exact).
  [[nodiscard]] double run_value(std::size_t k) const { return w_.run[k].first; }
  void fix_at(std::size_t k) {
    const auto [b, e] = run_of(k);
    fix(b, e);
  }

 private:
  const std::vector<double>& values_;
  const MetricOrder& ord_;
  bool exact_;
  RankScratch& w_;
  std::vector<std::uint64_t>& a_;
};

// What one pass over a sorted column gives: Spearman's sums and, for the included
// positions [0, in_le) and [size - in_ge, size), the rows with metric position below
// bt (acceptable at the switch-over threshold) and below bl (at the limit).
struct PassSums {
  double sab = 0, saa = 0, sbb = 0;
  std::int64_t ok_le = 0, ok_ge = 0, okl_le = 0, okl_ge = 0;
  [[nodiscard]] double rho() const {
    return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : kNaN;
  }
};

// Spearman's rho is Pearson's correlation of the average ranks of the column and of
// the metric; both rank sets have the mean (rows + 1) / 2, so one pass gives the
// covariance. Ranks are multiples of 1/2, so the sums within a tie group of fewer than
// about 9,000 rows are exact whatever the order of its rows; a larger one is summed in
// the sort's order (rows ascending, or metric positions), whatever the threads.
template <bool kTiedMetric>
PassSums one_pass(SortedColumn& c, std::size_t in_le, std::size_t in_ge, std::uint32_t bt,
                  std::uint32_t bl) {
  const std::size_t n = c.size();
  const double mean = (static_cast<double>(n) + 1.0) / 2.0;
  const std::size_t ge_from = n - in_ge;
  const std::uint32_t* rank2 = c.order().rank2.data();
  const auto twice_rank = [&](std::uint32_t p) {
    return kTiedMetric ? static_cast<double>(rank2[p]) : static_cast<double>(2 * p + 2);
  };
  double sab = 0, saa = 0, sbb = 0;
  std::int64_t g = 0, gl = 0;  // acceptable rows before the position reached
  std::int64_t g_le = 0, gl_le = 0, g_ge = 0, gl_ge = 0;  // ... before in_le and ge_from
  // in_le and ge_from part values <= t_le from larger ones (>= t_ge from smaller ones),
  // so they fall between groups of equal values: checked where a group starts.
  const auto mark = [&](std::size_t k) {
    if (k == in_le) {
      g_le = g;
      gl_le = gl;
    }
    if (k == ge_from) {
      g_ge = g;
      gl_ge = gl;
    }
  };
  for (std::size_t i = 0; i < n;) {
    const std::uint64_t x = c.item(i);
    if (i + 1 == n || (c.item(i + 1) >> 32) != (x >> 32)) {  // a key of its own
      mark(i);
      const auto p = static_cast<std::uint32_t>(x);
      const double ra = static_cast<double>(i + 1) - mean;
      const double rb = 0.5 * twice_rank(p) - mean;
      sab += ra * rb;
      saa += ra * ra;
      sbb += rb * rb;
      g += p < bt ? 1 : 0;
      gl += p < bl ? 1 : 0;
      ++i;
      continue;
    }
    const auto [b, e] = c.run_of(i);
    c.fix(b, e);
    std::size_t from = b;
    for (std::size_t k = b + 1; k <= e; ++k) {
      // Exact keys: the run is one group.
      if (k < e && (c.exact() || c.run_value(k - b) == c.run_value(from - b))) continue;
      // The tie group [from, k): its rows share the mean of their ranks.
      mark(from);
      const double ra = (static_cast<double>(from + 1) + static_cast<double>(k)) / 2.0 - mean;
      double rb_sum = 0, rb2 = 0;
      for (std::size_t j = from; j < k; ++j) {
        const auto p = static_cast<std::uint32_t>(c.item(j));
        const double rb = 0.5 * twice_rank(p) - mean;
        rb_sum += rb;
        rb2 += rb * rb;
        g += p < bt ? 1 : 0;
        gl += p < bl ? 1 : 0;
      }
      sab += ra * rb_sum;
      saa += ra * ra * static_cast<double>(k - from);
      sbb += rb2;
      from = k;
    }
    i = e;
  }
  mark(n);
  PassSums s;
  s.sab = sab;
  s.saa = saa;
  s.sbb = sbb;
  s.ok_le = g_le;
  s.okl_le = gl_le;
  s.ok_ge = g - g_ge;
  s.okl_ge = gl - gl_ge;
  return s;
}

// A single key's row is its own tie group, so its terms are those of the group formula
// exactly: (2 (i + 1)) / 2 = i + 1, x * 1 = x, 0 + x = x.
PassSums one_pass(SortedColumn& c, std::size_t in_le, std::size_t in_ge, std::int64_t bt,
                  std::int64_t bl) {
  const auto bt32 = static_cast<std::uint32_t>(bt), bl32 = static_cast<std::uint32_t>(bl);
  return c.order().rank2.empty() ? one_pass<false>(c, in_le, in_ge, bt32, bl32)
                                 : one_pass<true>(c, in_le, in_ge, bt32, bl32);
}

// The smallest and largest non-NaN value (lo > hi: none).
std::pair<double, double> value_bounds(const std::vector<double>& values) {
  double lo = kInf, hi = -kInf;
  for (const double v : values) {
    lo = v < lo ? v : lo;
    hi = v > hi ? v : hi;
  }
  return {lo, hi};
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

// One column of every batch into `out` (NaN where NULL), through `view` on reader
// `worker` (data.reserve_readers covers it).
void read_whole_column(const io::Dataset& data, std::size_t column, std::size_t worker,
                       io::BatchView& view, std::vector<double>& out) {
  out.resize(static_cast<std::size_t>(data.num_rows()));
  std::size_t at = 0;
  for (std::size_t b = 0; b < data.num_batches(); ++b) {
    data.begin_view(b, 1, view);
    data.read_column(b, column, 0, view, worker);
    const double* v = view.values[0];
    const std::uint8_t* ok = view.validity[0];
    double* dst = out.data() + at;
    if (ok == nullptr) {
      std::copy(v, v + view.rows, dst);
    } else {
      for (std::size_t i = 0; i < view.rows; ++i) dst[i] = ok[i] ? v[i] : kNaN;
    }
    at += view.rows;
  }
}

}  // namespace

std::string objective_name(Objective o) { return o == Objective::limit ? "limit" : "switch-over"; }

double RankEntry::objective(Objective o) const {
  if (o == Objective::limit) return figures.limit ? figures.limit->rpi : kNaN;
  return figures.switch_over.defined ? figures.switch_over.at.rpi : kNaN;
}

double spearman(const std::vector<double>& a, const std::vector<double>& b, const RowMask& mask) {
  RankScratch w;
  MetricOrder ord;
  order_metric(b, a, mask, ord, w.items, w.scratch);
  if (ord.size() < 2) return kNaN;
  const auto [lo, hi] = value_bounds(a);
  const KeyMap keys(lo, hi);
  sort_positions(a, ord, keys, w.items, w.scratch);
  SortedColumn c(a, ord, keys.exact, w);
  return one_pass(c, 0, 0, 0, 0).rho();
}

RankContext::RankContext(const std::vector<double>& metric_values, RowMask rows,
                         std::int64_t n_included, double limit_threshold)
    : metric(metric_values), mask(std::move(rows)), n(n_included), limit(limit_threshold) {
  std::vector<std::uint64_t> a, b;
  order_metric(metric, metric, mask, order, a, b);
  valid = static_cast<std::int64_t>(order.size());
  if (n >= 1 && n <= valid) switch_over = metric[order.row[static_cast<std::size_t>(n - 1)]];
  bt = order.count_at_most(metric, switch_over);
  bl = order.count_at_most(metric, limit);
}

RankEntry rank_column(const std::string& name, const std::vector<double>& values,
                      const RankContext& ctx, Objective objective, std::string* skipped) {
  RankScratch w;
  return rank_column(name, values, ctx, objective, skipped, w, std::nullopt);
}

RankEntry rank_column(const std::string& name, const std::vector<double>& values,
                      const RankContext& ctx, Objective objective, std::string* skipped,
                      RankScratch& w, std::optional<std::pair<double, double>> bounds) {
  RankEntry e;
  e.column = name;
  w.order.clear();
  const auto [lo, hi] = bounds ? *bounds : value_bounds(values);
  const KeyMap keys = lo <= hi ? KeyMap(lo, hi) : KeyMap(0.0, 0.0);  // lo > hi: no value to key
  // The rows counted: the metric's valid rows, unless the column lacks a value in some
  // of them; then the metric is ordered again over the rows where both have one.
  const bool shared = sort_positions(values, ctx.order, keys, w.items, w.scratch).missing == 0;
  if (!shared) {
    order_metric(ctx.metric, values, ctx.mask, w.local, w.items, w.scratch);
    sort_positions(values, w.local, keys, w.items, w.scratch);
  }
  const MetricOrder& ord = shared ? ctx.order : w.local;
  const auto valid = static_cast<std::int64_t>(ord.size());
  const std::int64_t n = ctx.n;
  if (valid < 2 || n < 1 || n >= valid) {
    *skipped = fmt::format("{} valid rows: cannot include {}", valid, n);
    return e;
  }
  SortedColumn c(values, ord, keys.exact, w);
  const auto un = static_cast<std::size_t>(n), uvalid = static_cast<std::size_t>(valid);
  // The smallest and the largest value, once their runs are in exact order.
  c.fix_at(0);
  c.fix_at(uvalid - 1);
  if (c.value(0) == c.value(uvalid - 1)) {
    *skipped = "constant";
    return e;
  }
  const double t_star =
      shared ? ctx.switch_over : ctx.metric[ord.row[static_cast<std::size_t>(n - 1)]];
  const std::int64_t bt = shared ? ctx.bt : ord.count_at_most(ctx.metric, t_star);
  const std::int64_t bl = shared ? ctx.bl : ord.count_at_most(ctx.metric, ctx.limit);

  // The n-th smallest and the one after it (for <=), the n-th largest and the one
  // before it (for >=).
  for (const std::size_t k : {un - 1, un, uvalid - un, uvalid - un - 1}) c.fix_at(k);
  const double le_in = c.value(un - 1), le_out = c.value(un);
  const double ge_in = c.value(uvalid - un), ge_out = c.value(uvalid - un - 1);
  const double t_le = le_in == le_out ? le_in : le_in + (le_out - le_in) / 2.0;
  const double t_ge = ge_in == ge_out ? ge_in : ge_out + (ge_in - ge_out) / 2.0;
  // The rows each includes: the n, and those after them that tie (each run of keys put
  // in exact order as the count reaches it; a later run's values are all larger).
  std::size_t in_le = un;
  while (in_le < uvalid) {
    const auto [b, end] = c.run_of(in_le);
    c.fix(b, end);
    while (in_le < end && c.value(in_le) <= t_le) ++in_le;
    if (in_le < end) break;
  }
  std::size_t in_ge = un;  // positions [valid - in_ge, valid)
  while (in_ge < uvalid) {
    const auto [b, end] = c.run_of(uvalid - 1 - in_ge);
    c.fix(b, end);
    while (uvalid - in_ge > b && c.value(uvalid - 1 - in_ge) >= t_ge) ++in_ge;
    if (uvalid - in_ge > b) break;
  }
  const PassSums sums = one_pass(c, in_le, in_ge, bt, bl);
  const bool has_limit = !std::isnan(ctx.limit);
  // The rows in the column's order, for the figures' rare slow paths.
  const auto rows_in_order = [&]() -> const std::vector<std::uint32_t>& {
    if (w.order.empty()) {
      w.order.resize(uvalid);
      for (std::size_t k = 0; k < uvalid; ++k) w.order[k] = c.row(k);
    }
    return w.order;
  };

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
      for (const std::uint32_t i : rows_in_order()) {
        const bool in = is_le ? values[i] <= t : values[i] >= t;
        sc.flags()[i] = static_cast<std::uint8_t>(screen::kValid | (in ? screen::kIncluded : 0));
      }
      return sc.score(ctx.limit);
    }
    // At equal inclusion the switch-over threshold is the order statistic of rank
    // #included among the valid rows (docs/screening.md): t_star when no tie moved it.
    double so = t_star;
    if (included != n) {
      // From the metric's order over the same rows: the value at position #included,
      // the positions at or below it, and the included rows among them (the included
      // positions of the column's order are a prefix for <=, a suffix for >=).
      so = ctx.metric[ord.row[static_cast<std::size_t>(included - 1)]];
      const std::int64_t b = ord.count_at_most(ctx.metric, so);
      const auto b32 = static_cast<std::uint32_t>(b);
      const auto k = static_cast<std::size_t>(included);
      std::int64_t o = 0;
      for (std::size_t i = is_le ? 0 : uvalid - k, end = is_le ? k : uvalid; i < end; ++i)
        o += static_cast<std::uint32_t>(c.item(i)) < b32 ? 1 : 0;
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
  le.figures = figures(true, static_cast<std::int64_t>(in_le), sums.ok_le, sums.okl_le, t_le);
  ge.direction = ">=";
  ge.threshold = t_ge;
  ge.figures = figures(false, static_cast<std::int64_t>(in_ge), sums.ok_ge, sums.okl_ge, t_ge);
  RankEntry best = better(ge.objective(objective), le.objective(objective)) ? ge : le;
  best.spearman = sums.rho();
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

  struct Ranked {  // one candidate column's outcome
    RankEntry entry;
    std::string skipped;
    std::exception_ptr error;
  };
  std::vector<Ranked> ranked(names.size());
  const std::vector<std::size_t> index = data.resolve(names);
  // Each thread reads a column and ranks it, then takes the next: reading and ranking
  // overlap, and memory holds one column per thread. Columns are taken in increasing
  // order and a failure stops the taking, so the failure of the first failing column is
  // the one reported, whatever the threads.
  const std::size_t threads = std::max<std::size_t>(
      1,
      std::min<std::size_t>(
          names.size(),
          request.executor != nullptr ? static_cast<std::size_t>(request.executor->threads()) : 1));
  data.reserve_readers(threads);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  parallel_for(threads, request.executor, [&](std::size_t worker) {
    RankScratch w;
    io::BatchView view;
    std::vector<double> column;
    for (std::size_t k = next++; k < names.size() && !stop; k = next++) {
      Ranked& s = ranked[k];
      try {
        if (request.executor != nullptr) request.executor->throw_if_stopped();
        read_whole_column(data, index[k], worker, view, column);
        // The file's statistics bound the values (a hint that shapes the keys).
        s.entry = rank_column(names[k], column, ctx, request.objective, &s.skipped, w,
                              data.value_bounds(names[k]));
      } catch (...) {
        s.error = std::current_exception();
        stop = true;
      }
    }
  });
  for (const Ranked& s : ranked)
    if (s.error) std::rethrow_exception(s.error);
  // Twins: a column equal row for row to an earlier one is listed under it. Candidates
  // share their figures; both are read again to compare them.
  std::vector<std::size_t> kept;  // indices in `ranked` of r.columns' entries
  for (std::size_t i = 0; i < ranked.size(); ++i) {
    Ranked& s = ranked[i];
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
