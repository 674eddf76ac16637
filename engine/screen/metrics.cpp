#include "engine/screen/metrics.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

namespace mountscreen::screen {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

Counts count(const RuleSetRows& rows) {
  Counts c;
  c.total = static_cast<std::int64_t>(rows.flags.size());
  // Branch-free sums (kIncluded is only ever set together with kValid).
  std::int64_t valid = 0, included = 0;
  for (const std::uint8_t f : rows.flags) {
    valid += f & kValid;
    included += (f & kIncluded) >> 1;
  }
  c.valid = valid;
  c.included = included;
  c.invalid = c.total - c.valid;
  c.excluded = c.valid - c.included;
  return c;
}

AtThreshold at_from_counts(double t, std::int64_t bt, std::int64_t included,
                           std::int64_t included_ok) {
  AtThreshold a;
  a.threshold = t;
  a.bt = bt;
  a.at_i = included - included_ok;
  a.bt_e = bt - included_ok;
  a.rpi = a.bt > 0 ? static_cast<double>(a.at_i + a.bt_e) / static_cast<double>(a.bt) : kNaN;
  a.precision =
      included > 0 ? static_cast<double>(included_ok) / static_cast<double>(included) : kNaN;
  a.recall = a.bt > 0 ? static_cast<double>(included_ok) / static_cast<double>(a.bt) : kNaN;
  return a;
}

namespace {

// Why the switch-over is undefined for these counts, or nullptr.
const char* switchover_undefined(const Counts& c) {
  if (c.included == 0) return "the rule set includes no valid setup";
  if (c.excluded == 0) return "the rule set excludes no valid setup";
  return nullptr;
}

// The percentile's ranks over m values, and the interpolation between them.
struct PercentileRanks {
  std::size_t lo;
  double h;
};
PercentileRanks percentile_ranks(std::int64_t m, double p) {
  const double h = (static_cast<double>(m) - 1.0) * p / 100.0;
  return {std::min(static_cast<std::size_t>(std::floor(h)), static_cast<std::size_t>(m - 1)), h};
}
double interpolate(const PercentileRanks& r, std::int64_t m, std::pair<double, double> v) {
  const double v_hi = r.lo + 1 < static_cast<std::size_t>(m) ? v.second : v.first;
  return v.first + (r.h - static_cast<double>(r.lo)) * (v_hi - v.first);
}

}  // namespace

AtThreshold at_threshold(const RuleSetRows& rows, double t) {
  // Branch-free sums; an invalid row is never acceptable.
  std::int64_t included = 0, bt = 0, included_ok = 0;
  const double* m = rows.metric.data();
  const std::uint8_t* flags = rows.flags.data();
  for (std::size_t i = 0; i < rows.flags.size(); ++i) {
    const std::int64_t ok = (m[i] <= t ? 1 : 0) & (flags[i] & kValid);
    const std::int64_t inc = (flags[i] & kIncluded) >> 1;
    bt += ok;
    included += inc;
    included_ok += inc & ok;
  }
  return at_from_counts(t, bt, included, included_ok);
}

Switchover switchover(const RuleSetRows& rows) {
  Switchover s;
  const Counts c = count(rows);
  if (const char* why = switchover_undefined(c)) {
    s.reason = why;
    return s;
  }
  s.defined = true;
  s.at = at_threshold(rows,
                      select_metric(rows, kValid, static_cast<std::size_t>(c.included - 1)).first);
  return s;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return kNaN;
  const double h = (static_cast<double>(values.size()) - 1.0) * p / 100.0;
  const auto lo = std::min(static_cast<std::size_t>(std::floor(h)), values.size() - 1);
  // The order statistics of rank lo and lo + 1 by selection (linear), not a sort.
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(lo);
  std::nth_element(values.begin(), at, values.end());
  const double v_lo = *at;
  const double v_hi = lo + 1 < values.size() ? *std::min_element(at + 1, values.end()) : v_lo;
  return v_lo + (h - static_cast<double>(lo)) * (v_hi - v_lo);
}

std::vector<double> included_metric(const RuleSetRows& rows) {
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(count(rows).included));
  for (std::size_t i = 0; i < rows.flags.size(); ++i) {
    if ((rows.flags[i] & kValid) && (rows.flags[i] & kIncluded)) v.push_back(rows.metric[i]);
  }
  return v;
}

std::pair<double, double> select_metric(const RuleSetRows& rows, std::uint8_t need, std::size_t k) {
  // Radix selection on the keys, 16 bits at a time: one pass over the rows counts the
  // selected values per top-16-bit bucket; a second collects the bucket that holds rank
  // k (and the smallest value above it); deeper levels narrow the candidates the same
  // way until few are left, then nth_element.
  const double* x = rows.metric.data();
  const std::uint8_t* f = rows.flags.data();
  const std::size_t n = rows.flags.size();
  constexpr std::size_t kBins = std::size_t{1} << 16;
  constexpr std::size_t kFew = 4096;
  // Every loop is branch-free: whether a row is selected is as random as the data.
  std::vector<std::uint32_t> hist(kBins + 1, 0);  // the last bin: rows not selected
  const auto bin_of = [&](std::size_t i) -> std::uint64_t {
    // Arithmetic, not a conditional: a branch on `selected` mispredicts half the time.
    const std::uint64_t sel = (f[i] & need) == need ? 1 : 0;
    return (order_key(x[i]) >> 48) * sel + kBins * (1 - sel);
  };
  {
    // Four interleaved histograms: runs of equal bins (clustered data) would otherwise
    // serialise on one counter's store-to-load latency.
    std::vector<std::uint32_t> h4(4 * (kBins + 1), 0);
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
      ++h4[bin_of(i)];
      ++h4[(kBins + 1) + bin_of(i + 1)];
      ++h4[2 * (kBins + 1) + bin_of(i + 2)];
      ++h4[3 * (kBins + 1) + bin_of(i + 3)];
    }
    for (; i < n; ++i) ++h4[bin_of(i)];
    for (std::size_t j = 0; j <= kBins; ++j) {
      hist[j] = h4[j] + h4[(kBins + 1) + j] + h4[2 * (kBins + 1) + j] + h4[3 * (kBins + 1) + j];
    }
  }
  std::size_t bin = 0, before = 0;
  while (before + hist[bin] <= k) before += hist[bin++];
  std::vector<double> cand(hist[bin] + 1);  // + 1: the unconditional store's slack
  {
    double* c = cand.data();
    std::size_t j = 0;
    for (std::size_t i = 0; i < n; ++i) {
      c[j] = x[i];
      j += bin_of(i) == bin ? 1 : 0;
    }
    cand.resize(j);
  }
  // The (k+1)-th value is in `cand` unless rank k is the last of its bin; then it is
  // the smallest value of the next bin in use, found by one more pass (rarely needed).
  const auto next_bin_min = [&](std::size_t after) -> std::optional<double> {
    std::size_t nb = after + 1;
    while (nb < kBins && hist[nb] == 0) ++nb;
    if (nb >= kBins) return std::nullopt;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      const double v = bin_of(i) == nb ? x[i] : std::numeric_limits<double>::infinity();
      best = std::min(best, v);
    }
    return best;
  };
  std::size_t rank = k - before;  // rank within `cand`
  // Deeper levels narrow `cand` in place; values past the chosen sub-bin are kept
  // aside only as their minimum.
  std::optional<double> above_cand;
  for (int shift = 32; shift >= 0 && cand.size() > kFew; shift -= 16) {
    std::fill(hist.begin(), hist.end(), 0);
    for (const double v : cand) ++hist[(order_key(v) >> shift) & (kBins - 1)];
    std::size_t sub = 0, below = 0;
    while (below + hist[sub] <= rank) below += hist[sub++];
    std::size_t j = 0;
    double best = std::numeric_limits<double>::infinity();
    bool any = false;
    for (std::size_t i = 0; i < cand.size(); ++i) {
      const double v = cand[i];
      const std::uint64_t b = (order_key(v) >> shift) & (kBins - 1);
      if (b > sub) {
        best = std::min(best, v);
        any = true;
      }
      cand[j] = v;  // j <= i: in place
      j += b == sub ? 1 : 0;
    }
    if (any) above_cand = above_cand ? std::min(*above_cand, best) : best;
    cand.resize(j);
    rank -= below;
  }
  const auto at = cand.begin() + static_cast<std::ptrdiff_t>(rank);
  std::nth_element(cand.begin(), at, cand.end());
  if (at + 1 != cand.end()) return {*at, *std::min_element(at + 1, cand.end())};
  if (above_cand) return {*at, *above_cand};
  const std::optional<double> after = next_bin_min(bin);
  return {*at, after ? *after : *at};
}

double included_percentile(const RuleSetRows& rows, double p) {
  const std::int64_t m = count(rows).included;
  if (m == 0) return kNaN;
  // The same arithmetic as percentile() on the included values.
  const PercentileRanks r = percentile_ranks(m, p);
  return interpolate(r, m, select_metric(rows, kValid | kIncluded, r.lo));
}

// ---- BinnedMetric ----

namespace {

// The rows of bin `b` holding every flag of `need` (kValid, or kValid | kIncluded).
std::int64_t in_bin(const MetricBins& bins, std::size_t b, std::uint8_t need) {
  return (need & kIncluded) != 0 ? bins.included[b] : bins.included[b] + bins.excluded[b];
}

// The bin holding rank k (0-based) of the rows holding `need`, and how many such rows
// lie in the bins below it.
std::pair<std::size_t, std::int64_t> bin_of_rank(const MetricBins& bins, std::uint8_t need,
                                                 std::int64_t k) {
  std::int64_t before = 0;
  std::size_t b = 0;
  while (b + 1 < kMetricBins && before + in_bin(bins, b, need) <= k)
    before += in_bin(bins, b++, need);
  return {b, before};
}

}  // namespace

Counts binned_counts(const MetricBins& bins) {
  Counts c;
  for (std::size_t b = 0; b < bins.included.size(); ++b) {
    c.included += bins.included[b];
    c.excluded += bins.excluded[b];
  }
  c.valid = c.total = c.included + c.excluded;
  return c;
}

KeyRange estimate_rank_keys(const MetricBins& bins, std::uint8_t need, double share,
                            bool share_from_sample, double unseen) {
  if (!bins.built()) return {};
  std::int64_t m = 0;
  for (std::size_t b = 0; b < kMetricBins; ++b) m += in_bin(bins, b, need);
  if (m == 0) return {};
  // The sample's rank of a share p errs by sqrt(p (1 - p) / m) times the finite
  // population's correction sqrt(unseen); a share itself estimated from the sample (the
  // switch-over's) errs as much again.
  const double md = static_cast<double>(m);
  const double p = std::clamp(share, 0.0, 1.0);
  const double variance =
      p * (1.0 - p) * (share_from_sample ? 2.0 : 1.0) * std::clamp(unseen, 0.0, 1.0);
  const double d = 8.0 * std::sqrt(variance / md) + 2.0 / md;
  const auto bin_of_share = [&](double s) {
    const auto k = static_cast<std::int64_t>(std::clamp(std::floor(s * md), 0.0, md - 1.0));
    return bin_of_rank(bins, need, k).first;
  };
  KeyRange r;
  if (share - d > 0.0) r.lo = bins.scale.keys_of(bin_of_share(share - d)).lo;
  if (share + d < 1.0) r.hi = bins.scale.keys_of(bin_of_share(share + d)).hi;
  return r;
}

BinnedMetric::BinnedMetric(const RuleSetRows& rows, exec::Executor* executor, Regather regather,
                           dist::Reducer* reducer)
    : rows_(rows),
      bins_(rows.bins),
      executor_(executor),
      regather_(std::move(regather)),
      reducer_(reducer),
      open_index_(kMetricBins, -1) {
  if (!bins_.built())
    throw std::logic_error("BinnedMetric: the rows were evaluated without metric bins");
  counts_ = binned_counts(bins_);
  counts_.total = static_cast<std::int64_t>(rows.n_rows);
  counts_.invalid = counts_.total - counts_.valid;
}

std::int64_t BinnedMetric::count_in(std::size_t b, std::uint8_t need) const {
  return in_bin(bins_, b, need);
}

BinnedMetric::Rank BinnedMetric::locate(std::uint8_t need, std::size_t k) const {
  Rank r;
  const auto rank = static_cast<std::int64_t>(k);
  const auto [bin, before] = bin_of_rank(bins_, need, rank);
  r.bin = bin;
  r.within = static_cast<std::size_t>(rank - before);
  r.next = r.bin + 1;
  while (r.next < kMetricBins && count_in(r.next, need) == 0) ++r.next;
  return r;
}

void BinnedMetric::want_rank(const Rank& r, std::uint8_t need) {
  wanted_.push_back(r.bin);
  // Rank k + 1 lies in the next bin in use when k is its bin's last value.
  if (static_cast<std::int64_t>(r.within) + 1 >= count_in(r.bin, need) && r.next < kMetricBins) {
    wanted_.push_back(r.next);
  }
}

void BinnedMetric::want_select(std::uint8_t need, std::size_t k) {
  want_rank(locate(need, k), need);
}

void BinnedMetric::want_at(double t) {
  if (!std::isnan(t)) wanted_.push_back(bins_.scale.bin(t));
}

void BinnedMetric::want_included_percentile(double p) {
  if (counts_.included == 0) return;
  want_select(kValid | kIncluded, percentile_ranks(counts_.included, p).lo);
}

void BinnedMetric::want_switchover() {
  if (switchover_undefined(counts_) == nullptr)
    want_select(kValid, static_cast<std::size_t>(counts_.included - 1));
}

void BinnedMetric::want_bin(std::size_t bin) { wanted_.push_back(bin); }

const BinnedMetric::BinRows& BinnedMetric::rows_in(std::size_t bin) {
  if (open_index_.at(bin) < 0) open(bin);
  return rows_of(bin);
}

void BinnedMetric::open(std::size_t bin) {
  wanted_.push_back(bin);
  std::vector<std::size_t> todo;
  for (const std::size_t b : wanted_) {
    if (open_index_[b] < 0 && std::find(todo.begin(), todo.end(), b) == todo.end())
      todo.push_back(b);
  }
  wanted_.clear();
  // An empty bin opens without a pass.
  std::size_t kept = 0;
  for (const std::size_t b : todo) {
    if (count_in(b, kValid) != 0) {
      todo[kept++] = b;
    } else {
      open_index_[b] = static_cast<std::int32_t>(open_bins_.size());
      open_bins_.emplace_back();
    }
  }
  todo.resize(kept);
  if (todo.empty()) return;
  std::vector<std::uint8_t> opening(kMetricBins + 1, 0);  // + 1: the invalid cell
  for (std::size_t i = 0; i < todo.size(); ++i) {
    opening[todo[i]] = 1;
    open_index_[todo[i]] = static_cast<std::int32_t>(open_bins_.size() + i);
  }
  open_bins_.resize(open_bins_.size() + todo.size());
  if (reducer_ == nullptr) {
    collect(todo, opening);
    return;
  }
  // Every rank collects its rows of the bins (a rank's regather may fail: settled),
  // then every rank gets every rank's.
  reducer_->settled([&] { collect(todo, opening); });
  share(open_bins_.size() - todo.size(), todo.size());
}

void BinnedMetric::share(std::size_t first, std::size_t count) {
  if (reducer_->size() == 1) return;
  std::string mine;
  for (std::size_t i = first; i < first + count; ++i) {
    const BinRows& o = open_bins_[i];
    const std::uint64_t n = o.values.size();
    mine.append(reinterpret_cast<const char*>(&n), sizeof n);
    mine.append(reinterpret_cast<const char*>(o.values.data()), n * sizeof(double));
    mine.append(reinterpret_cast<const char*>(o.included.data()), n);
  }
  const std::vector<std::string> all = reducer_->all_gather(mine);
  for (std::size_t i = first; i < first + count; ++i) open_bins_[i] = {};
  for (const std::string& bytes : all) {
    std::size_t at = 0;
    for (std::size_t i = first; i < first + count; ++i) {
      BinRows& o = open_bins_[i];
      std::uint64_t n = 0;
      std::memcpy(&n, bytes.data() + at, sizeof n);
      at += sizeof n;
      if (n == 0) continue;  // memcpy wants valid pointers even for no bytes
      const std::size_t old = o.values.size();
      o.values.resize(old + n);
      o.included.resize(old + n);
      std::memcpy(o.values.data() + old, bytes.data() + at, n * sizeof(double));
      at += n * sizeof(double);
      std::memcpy(o.included.data() + old, bytes.data() + at, n);
      at += n;
    }
  }
}

void BinnedMetric::collect(const std::vector<std::size_t>& todo,
                           const std::vector<std::uint8_t>& opening) {
  if (!rows_.gathered.complete.empty()) {
    // Rows not kept: the bins come from the rows the scan gathered; those it did not
    // gather are read again, all in one more pass.
    std::vector<std::size_t> missed;
    for (const std::size_t b : todo) {
      if (!rows_.gathered.has(b)) missed.push_back(b);
    }
    GatheredBins again;
    if (!missed.empty()) {
      if (!regather_) {
        throw std::logic_error(
            fmt::format("BinnedMetric: metric bin {} was not gathered and cannot be read again",
                        missed.front()));
      }
      std::sort(missed.begin(), missed.end());
      again = regather_(missed);
      ++regathers_;
      for (const std::size_t b : missed) {
        if (!again.has(b)) throw std::logic_error("BinnedMetric: the regather missed a bin");
      }
    }
    for (const GatheredBins* source : {&rows_.gathered, static_cast<const GatheredBins*>(&again)}) {
      for (const GatheredRows& g : source->parts) {
        for (std::size_t i = 0; i < g.values.size(); ++i) {
          const std::size_t b = g.cells[i] >> 1;
          // A bin the scan gathered comes from the scan's rows only.
          if (opening[b] == 0 || (source == &again && rows_.gathered.has(b))) continue;
          BinRows& o = open_bins_[static_cast<std::size_t>(open_index_[b])];
          o.values.push_back(g.values[i]);
          o.included.push_back(static_cast<std::uint8_t>(g.cells[i] & 1U));
        }
      }
    }
    return;
  }
  // One pass over the rows, cut into a part per core; the parts' values are appended
  // in part order (the order inside a bin does not change any result anyway).
  const std::size_t n = rows_.flags.size();
  const std::size_t parts = std::clamp<std::size_t>(
      executor_ != nullptr ? static_cast<std::size_t>(executor_->threads()) : 1, 1,
      std::max<std::size_t>(1, n / (std::size_t{1} << 16)));
  std::vector<std::vector<BinRows>> found(parts, std::vector<BinRows>(todo.size()));
  const std::size_t first_new = open_bins_.size() - todo.size();
  const auto gather = [&, scale = bins_.scale](std::size_t part) {
    const std::size_t begin = n * part / parts, end = n * (part + 1) / parts;
    const double* m = rows_.metric.data();
    const std::uint8_t* f = rows_.flags.data();
    const std::uint8_t* wanted = opening.data();
    std::vector<BinRows>& out = found[part];
    // Which rows fall in a wanted bin, a block at a time with no branch (the scale in
    // registers), then the few that do are appended.
    std::uint32_t cell[kCellBlock];
    for (std::size_t start = begin; start < end; start += kCellBlock) {
      const std::size_t len = std::min(kCellBlock, end - start);
      bin_cells(scale, m + start, f + start, len, cell);
      std::uint32_t any = 0;
      for (std::size_t i = 0; i < len; ++i) any |= wanted[cell[i] >> 1];
      if (any == 0) continue;
      for (std::size_t i = 0; i < len; ++i) {
        if (wanted[cell[i] >> 1] == 0) continue;
        const std::size_t r = start + i;
        BinRows& o = out[static_cast<std::size_t>(open_index_[cell[i] >> 1]) - first_new];
        o.values.push_back(m[r]);
        o.included.push_back(static_cast<std::uint8_t>((f[r] & kIncluded) >> 1));
      }
    }
  };
  if (executor_ != nullptr) {
    executor_->parallel_for(parts, gather);
  } else {
    for (std::size_t part = 0; part < parts; ++part) gather(part);
  }
  for (std::size_t i = 0; i < todo.size(); ++i) {
    BinRows& o = open_bins_[first_new + i];
    for (const auto& part : found) {
      o.values.insert(o.values.end(), part[i].values.begin(), part[i].values.end());
      o.included.insert(o.included.end(), part[i].included.begin(), part[i].included.end());
    }
  }
}

std::pair<double, double> BinnedMetric::select(std::uint8_t need, std::size_t k) {
  const Rank r = locate(need, k);
  want_rank(r, need);
  open(r.bin);
  const auto values_of = [&](std::size_t b) {
    const BinRows& o = rows_of(b);
    if ((need & kIncluded) == 0) return o.values;
    std::vector<double> v;
    for (std::size_t i = 0; i < o.values.size(); ++i) {
      if (o.included[i] != 0) v.push_back(o.values[i]);
    }
    return v;
  };
  std::vector<double> cand = values_of(r.bin);
  const auto at = cand.begin() + static_cast<std::ptrdiff_t>(r.within);
  std::nth_element(cand.begin(), at, cand.end());
  if (at + 1 != cand.end()) return {*at, *std::min_element(at + 1, cand.end())};
  if (r.next >= kMetricBins) return {*at, *at};
  const std::vector<double> next = values_of(r.next);
  return {*at, *std::min_element(next.begin(), next.end())};
}

AtThreshold BinnedMetric::at(double t) {
  if (std::isnan(t)) return at_from_counts(t, 0, counts_.included, 0);  // nothing is <= NaN
  const std::size_t b = bins_.scale.bin(t);
  open(b);
  // Every bin below t's holds only values < t, every bin above only values > t.
  std::int64_t bt = 0, included_ok = 0;
  for (std::size_t c = 0; c < b; ++c) {
    bt += bins_.included[c] + bins_.excluded[c];
    included_ok += bins_.included[c];
  }
  const BinRows& o = rows_of(b);
  for (std::size_t i = 0; i < o.values.size(); ++i) {
    const std::int64_t ok = o.values[i] <= t ? 1 : 0;
    bt += ok;
    included_ok += ok & o.included[i];
  }
  return at_from_counts(t, bt, counts_.included, included_ok);
}

Switchover BinnedMetric::switchover() {
  Switchover s;
  if (const char* why = switchover_undefined(counts_)) {
    s.reason = why;
    return s;
  }
  s.defined = true;
  s.at = at(select(kValid, static_cast<std::size_t>(counts_.included - 1)).first);
  return s;
}

double BinnedMetric::included_percentile(double p) {
  const std::int64_t m = counts_.included;
  if (m == 0) return kNaN;
  const PercentileRanks r = percentile_ranks(m, p);
  return interpolate(r, m, select(kValid | kIncluded, r.lo));
}

}  // namespace mountscreen::screen
