#include "engine/screen/breakpoints.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mountscreen::screen {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

RuleSetRows BreakpointSweep::binned_rows(const std::vector<double>& breakpoints,
                                         const std::vector<std::uint8_t>& above,
                                         dist::Reducer* reducer, double& min, double& max) {
  RuleSetRows rows;
  std::vector<double> range{kInf, -kInf};
  for (std::size_t i = 0; i < breakpoints.size(); ++i) {
    if (std::isnan(breakpoints[i])) continue;
    // + 0.0: -0.0 and +0.0 are one breakpoint, whichever rank holds which.
    const double b = breakpoints[i] + 0.0;
    rows.metric.push_back(b);
    rows.flags.push_back(static_cast<std::uint8_t>(kValid | (above[i] != 0 ? kIncluded : 0)));
    range[0] = std::min(range[0], b);
    range[1] = std::max(range[1], b);
  }
  rows.n_rows = rows.metric.size();
  if (reducer != nullptr) {
    std::vector<double> lo{range[0]}, hi{range[1]};
    reducer->min(lo);
    reducer->max(hi);
    range = {lo[0], hi[0]};
  }
  min = range[0];
  max = range[1];
  // Every rank's bins on one scale, spanning every rank's breakpoints.
  MetricBinCounter counter(min <= max ? BinScale::covering(min, max) : BinScale{});
  // The counter's cells are 32-bit: added into the 64-bit bins a slice at a time.
  constexpr std::size_t kSlice = std::size_t{1} << 24;
  for (std::size_t start = 0; start < rows.n_rows; start += kSlice) {
    counter.add(rows.metric.data() + start, rows.flags.data() + start,
                std::min(kSlice, rows.n_rows - start));
    counter.flush_into(rows.bins);
  }
  counter.flush_into(rows.bins);  // sized even with no breakpoint
  if (reducer != nullptr) {
    std::vector<std::uint64_t> counts;
    for (const auto* side : {&rows.bins.included, &rows.bins.excluded}) {
      for (const std::int64_t c : *side) counts.push_back(static_cast<std::uint64_t>(c));
    }
    reducer->sum(counts);
    std::size_t at = 0;
    for (auto* side : {&rows.bins.included, &rows.bins.excluded}) {
      for (std::int64_t& c : *side) c = static_cast<std::int64_t>(counts[at++]);
    }
  }
  return rows;
}

BreakpointSweep::BreakpointSweep(const std::vector<double>& breakpoints,
                                 const std::vector<std::uint8_t>& above, exec::Executor* executor,
                                 dist::Reducer* reducer, std::uint64_t open_rows)
    : executor_(executor),
      reducer_(reducer),
      open_rows_(open_rows),
      rows_(binned_rows(breakpoints, above, reducer, min_, max_)),
      binned_(rows_, executor, {}, reducer),
      below_(kMetricBins + 1, 0) {
  total_ = static_cast<std::uint64_t>(binned_.counts().valid);
  for (std::size_t b = 0; b < kMetricBins; ++b) {
    below_[b + 1] =
        below_[b] + static_cast<std::uint64_t>(rows_.bins.included[b] + rows_.bins.excluded[b]);
  }
}

const std::vector<std::pair<double, std::uint8_t>>& BreakpointSweep::sorted(std::size_t b) {
  auto& out = sorted_[b];
  if (out.empty() && in_bin(b) > 0) {
    const BinnedMetric::BinRows& r = binned_.rows_in(b);
    for (std::size_t i = 0; i < r.values.size(); ++i) out.emplace_back(r.values[i], r.included[i]);
    std::sort(out.begin(), out.end());
  }
  return out;
}

BreakpointSweep& BreakpointSweep::finer(std::size_t b) {
  std::unique_ptr<BreakpointSweep>& level = finer_[b];
  if (!level) {
    std::vector<double> mine;
    std::vector<std::uint8_t> above;
    for (std::size_t i = 0; i < rows_.metric.size(); ++i) {
      if (rows_.bins.scale.bin(rows_.metric[i]) != b) continue;
      mine.push_back(rows_.metric[i]);
      above.push_back((rows_.flags[i] & kIncluded) != 0 ? 1 : 0);
    }
    // Its own scale spans the bin's values: a bin of the top level holding many is a
    // narrow range of keys, which the finer bins divide 16,384 times again.
    level = std::make_unique<BreakpointSweep>(mine, above, executor_, reducer_, open_rows_);
  }
  return *level;
}

double BreakpointSweep::least(std::size_t b) {
  return opens(b) ? sorted(b).front().first : finer(b).min_;
}

double BreakpointSweep::largest(std::size_t b) {
  return opens(b) ? sorted(b).back().first : finer(b).max_;
}

std::pair<double, double> BreakpointSweep::select(std::uint64_t k) {
  if (min_ == max_) return {min_, k + 1 < total_ ? min_ : kInf};
  const auto b = static_cast<std::size_t>(std::upper_bound(below_.begin(), below_.end(), k) -
                                          below_.begin() - 1);
  const std::uint64_t within = k - below_[b];
  if (within + 1 < in_bin(b)) {
    if (!opens(b)) return finer(b).select(within);
    const auto& v = sorted(b);
    return {v[within].first, v[within + 1].first};
  }
  // The bin's last: the next is the least of the next bin holding any.
  const double at = largest(b);
  if (k + 1 >= total_) return {at, kInf};
  std::size_t next = b + 1;
  while (in_bin(next) == 0) ++next;
  return {at, least(next)};
}

std::uint64_t BreakpointSweep::count_at_most(double s) {
  if (total_ == 0 || s < min_) return 0;
  if (s >= max_) return total_;
  // Every bin below s's holds only breakpoints < s, every bin above only ones > s.
  const std::size_t b = rows_.bins.scale.bin(s);
  if (in_bin(b) == 0) return below_[b];
  if (!opens(b)) return below_[b] + finer(b).count_at_most(s);
  const auto& v = sorted(b);
  const auto end =
      std::upper_bound(v.begin(), v.end(), s, [](double x, const auto& p) { return x < p.first; });
  return below_[b] + static_cast<std::uint64_t>(end - v.begin());
}

std::uint64_t BreakpointSweep::count_below(double s) {
  if (total_ == 0 || s <= min_) return 0;
  if (s > max_) return total_;
  return count_at_most(std::nextafter(s, -kInf));
}

std::pair<double, double> BreakpointSweep::gap(std::uint64_t k) {
  if (k == 0) return {-kInf, total_ > 0 ? min_ : kInf};
  if (k >= total_) return {max_, kInf};
  return select(k - 1);
}

bool BreakpointSweep::tie_end(std::uint64_t k) {
  if (k == 0) return min_ > -kInf;
  const auto [at, next] = gap(k);
  return at < next;
}

BreakpointSweep::Window BreakpointSweep::window(double slo, double shi) {
  if (!(slo < shi) || total_ == 0) return {};
  // bp(k) < shi <=> at least k breakpoints lie below shi; slo < bp(k + 1) <=> at most k
  // lie at or below slo.
  const auto below_hi = static_cast<std::int64_t>(count_below(shi));
  const auto upto_lo = static_cast<std::int64_t>(count_at_most(slo));
  return {upto_lo, std::min(below_hi, static_cast<std::int64_t>(total_) - 1)};
}

bool BreakpointSweep::usable(std::uint64_t k, double slo, double shi) {
  if (k == total_) return slo <= shi && (total_ == 0 || max_ <= shi);
  return window(slo, shi).has(k) && tie_end(k);
}

std::uint64_t BreakpointSweep::nearest_usable(std::uint64_t want, double slo, double shi) {
  std::vector<std::uint64_t> found;
  const Window w = window(slo, shi);
  const auto wanted = static_cast<std::int64_t>(want);
  if (w.lo <= w.hi) {
    // The last tie end at or before x (< E) closes the run of ties holding bp(x + 1).
    if (const std::int64_t x = std::min(wanted, w.hi); x >= w.lo) {
      const auto j = count_below(gap(static_cast<std::uint64_t>(x)).second);
      if ((j > 0 || tie_end(0)) && static_cast<std::int64_t>(j) >= w.lo) found.push_back(j);
    }
    // The first tie end at or after x closes the run of ties holding bp(x).
    if (const std::int64_t x = std::max(wanted, w.lo); x <= w.hi) {
      const auto u = static_cast<std::uint64_t>(x);
      const std::uint64_t j = u == 0 && tie_end(0) ? 0 : count_at_most(gap(u).first);
      if (static_cast<std::int64_t>(j) <= w.hi) found.push_back(j);
    }
  }
  if (usable(total_, slo, shi)) found.push_back(total_);
  std::uint64_t best = want, distance = std::numeric_limits<std::uint64_t>::max();
  for (const std::uint64_t k : found) {
    const std::uint64_t d = k > want ? k - want : want - k;
    if (d < distance || (d == distance && k < best)) {
      distance = d;
      best = k;
    }
  }
  return best;
}

// The misjudged rows at gap k, less the constant BT, are d(k) = above(k) - below(k).
struct BreakpointSweep::Search {
  Window window;
  std::uint64_t total = 0;  // E of the top level
  bool last_usable = false;
  bool any = false;
  std::int64_t best_d = 0;
  std::uint64_t best_k = 0;

  [[nodiscard]] bool usable_end(std::uint64_t k) const {
    return k == total ? last_usable : window.has(k);
  }
  void consider(std::uint64_t k, std::int64_t d) {
    if (!any || d < best_d || (d == best_d && k < best_k)) {
      any = true;
      best_d = d;
      best_k = k;
    }
  }
  // Whether gaps from `first` on with d >= bound can beat the best so far.
  [[nodiscard]] bool may_beat(std::int64_t bound, std::uint64_t first) const {
    return !any || bound < best_d || (bound == best_d && first < best_k);
  }
};

void BreakpointSweep::search(Search& s, std::uint64_t before, std::int64_t d) {
  // Every bin's last breakpoint ends a run of ties (the next bin's keys are larger), so
  // the gap after it is known from the counts alone; inside a bin, d stays within
  // [d_before - below, d_before + above] and [d_after - above, d_after + below].
  struct Inside {
    std::size_t bin;
    std::uint64_t before;  // breakpoints before the bin's
    std::int64_t d;        // d after them
    std::int64_t bound;    // no gap inside the bin has a smaller d
    std::uint64_t first;   // the first of its gaps in the window
  };
  std::vector<Inside> inside;
  for (std::size_t b = 0; b < kMetricBins; ++b) {
    const std::int64_t up = rows_.bins.included[b], down = rows_.bins.excluded[b];
    if (up + down == 0) continue;
    const std::uint64_t start = before + below_[b], end = start + in_bin(b);
    const std::int64_t d_end = d + up - down;
    const std::int64_t first = std::max(static_cast<std::int64_t>(start) + 1, s.window.lo);
    const std::int64_t last = std::min(static_cast<std::int64_t>(end) - 1, s.window.hi);
    // Equal breakpoints (min_ == max_) have no tie end between them.
    if (first <= last && min_ < max_) {
      inside.push_back(
          {b, start, d, std::max(d - down, d_end - up), static_cast<std::uint64_t>(first)});
    }
    if (s.usable_end(end)) s.consider(end, d_end);
    d = d_end;
  }
  // The small bins that may hold a better gap are opened in one exchange; a large one is
  // searched at its finer level.
  for (const Inside& c : inside) {
    if (s.may_beat(c.bound, c.first) && opens(c.bin) && sorted_.count(c.bin) == 0)
      binned_.want_bin(c.bin);
  }
  for (const Inside& c : inside) {
    if (!s.may_beat(c.bound, c.first)) continue;
    if (!opens(c.bin)) {
      finer(c.bin).search(s, c.before, c.d);
      continue;
    }
    const auto& v = sorted(c.bin);
    std::int64_t di = c.d;
    for (std::size_t i = 1; i < v.size(); ++i) {
      di += v[i - 1].second != 0 ? 1 : -1;
      const std::uint64_t k = c.before + i;
      if (v[i - 1].first < v[i].first && s.window.has(k)) s.consider(k, di);
    }
  }
}

std::uint64_t BreakpointSweep::fewest_misjudged(double slo, double shi) {
  if (total_ == 0) return 0;
  Search s;
  s.window = window(slo, shi);
  s.total = total_;
  s.last_usable = usable(total_, slo, shi);
  if (s.window.has(0) && tie_end(0)) s.consider(0, 0);
  search(s, 0, 0);
  return s.any ? s.best_k : 0;
}

}  // namespace mountscreen::screen
