#include "engine/screen/metrics.hpp"
#include "engine/exec/executor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace mountscreen::screen {
namespace {

RuleSetRows random_rows(std::mt19937& rng, std::size_t n, double p_include) {
  RuleSetRows r;
  r.n_rows = n;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    // Rounded values: many ties, the hard case for thresholds.
    r.metric.push_back(std::round(u(rng) * 50.0));
    std::uint8_t f = kValid;
    if (u(rng) < p_include) f |= kIncluded;
    if (u(rng) < 0.05) {
      f = 0;
      r.metric.back() = std::nan("");
    }
    r.flags.push_back(f);
  }
  return r;
}

// The oracle of every selection: the metric values of the rows holding `need`, sorted.
std::vector<double> sorted_selected(const RuleSetRows& r, std::uint8_t need) {
  std::vector<double> out;
  for (std::size_t i = 0; i < r.flags.size(); ++i) {
    if ((r.flags[i] & need) == need) out.push_back(r.metric[i]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Percentile, LinearInterpolationLikeNumpy) {
  // numpy.percentile([1, 2, 3, 4], 95) = 3.85; ([10], p) = 10; ([1, 3], 50) = 2.
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 95), 3.85);
  EXPECT_DOUBLE_EQ(percentile({10}, 37), 10.0);
  EXPECT_DOUBLE_EQ(percentile({1, 3}, 50), 2.0);
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4, 5}, 0), 1.0);
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4, 5}, 100), 5.0);
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
}

TEST(AtThreshold, CountsFollowTheDefinitions) {
  RuleSetRows r;
  r.metric = {1, 2, 3, 4, 5, 6};
  r.flags = {kValid | kIncluded, kValid, kValid | kIncluded, kValid, kValid | kIncluded, kValid};
  const AtThreshold a = at_threshold(r, 3.5);
  EXPECT_EQ(a.bt, 3);    // 1, 2, 3
  EXPECT_EQ(a.at_i, 1);  // 5 included above 3.5
  EXPECT_EQ(a.bt_e, 1);  // 2 excluded below
  EXPECT_DOUBLE_EQ(a.rpi, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(a.precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(a.recall, 2.0 / 3.0);
  EXPECT_TRUE(std::isnan(at_threshold(r, 0.5).rpi));  // BT = 0
}

TEST(Switchover, IsTheSmallestValueWhereExcludedGoodCatchUpWithIncludedBad) {
  // The definition by brute force over every metric value, against the order-statistic
  // identity the implementation uses.
  std::mt19937 rng(8);
  for (int trial = 0; trial < 50; ++trial) {
    const RuleSetRows r = random_rows(rng, 300, 0.1 + 0.8 * trial / 50.0);
    const Switchover s = switchover(r);
    const Counts c = count(r);
    ASSERT_TRUE(s.defined);
    double brute = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < r.metric.size(); ++i) {
      if (!(r.flags[i] & kValid)) continue;
      const AtThreshold a = at_threshold(r, r.metric[i]);
      if (a.bt_e >= a.at_i) brute = std::min(brute, r.metric[i]);
      // Identity: BT-E - AT-I = BT - #included.
      EXPECT_EQ(a.bt_e - a.at_i, a.bt - c.included);
    }
    EXPECT_EQ(s.at.threshold, brute) << trial;
  }
}

TEST(Switchover, UndefinedWhenNothingOrEverythingIsIncluded) {
  RuleSetRows r;
  r.metric = {1, 2};
  r.flags = {kValid, kValid};
  EXPECT_FALSE(switchover(r).defined);
  r.flags = {kValid | kIncluded, kValid | kIncluded};
  EXPECT_FALSE(switchover(r).defined);
  EXPECT_FALSE(switchover(r).reason.empty());
}

// Bins as evaluate() counts them, with a chosen scale.
void count_bins(RuleSetRows& r, const BinScale& scale) {
  MetricBinCounter c(scale);
  // In two uneven pieces, as workers add them.
  const std::size_t half = r.flags.size() / 3;
  c.add(r.metric.data(), r.flags.data(), half);
  c.add(r.metric.data() + half, r.flags.data() + half, r.flags.size() - half);
  r.bins = {};
  c.flush_into(r.bins);
}

TEST(BinnedMetric, EqualsTheSortedOrderStatisticsAndDirectCountsForAnyScale) {
  // Oracle: a sort of the selected values, and at_threshold's direct pass, on data
  // with ties, a tight cluster, infinities, signed zeros, NaN (invalid) rows; binned at
  // the right range, too narrow a range (values clamp into the edge bins), one value
  // (every row in one bin) and no range at all.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double inf = std::numeric_limits<double>::infinity();
  for (int trial = 0; trial < 80; ++trial) {
    RuleSetRows r;
    const std::size_t n = 1 + static_cast<std::size_t>(u(rng) * (trial % 5 == 1 ? 50000 : 4000));
    r.n_rows = n;
    const double p_include = trial % 7 == 0 ? 0.0 : trial % 7 == 1 ? 1.0 : u(rng);
    for (std::size_t i = 0; i < n; ++i) {
      double v = 0.0;
      switch (trial % 5) {
        case 0:
          v = std::round(u(rng) * 20.0);
          break;
        case 1:
          v = u(rng) < 0.98 ? 1.0 + std::round(u(rng) * 1e4) * 1e-12 : u(rng) * 1e6;
          break;
        case 2:
          v = u(rng) < 0.01 ? -inf : u(rng) < 0.01 ? inf : u(rng) - 0.5;
          break;
        case 3:
          v = u(rng) < 0.5 ? -0.0 : 0.0;
          break;
        default:
          v = 0.4 + 11.5 * u(rng);
          break;
      }
      std::uint8_t f = u(rng) < 0.93 ? kValid : 0;
      if (f != 0 && u(rng) < p_include) f |= kIncluded;
      r.metric.push_back(f != 0 ? v : std::nan(""));
      r.flags.push_back(f);
    }
    double lo = inf, hi = -inf;
    for (std::size_t i = 0; i < n; ++i) {
      if (r.flags[i] != 0) lo = std::min(lo, r.metric[i]), hi = std::max(hi, r.metric[i]);
    }
    if (lo > hi) lo = hi = 0.0;
    const double mid = lo + (hi - lo) / 2;
    const BinScale scales[] = {BinScale::covering(lo, hi),
                               BinScale::covering(lo, std::isfinite(mid) ? mid : lo),
                               BinScale::covering(hi, hi), BinScale{}};
    for (const BinScale& scale : scales) {
      count_bins(r, scale);
      // The same rows as a scan that keeps none leaves them: the bins, and every bin's
      // rows gathered.
      RuleSetRows g;
      g.n_rows = r.n_rows;
      g.bins = r.bins;
      g.gathered.complete.assign(kMetricBins + 1, 1);
      g.gathered.complete[kMetricBins] = 0;
      gather_rows(scale, r.metric.data(), r.flags.data(), n, cell_spans(g.gathered.complete),
                  g.gathered.parts.emplace_back());
      for (const RuleSetRows* source : {&r, &g}) {
        const std::string where = "trial " + std::to_string(trial) + " shift " +
                                  std::to_string(scale.shift) +
                                  (source == &g ? " gathered" : " kept");
        exec::Executor executor(1 + trial % 2);
        BinnedMetric b(*source, &executor);
        const Counts want = count(r);
        EXPECT_EQ(b.counts().total, want.total) << where;
        EXPECT_EQ(b.counts().valid, want.valid) << where;
        EXPECT_EQ(b.counts().included, want.included) << where;
        EXPECT_EQ(b.counts().invalid, want.invalid) << where;
        for (const std::uint8_t need : {kValid, static_cast<std::uint8_t>(kValid | kIncluded)}) {
          const std::vector<double> sorted = sorted_selected(r, need);
          for (std::size_t k = 0; k < sorted.size(); k += 1 + sorted.size() / 23) {
            if (k % 2 == 0) b.want_select(need, k);  // announced or not: the same answer
            const auto [v, next] = b.select(need, k);
            ASSERT_EQ(v, sorted[k]) << where << " k " << k;
            ASSERT_EQ(next, k + 1 < sorted.size() ? sorted[k + 1] : sorted[k])
                << where << " k " << k;
          }
          if (!sorted.empty() && need == (kValid | kIncluded)) {
            ASSERT_EQ(b.included_percentile(95.0), percentile(sorted, 95.0)) << where;
          }
        }
        const double thresholds[] = {
            lo, hi, mid, -inf, inf, std::nan(""), -0.0, 0.0, r.metric[n / 2], 1e300};
        for (const double t : thresholds) {
          const AtThreshold got = b.at(t), direct = at_threshold(r, t);
          ASSERT_EQ(got.bt, direct.bt) << where << " t " << t;
          ASSERT_EQ(got.at_i, direct.at_i) << where << " t " << t;
          ASSERT_EQ(got.bt_e, direct.bt_e) << where << " t " << t;
        }
        const Switchover so = b.switchover(), direct = switchover(r);
        ASSERT_EQ(so.defined, direct.defined) << where;
        ASSERT_EQ(so.reason, direct.reason) << where;
        if (so.defined) {
          ASSERT_EQ(so.at.threshold, direct.at.threshold) << where;
          ASSERT_EQ(so.at.bt, direct.at.bt) << where;
          ASSERT_EQ(so.at.at_i, direct.at.at_i) << where;
        }
      }
      // Nothing gathered and no way to read a bin again: an answer that needs a bin
      // with rows is a logic error, one that needs none is not.
      RuleSetRows none = g;
      none.gathered = {};
      none.gathered.complete.assign(kMetricBins + 1, 0);
      BinnedMetric b(none);
      if (count(r).valid > 0) {
        EXPECT_THROW(b.select(kValid, 0), std::logic_error);
      }
      EXPECT_NO_THROW(b.at(std::nan("")));
      // With a regather (here from the kept rows, as a second scan would give them)
      // every answer equals the direct one, in one extra read per opening.
      std::vector<std::vector<std::size_t>> asked;
      BinnedMetric again(none, nullptr, [&](const std::vector<std::size_t>& bins) {
        asked.push_back(bins);
        GatheredBins out;
        out.complete.assign(kMetricBins + 1, 0);
        for (const std::size_t bin : bins) out.complete[bin] = 1;
        gather_rows(scale, r.metric.data(), r.flags.data(), n, cell_spans(out.complete),
                    out.parts.emplace_back());
        return out;
      });
      again.want_switchover();
      const Switchover so = again.switchover(), direct = switchover(r);
      ASSERT_EQ(so.defined, direct.defined) << trial;
      if (so.defined) {
        EXPECT_EQ(so.at.threshold, direct.at.threshold) << trial;
        EXPECT_EQ(so.at.bt, direct.at.bt) << trial;
        EXPECT_EQ(again.regathers(), 1) << trial;
        ASSERT_EQ(asked.size(), 1U);
        EXPECT_TRUE(std::is_sorted(asked[0].begin(), asked[0].end()));
      }
    }
  }
}

TEST(EstimateRankKeys, HoldsTheWholeDataRankFromAFairSampleAndLittleElse) {
  // Rows in random order; the sample is the first n0 of them (a first row group). For
  // each trial, share and selection the whole data's order statistic of that rank must
  // lie in the keys estimated from the sample, and when the sample holds a few thousand
  // rows of the selection the keys must hold few of all the rows (else gathering them
  // would be no saving; fewer rows give wider keys). Shares as screening uses them: the
  // percentile of the included, and the switch-over's rank (the sample's included share
  // among the valid).
  std::mt19937 rng(41);
  std::lognormal_distribution<double> vdv(0.8, 0.5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr std::size_t kRows = 100000, kSample = 10000;
  int checked = 0, narrow = 0;
  for (int trial = 0; trial < 25; ++trial) {
    const double p_include = 0.05 + 0.9 * u(rng);
    std::vector<double> m(kRows);
    std::vector<std::uint8_t> f(kRows);
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < kRows; ++i) {
      m[i] = vdv(rng);
      f[i] = static_cast<std::uint8_t>(kValid | (u(rng) < p_include ? kIncluded : 0));
      if (u(rng) < 0.02) f[i] = 0;  // invalid
      lo = std::min(lo, m[i]);
      hi = std::max(hi, m[i]);
    }
    // The sample: the first tenth of the rows, or the first nine tenths (whose ranks err
    // less: a third as much, with the finite population's correction).
    const std::size_t n_sample = trial % 2 == 0 ? kSample : 9 * kSample;
    const double unseen = 1.0 - static_cast<double>(n_sample) / static_cast<double>(kRows);
    MetricBinCounter counter(BinScale::covering(lo, hi));
    counter.add(m.data(), f.data(), n_sample);
    MetricBins sample;
    counter.flush_into(sample);
    const Counts c = binned_counts(sample);
    const double switch_share = static_cast<double>(c.included) / static_cast<double>(c.valid);
    for (const auto& [need, share] : std::vector<std::pair<std::uint8_t, double>>{
             {kValid | kIncluded, 0.95}, {kValid | kIncluded, 0.5}, {kValid, switch_share}}) {
      std::vector<double> all;
      for (std::size_t i = 0; i < kRows; ++i) {
        if ((f[i] & need) == need) all.push_back(m[i]);
      }
      std::sort(all.begin(), all.end());
      // The rank screening selects: (N - 1) p for a percentile, N_included - 1 for the
      // switch-over.
      std::size_t k =
          static_cast<std::size_t>(std::floor((static_cast<double>(all.size()) - 1) * share));
      if (need == kValid) {
        std::size_t included = 0;
        for (std::size_t i = 0; i < kRows; ++i) included += (f[i] & kIncluded) != 0;
        k = included - 1;
      }
      const KeyRange r = estimate_rank_keys(sample, need, share, need == kValid, unseen);
      const std::uint64_t key = order_key(all[k]);
      EXPECT_LE(r.lo, key) << "trial " << trial << " share " << share;
      EXPECT_GE(r.hi, key) << "trial " << trial << " share " << share;
      const auto inside = std::count_if(all.begin(), all.end(), [&](double v) {
        return order_key(v) >= r.lo && order_key(v) <= r.hi;
      });
      std::size_t in_sample = 0;
      for (std::size_t i = 0; i < n_sample; ++i) in_sample += (f[i] & need) == need;
      if (in_sample >= 4000) {
        EXPECT_LT(static_cast<double>(inside), 0.25 * static_cast<double>(all.size()))
            << "trial " << trial << " share " << share;
        ++narrow;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 75);
  EXPECT_GT(narrow, 30);
  // No row of the selection in the sample, or no sample: everything.
  const double one = 1.0;
  const std::uint8_t excluded = kValid;
  MetricBinCounter counter(BinScale{});
  counter.add(&one, &excluded, 1);
  MetricBins none;
  counter.flush_into(none);
  EXPECT_EQ(estimate_rank_keys(none, kValid | kIncluded, 0.95, false, 1.0), KeyRange{});
  EXPECT_EQ(estimate_rank_keys(MetricBins{}, kValid, 0.5, true, 1.0), KeyRange{});
}

TEST(BinnedMetric, RefusesRowsWithoutBins) {
  RuleSetRows r;
  r.metric = {1.0};
  r.flags = {kValid};
  EXPECT_THROW(BinnedMetric{r}, std::logic_error);
}

}  // namespace
}  // namespace mountscreen::screen

namespace mountscreen::screen {
namespace {

// The selection by buckets against a full sort of the selected values: ties (rounded
// values), a wide spread with a dense cluster, infinities and one distinct value.
TEST(SelectMetric, EqualsTheSortedOrderStatistics) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    RuleSetRows r;
    // The cluster case needs more rows than the selection's final nth_element takes
    // (4096), so that its deeper radix levels run.
    const std::size_t n = 1 + static_cast<std::size_t>(u(rng) * (trial % 4 == 1 ? 30000 : 3000));
    for (std::size_t i = 0; i < n; ++i) {
      double v = 0.0;
      switch (trial % 4) {
        case 0:
          v = std::round(u(rng) * 20.0);
          break;  // ties
        case 1:
          v = u(rng) < 0.98 ? 1.0 + std::round(u(rng) * 1e4) * 1e-12 : u(rng) * 1e6;
          break;  // a cluster
        case 2:
          v = u(rng) < 0.01 ? -std::numeric_limits<double>::infinity() : u(rng);
          break;
        default:
          v = 7.0;
          break;  // one value
      }
      std::uint8_t f = u(rng) < 0.9 ? kValid : 0;
      if (f != 0 && u(rng) < 0.5) f |= kIncluded;
      r.metric.push_back(f != 0 ? v : std::nan(""));
      r.flags.push_back(f);
    }
    for (const std::uint8_t need : {kValid, static_cast<std::uint8_t>(kValid | kIncluded)}) {
      const std::vector<double> sorted = sorted_selected(r, need);
      for (std::size_t k = 0; k < sorted.size(); k += 1 + sorted.size() / 37) {
        const auto [v, next] = select_metric(r, need, k);
        ASSERT_EQ(v, sorted[k]) << "trial " << trial << " k " << k;
        ASSERT_EQ(next, k + 1 < sorted.size() ? sorted[k + 1] : sorted[k])
            << "trial " << trial << " k " << k;
      }
      if (!sorted.empty() && need == (kValid | kIncluded)) {
        ASSERT_EQ(included_percentile(r, 95.0), percentile(sorted, 95.0)) << "trial " << trial;
      }
    }
  }
}

}  // namespace
}  // namespace mountscreen::screen
