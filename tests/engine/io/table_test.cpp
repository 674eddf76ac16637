#include "engine/io/table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace mountscreen::io {
namespace {

TEST(Table, CanonicalTypeNamesFollowTheSummaryFormat) {
  EXPECT_EQ(canonical_type_name(make_descriptor("a", ValueType::float64, false)), "DOUBLE");
  EXPECT_EQ(canonical_type_name(make_descriptor("a", ValueType::float32, false)), "FLOAT");
  EXPECT_EQ(canonical_type_name(make_descriptor("a", ValueType::string, true)), "VARCHAR");
  ColumnDescriptor d = make_descriptor("a", ValueType::int32, false);
  d.converted = ConvertedType::int_16;
  EXPECT_EQ(canonical_type_name(d), "INT16");
  d.converted = ConvertedType::uint_8;
  EXPECT_EQ(canonical_type_name(d), "UINT8");
  d.converted = ConvertedType::uint_64;  // a 64-bit annotation on INT32 is not an integer type
  EXPECT_EQ(canonical_type_name(d), "INT32(UINT_64)");
  d.converted = ConvertedType::date;
  EXPECT_EQ(canonical_type_name(d), "INT32(DATE)");
  d.converted = ConvertedType::none;
  d.logical = {LogicalType::Kind::integer, 16, false};
  EXPECT_EQ(canonical_type_name(d), "UINT16");
  EXPECT_EQ(to_string(d.logical), "INTEGER(16,unsigned)");
  ColumnDescriptor b = make_descriptor("b", ValueType::string, false);
  b.converted = ConvertedType::none;
  b.logical = {};
  EXPECT_EQ(canonical_type_name(b), "BYTE_ARRAY");
}

TEST(Table, StringVectorStoresBytes) {
  StringVector v;
  v.push_back("");
  v.push_back("héllo");
  v.push_back(std::string_view("a\0b", 3));
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], "");
  EXPECT_EQ(v[1], "héllo");
  EXPECT_EQ(v[2].size(), 3u);
  EXPECT_EQ(v.byte_size(), 9u);
}

TEST(Table, AppendRowsMergesValidity) {
  Column a{make_descriptor("x", ValueType::float64, true), std::vector<double>{1, 2}, {}};
  Column b{make_descriptor("x", ValueType::float64, true),
           std::vector<double>{3, std::numeric_limits<double>::quiet_NaN()},
           {1, 0}};
  append_rows(a, b);
  EXPECT_EQ(a.size(), 4u);
  EXPECT_EQ(a.validity, (std::vector<std::uint8_t>{1, 1, 1, 0}));
  EXPECT_EQ(a.null_count(), 1u);
  EXPECT_FALSE(a.is_valid(3));
  Table t;
  t.columns.push_back(a);
  EXPECT_NE(t.find("x"), nullptr);
  EXPECT_EQ(t.find("y"), nullptr);
}

TEST(Table, SliceRowsCopiesARangeWithItsValidity) {
  Table t;
  t.num_rows = 4;
  t.columns.push_back({make_descriptor("x", ValueType::float64, true),
                       std::vector<double>{1, 2, 3, std::numeric_limits<double>::quiet_NaN()},
                       {1, 1, 1, 0}});
  StringVector s;
  for (const char* v : {"a", "bb", "", "d"}) s.push_back(v);
  t.columns.push_back({make_descriptor("s", ValueType::string, false), s, {}});
  const Table part = slice_rows(t, 1, 4);
  EXPECT_EQ(part.num_rows, 3u);
  EXPECT_EQ(part.columns[0].as<double>()[0], 2.0);
  EXPECT_EQ(part.columns[0].validity, (std::vector<std::uint8_t>{1, 1, 0}));
  EXPECT_EQ(part.columns[1].strings()[0], "bb");
  EXPECT_EQ(part.columns[1].strings()[2], "d");
  EXPECT_TRUE(part.columns[1].validity.empty());
  EXPECT_EQ(slice_rows(t, 2, 2).num_rows, 0u);
}

}  // namespace
}  // namespace mountscreen::io
