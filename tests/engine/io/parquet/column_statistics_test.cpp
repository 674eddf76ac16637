// Column statistics: per batch, merged, and what reaches the footer (NaN, zero
// signs, long strings). Expected extremes come from std::minmax_element over the
// values, not from the code under test.
#include "engine/io/parquet/column_statistics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace mountscreen::io::parquet {
namespace {

template <class T>
T decode(const std::optional<std::string>& bytes) {
  T v{};
  EXPECT_TRUE(bytes.has_value());
  if (bytes && bytes->size() == sizeof(T)) std::memcpy(&v, bytes->data(), sizeof(T));
  return v;
}

Column doubles(std::vector<double> v, std::vector<std::uint8_t> validity = {}) {
  return Column{make_descriptor("x", ValueType::float64, !validity.empty()), std::move(v),
                std::move(validity)};
}

TEST(ColumnStatistics, NanFreeDoublesGetTheirTrueExtremes) {
  std::mt19937_64 rng(3);
  std::vector<double> v(1000);
  for (double& x : v) x = std::ldexp(static_cast<double>(rng() % 100000) - 5e4, -7);
  v[17] = std::numeric_limits<double>::infinity();
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const Statistics s = ColumnStatistics::of(doubles(v), v.size()).footer();
  EXPECT_EQ(decode<double>(s.min_value), *lo);
  EXPECT_EQ(decode<double>(s.max_value), *hi);
  EXPECT_EQ(s.null_count, 0);
}

TEST(ColumnStatistics, AnyNanLeavesOutMinAndMax) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const bool with_nulls : {false, true}) {
    const std::vector<std::uint8_t> validity =
        with_nulls ? std::vector<std::uint8_t>{1, 0, 1, 1} : std::vector<std::uint8_t>{};
    const Statistics s = ColumnStatistics::of(doubles({1.0, 2.0, nan, -3.0}, validity), 4).footer();
    EXPECT_FALSE(s.min_value.has_value());
    EXPECT_FALSE(s.max_value.has_value());
    EXPECT_EQ(s.null_count, with_nulls ? 1 : 0);
  }
  // A NaN in a NULL row is no value: min/max stay.
  const Statistics n = ColumnStatistics::of(doubles({1.0, nan}, {1, 0}), 2).footer();
  EXPECT_EQ(decode<double>(n.min_value), 1.0);
  EXPECT_EQ(n.null_count, 1);
  Column f{make_descriptor("f", ValueType::float32, false), std::vector<float>{1.0f, NAN}, {}};
  EXPECT_FALSE(ColumnStatistics::of(f, 2).footer().min_value.has_value());
}

TEST(ColumnStatistics, MergingBatchesEqualsTheWhole) {
  std::mt19937_64 rng(8);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int round = 0; round < 20; ++round) {
    std::vector<double> v(200);
    std::vector<std::uint8_t> valid(200, 1);
    for (std::size_t i = 0; i < v.size(); ++i) {
      v[i] = static_cast<double>(static_cast<int>(rng() % 2001) - 1000);
      if (rng() % 10 == 0) valid[i] = 0;
      if (round % 3 == 0 && rng() % 150 == 0) v[i] = nan;
      if (!valid[i]) v[i] = nan;
    }
    const Column whole = doubles(v, valid);
    ColumnStatistics merged;
    for (std::size_t a = 0; a < v.size();) {
      const std::size_t b = std::min(v.size(), a + 1 + rng() % 60);
      const Column part = doubles({v.begin() + static_cast<std::ptrdiff_t>(a), v.begin() + static_cast<std::ptrdiff_t>(b)},
                                  {valid.begin() + static_cast<std::ptrdiff_t>(a), valid.begin() + static_cast<std::ptrdiff_t>(b)});
      merged.merge(ColumnStatistics::of(part, b - a));
      a = b;
    }
    const Statistics got = merged.footer();
    const Statistics want = ColumnStatistics::of(whole, v.size()).footer();
    EXPECT_EQ(got.min_value, want.min_value);
    EXPECT_EQ(got.max_value, want.max_value);
    EXPECT_EQ(got.null_count, want.null_count);
  }
}

TEST(ColumnStatistics, ZeroSignsAndEmptyColumns) {
  const Statistics z = ColumnStatistics::of(doubles({0.0, -0.0}), 2).footer();
  EXPECT_TRUE(std::signbit(decode<double>(z.min_value)));
  EXPECT_FALSE(std::signbit(decode<double>(z.max_value)));
  const Statistics none =
      ColumnStatistics::of(doubles({std::numeric_limits<double>::quiet_NaN()}, {0}), 1).footer();
  EXPECT_FALSE(none.min_value.has_value());
  EXPECT_EQ(none.null_count, 1);
  EXPECT_FALSE(ColumnStatistics::of(doubles({}), 0).footer().min_value.has_value());
}

TEST(ColumnStatistics, StringsAndIntegers) {
  StringVector s;
  for (const char* v : {"ok", "K_not_pd", "ok", "zz"}) s.push_back(v);
  const Column sc{make_descriptor("s", ValueType::string, false), s, {}};
  const Statistics st = ColumnStatistics::of(sc, 4).footer();
  EXPECT_EQ(st.min_value, "K_not_pd");
  EXPECT_EQ(st.max_value, "zz");
  StringVector longer;
  longer.push_back(std::string(kMaxStatisticsBytes + 1, 'a'));
  EXPECT_FALSE(ColumnStatistics::of(Column{sc.descriptor, longer, {}}, 1).footer().min_value);
  const Column ic{make_descriptor("i", ValueType::int64, false),
                  std::vector<std::int64_t>{5, -9, std::numeric_limits<std::int64_t>::max()}, {}};
  const Statistics is = ColumnStatistics::of(ic, 3).footer();
  EXPECT_EQ(decode<std::int64_t>(is.min_value), -9);
  EXPECT_EQ(decode<std::int64_t>(is.max_value), std::numeric_limits<std::int64_t>::max());
}

}  // namespace
}  // namespace mountscreen::io::parquet
