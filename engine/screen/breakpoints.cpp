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
                                 dist::Reducer* reducer)
    : rows_(binned_rows(breakpoints, above, reducer, min_, max_)),
      binned_(rows_, executor, {}, reducer) {
  total_ = static_cast<std::uint64_t>(binned_.counts().valid);
}

std::uint64_t BreakpointSweep::count_at_most(double s) {
  if (total_ == 0 || s < min_) return 0;
  if (s >= max_) return total_;
  return static_cast<std::uint64_t>(binned_.at(s).bt);
}

std::uint64_t BreakpointSweep::count_below(double s) {
  if (total_ == 0 || s <= min_) return 0;
  if (s > max_) return total_;
  return static_cast<std::uint64_t>(binned_.at(std::nextafter(s, -kInf)).bt);
}

std::pair<double, double> BreakpointSweep::gap(std::uint64_t k) {
  if (k == 0) return {-kInf, total_ > 0 ? min_ : kInf};
  if (k >= total_) return {max_, kInf};
  return binned_.select(kValid, static_cast<std::size_t>(k - 1));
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
  const Window w = window(slo, shi);
  const auto i = static_cast<std::int64_t>(k);
  return w.lo <= i && i <= w.hi && tie_end(k);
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

std::uint64_t BreakpointSweep::fewest_misjudged(double slo, double shi) {
  const Window w = window(slo, shi);
  const bool last_usable = usable(total_, slo, shi);
  const auto in_window = [&](std::uint64_t k) {
    const auto i = static_cast<std::int64_t>(k);
    return w.lo <= i && i <= w.hi;
  };
  // The misjudged rows at gap k, less the constant BT: above(k) - below(k) (d below).
  bool any = false;
  std::int64_t best_d = 0;
  std::uint64_t best_k = 0;
  const auto consider = [&](std::uint64_t k, std::int64_t d) {
    if (!any || d < best_d || (d == best_d && k < best_k)) {
      any = true;
      best_d = d;
      best_k = k;
    }
  };
  if (total_ == 0) return 0;
  if (in_window(0) && tie_end(0)) consider(0, 0);
  // Every bin's last breakpoint ends a run of ties (the next bin's keys are larger), so
  // the gap after it is known from the counts alone; inside a bin, d stays within
  // [d_before - below, d_before + above] and [d_after - above, d_after + below].
  struct Candidate {
    std::size_t bin;
    std::uint64_t before;  // breakpoints in the bins below
    std::int64_t d;        // d after them
    std::int64_t bound;    // no gap inside the bin has a smaller d
    std::uint64_t first;   // its first gap in the window
  };
  std::vector<Candidate> inside;
  const MetricBins& bins = rows_.bins;
  std::uint64_t before = 0;
  std::int64_t d = 0;
  for (std::size_t b = 0; b < kMetricBins; ++b) {
    const std::int64_t up = bins.included[b], down = bins.excluded[b];
    const auto n = static_cast<std::uint64_t>(up + down);
    if (n == 0) continue;
    const std::uint64_t end = before + n;
    const std::int64_t d_end = d + up - down;
    const std::int64_t first = std::max(static_cast<std::int64_t>(before) + 1, w.lo);
    const std::int64_t last = std::min(static_cast<std::int64_t>(end) - 1, w.hi);
    if (first <= last) {
      inside.push_back(
          {b, before, d, std::max(d - down, d_end - up), static_cast<std::uint64_t>(first)});
    }
    if (end == total_ ? last_usable : in_window(end)) consider(end, d_end);
    before = end;
    d = d_end;
  }
  // Open, in one exchange, the bins that may hold a better gap than the bins' ends.
  std::vector<const Candidate*> open;
  for (const Candidate& c : inside) {
    if (!any || c.bound < best_d || (c.bound == best_d && c.first < best_k)) {
      open.push_back(&c);
      binned_.want_bin(c.bin);
    }
  }
  std::vector<std::pair<double, std::uint8_t>> sorted;
  for (const Candidate* c : open) {
    const BinnedMetric::BinRows& r = binned_.rows_in(c->bin);
    sorted.clear();
    for (std::size_t i = 0; i < r.values.size(); ++i)
      sorted.emplace_back(r.values[i], r.included[i]);
    std::sort(sorted.begin(), sorted.end());
    std::int64_t di = c->d;
    for (std::size_t i = 1; i < sorted.size(); ++i) {
      di += sorted[i - 1].second != 0 ? 1 : -1;
      const std::uint64_t k = c->before + i;
      if (sorted[i - 1].first < sorted[i].first && in_window(k)) consider(k, di);
    }
  }
  return any ? best_k : 0;
}

}  // namespace mountscreen::screen
