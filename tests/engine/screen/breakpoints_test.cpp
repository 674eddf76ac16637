// BreakpointSweep against one sorted array: the gaps, which are usable, the nearest
// usable count and the fewest misjudged rows, computed here by the full sort and a
// scan over every gap (tune's sweep as it was written before the breakpoints were
// binned), for breakpoints held by one process and split over 2 and 3 ranks (threads
// with their own reducers, tests/support/thread_ranks.hpp), ties and signed zeros
// included.
#include "engine/screen/breakpoints.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "tests/support/thread_ranks.hpp"

namespace mountscreen::screen {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Data {
  std::vector<double> b;
  std::vector<std::uint8_t> above;
};

// The reference: every breakpoint sorted in one array.
class Sorted {
 public:
  explicit Sorted(const Data& d) {
    for (std::size_t i = 0; i < d.b.size(); ++i) rows_.emplace_back(d.b[i], d.above[i]);
    std::sort(rows_.begin(), rows_.end());
  }
  [[nodiscard]] std::size_t size() const { return rows_.size(); }
  [[nodiscard]] double bp(std::size_t k) const {
    return k == 0 ? -kInf : k > rows_.size() ? kInf : rows_[k - 1].first;
  }
  [[nodiscard]] bool usable(std::size_t k, double slo, double shi) const {
    return std::max(bp(k), slo) < std::min(bp(k + 1), shi) ||
           (k == size() && bp(k) <= shi && slo <= shi);
  }
  [[nodiscard]] std::size_t nearest(std::size_t want, double slo, double shi) const {
    std::size_t best = want, distance = std::numeric_limits<std::size_t>::max();
    for (std::size_t k = 0; k <= size(); ++k) {
      if (!usable(k, slo, shi)) continue;
      const std::size_t d = k > want ? k - want : want - k;
      if (d < distance) {
        distance = d;
        best = k;
      }
    }
    return best;
  }
  [[nodiscard]] std::size_t fewest_misjudged(double slo, double shi) const {
    std::int64_t d = 0, best = 0;
    std::size_t best_k = 0;
    bool any = false;
    for (std::size_t k = 0; k <= size(); ++k) {
      if (k > 0) d += rows_[k - 1].second != 0 ? 1 : -1;
      if (usable(k, slo, shi) && (!any || d < best)) {
        any = true;
        best = d;
        best_k = k;
      }
    }
    return best_k;
  }

 private:
  std::vector<std::pair<double, std::uint8_t>> rows_;
};

// Breakpoints of one kind: many ties (small integers, +-0), spread over both signs,
// or on one side only (the bins then spread them finely); rows above the limit more
// often at larger breakpoints, so that the misjudged count has an inner minimum.
Data make(int kind, std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Data d;
  for (std::size_t i = 0; i < n; ++i) {
    double b = 0.0;
    if (kind == 0) b = std::round(u(rng) * 40.0 - 20.0);
    if (kind == 0 && b == 0.0) b = u(rng) < 0.5 ? -0.0 : 0.0;
    if (kind == 1) b = (u(rng) - 0.5) * 1000.0;
    if (kind == 2) b = 100.0 + 100.0 * u(rng) * u(rng);
    const double share = kind == 2 ? (b - 100.0) / 100.0 : (b + 500.0) / 1000.0;
    d.b.push_back(b);
    d.above.push_back(u(rng) < 0.2 + 0.6 * std::clamp(share, 0.0, 1.0) ? 1 : 0);
  }
  return d;
}

struct Answers {
  std::uint64_t size = 0;
  std::vector<std::pair<double, double>> gaps;
  std::vector<std::uint8_t> usable;
  std::vector<std::uint64_t> nearest, fewest;
  bool operator==(const Answers&) const = default;
};

const std::vector<std::pair<double, double>> kRanges = {
    {-kInf, kInf},  {-5.0, 7.5}, {3.0, 3.0},  {-1000.0, -900.0},
    {120.0, 150.0}, {0.0, 0.0},  {-0.5, 0.5}, {2.0, 2.5}};

// Every question, in the same order on every rank.
Answers ask(BreakpointSweep& sweep) {
  Answers a;
  a.size = sweep.size();
  for (std::uint64_t k = 0; k <= a.size; ++k) a.gaps.push_back(sweep.gap(k));
  for (const auto& [slo, shi] : kRanges) {
    for (std::uint64_t k = 0; k <= a.size; ++k) a.usable.push_back(sweep.usable(k, slo, shi));
    for (const std::uint64_t want : {std::uint64_t{1}, a.size / 3, a.size / 2, a.size}) {
      a.nearest.push_back(sweep.nearest_usable(want, slo, shi));
    }
    a.fewest.push_back(sweep.fewest_misjudged(slo, shi));
  }
  return a;
}

Answers expected(const Data& d) {
  const Sorted s(d);
  Answers a;
  a.size = s.size();
  for (std::size_t k = 0; k <= s.size(); ++k) a.gaps.emplace_back(s.bp(k), s.bp(k + 1));
  for (const auto& [slo, shi] : kRanges) {
    for (std::size_t k = 0; k <= s.size(); ++k) a.usable.push_back(s.usable(k, slo, shi));
    for (const std::size_t want : {std::size_t{1}, s.size() / 3, s.size() / 2, s.size()}) {
      a.nearest.push_back(s.nearest(want, slo, shi));
    }
    a.fewest.push_back(s.fewest_misjudged(slo, shi));
  }
  return a;
}

// The rows of rank r of `ranks`: contiguous shares, the middle rank's empty when
// `empty_middle`.
Data share(const Data& d, int ranks, int r, bool empty_middle) {
  std::vector<std::size_t> cut{0};
  for (int i = 1; i < ranks; ++i) cut.push_back(d.b.size() * static_cast<std::size_t>(i) / ranks);
  cut.push_back(d.b.size());
  if (empty_middle && ranks == 3) cut[2] = cut[1];
  Data out;
  const auto lo = static_cast<std::ptrdiff_t>(cut[static_cast<std::size_t>(r)]);
  const auto hi = static_cast<std::ptrdiff_t>(cut[static_cast<std::size_t>(r) + 1]);
  out.b.assign(d.b.begin() + lo, d.b.begin() + hi);
  out.above.assign(d.above.begin() + lo, d.above.begin() + hi);
  return out;
}

void expect_same(const Answers& got, const Answers& want, const std::string& what) {
  EXPECT_EQ(got.size, want.size) << what;
  EXPECT_EQ(got.gaps, want.gaps) << what;
  EXPECT_EQ(got.usable, want.usable) << what;
  EXPECT_EQ(got.nearest, want.nearest) << what;
  EXPECT_EQ(got.fewest, want.fewest) << what;
}

// Bins opened at once (the default), or binned again down to bins of at most 8 or 2
// breakpoints (finer levels, up to the bins of equal breakpoints).
const std::vector<std::uint64_t> kOpenRows = {BreakpointSweep::kOpenRows, 8, 2};

TEST(BreakpointSweep, OneProcessAnswersAsTheSortedArray) {
  for (int kind = 0; kind < 3; ++kind) {
    const Data d = make(kind, 400, 11 + static_cast<unsigned>(kind));
    for (const std::uint64_t open_rows : kOpenRows) {
      BreakpointSweep sweep(d.b, d.above, nullptr, nullptr, open_rows);
      expect_same(ask(sweep), expected(d),
                  "kind " + std::to_string(kind) + ", open_rows " + std::to_string(open_rows));
    }
  }
}

TEST(BreakpointSweep, RanksAnswerAsOneProcess) {
  for (int kind = 0; kind < 3; ++kind) {
    const Data d = make(kind, 300, 23 + static_cast<unsigned>(kind));
    const Answers want = expected(d);
    for (const int ranks : {1, 2, 3}) {
      for (const bool empty_middle : {false, true}) {
        for (const std::uint64_t open_rows : {BreakpointSweep::kOpenRows, std::uint64_t{8}}) {
          std::vector<Answers> got(static_cast<std::size_t>(ranks));
          fixtures::ThreadRanks(ranks).run([&](dist::Reducer& reducer) {
            const Data mine = share(d, ranks, reducer.rank(), empty_middle);
            BreakpointSweep sweep(mine.b, mine.above, nullptr, &reducer, open_rows);
            got[static_cast<std::size_t>(reducer.rank())] = ask(sweep);
          });
          for (int r = 0; r < ranks; ++r) {
            expect_same(got[static_cast<std::size_t>(r)], want,
                        "kind " + std::to_string(kind) + ", rank " + std::to_string(r) + " of " +
                            std::to_string(ranks) + (empty_middle ? ", middle rank empty" : "") +
                            ", open_rows " + std::to_string(open_rows));
          }
        }
      }
    }
  }
}

TEST(BreakpointSweep, NoBreakpoints) {
  fixtures::ThreadRanks(2).run([&](dist::Reducer& reducer) {
    BreakpointSweep sweep({}, {}, nullptr, &reducer);
    EXPECT_EQ(sweep.size(), 0U);
    EXPECT_EQ(sweep.gap(0), std::pair(-kInf, kInf));
    EXPECT_TRUE(sweep.usable(0, -kInf, kInf));
    EXPECT_TRUE(sweep.usable(0, 1.0, 1.0));
    EXPECT_EQ(sweep.nearest_usable(1, -kInf, kInf), 0U);
    EXPECT_EQ(sweep.fewest_misjudged(-kInf, kInf), 0U);
  });
}

TEST(BreakpointSweep, NanBreakpointsAreDropped) {
  const double nan = std::nan("");
  BreakpointSweep sweep({nan, 2.0, nan, 1.0}, {1, 0, 1, 1}, nullptr, nullptr);
  EXPECT_EQ(sweep.size(), 2U);
  EXPECT_EQ(sweep.gap(1), std::pair(1.0, 2.0));
  // Gap 1 ([1, 2)) includes the row above the limit (one more misjudged), gap 2 also
  // the one below (back to none): gap 0 and gap 2 tie, and the lower is taken.
  EXPECT_EQ(sweep.fewest_misjudged(-kInf, kInf), 0U);
}

TEST(BreakpointSweep, EqualBreakpoints) {
  // One value 50 times (one bin, however fine): the only gaps are 0 and 50.
  const Data d{std::vector<double>(50, 3.0), std::vector<std::uint8_t>(50, 0)};
  for (const std::uint64_t open_rows : kOpenRows) {
    BreakpointSweep sweep(d.b, d.above, nullptr, nullptr, open_rows);
    expect_same(ask(sweep), expected(d), "open_rows " + std::to_string(open_rows));
  }
}

TEST(BreakpointSweep, OpensOnlyTheBinsThatCanHoldTheFewestMisjudged) {
  // 20,000 breakpoints spread over many bins, split over two ranks: the answer needs
  // the rows of a few bins, not every row.
  const Data d = make(2, 20000, 5);
  const std::size_t want = Sorted(d).fewest_misjudged(-kInf, kInf);
  fixtures::ThreadRanks(2).run([&](dist::Reducer& reducer) {
    const Data mine = share(d, 2, reducer.rank(), false);
    BreakpointSweep sweep(mine.b, mine.above, nullptr, &reducer);
    const dist::Traffic before = reducer.traffic();
    EXPECT_EQ(sweep.fewest_misjudged(-kInf, kInf), want);
    const std::uint64_t received = reducer.traffic().bytes_received - before.bytes_received;
    EXPECT_LT(received, 20000U * 9 / 4) << "rank " << reducer.rank();
  });
}

}  // namespace
}  // namespace mountscreen::screen
