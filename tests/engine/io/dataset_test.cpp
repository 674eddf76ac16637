#include "engine/io/dataset.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/io/parquet/writer.hpp"
#include "tests/support/files.hpp"

namespace mountscreen::io {
namespace {

// Two row groups of x (DOUBLE) and k (INT64): group 0 holds x = 1..4, group 1 x = 10..13
// with a NaN, so only group 0's x range can be trusted.
std::string write_two_groups(const fixtures::TempDir& dir) {
  const std::string path = dir.file("two.parquet");
  std::vector<ColumnDescriptor> schema = {make_descriptor("x", ValueType::float64, false),
                                          make_descriptor("k", ValueType::int64, false)};
  parquet::WriterOptions wo;
  wo.row_group_rows = 4;
  parquet::ParquetWriter w(path, schema, wo);
  for (int g = 0; g < 2; ++g) {
    Table t;
    t.num_rows = 4;
    for (const auto& d : schema) {
      Column c;
      c.descriptor = d;
      c.values = make_values(d.value_type);
      t.columns.push_back(std::move(c));
    }
    for (int i = 0; i < 4; ++i) {
      const double x = g == 0 ? 1.0 + i : (i == 2 ? std::nan("") : 10.0 + i);
      t.columns[0].as<double>().push_back(x);
      t.columns[1].as<std::int64_t>().push_back(100 * g + i);
    }
    w.write(t);
  }
  w.close();
  return path;
}

TEST(Dataset, ParquetChunkRangesComeOnlyFromTrustworthyStatistics) {
  const fixtures::TempDir dir("dataset");
  const Dataset d = Dataset::open(write_two_groups(dir));
  ASSERT_EQ(d.num_batches(), 2u);
  EXPECT_EQ(d.num_rows(), 8);
  const auto r0 = d.column_ranges(0, {"x", "k", "nosuch"});
  ASSERT_TRUE(r0[0].has_value());
  EXPECT_EQ(r0[0]->lo, 1.0);
  EXPECT_EQ(r0[0]->hi, 4.0);
  ASSERT_TRUE(r0[1].has_value());
  EXPECT_EQ(r0[1]->lo, 0.0);
  EXPECT_EQ(r0[1]->hi, 3.0);
  EXPECT_FALSE(r0[2].has_value());
  const auto r1 = d.column_ranges(1, {"x", "k"});
  EXPECT_FALSE(r1[0].has_value()) << "a chunk holding NaN has no range";
  ASSERT_TRUE(r1[1].has_value());
  EXPECT_EQ(r1[1]->lo, 100.0);
  EXPECT_EQ(r1[1]->hi, 103.0);
  // The hint over every group ignores the NaN.
  const auto bounds = d.value_bounds("k");
  ASSERT_TRUE(bounds.has_value());
  EXPECT_EQ(bounds->first, 0.0);
  EXPECT_EQ(bounds->second, 103.0);
}

TEST(Dataset, ReadGivesTheNamedColumnsAsDoubles) {
  const fixtures::TempDir dir("dataset");
  const Dataset d = Dataset::open(write_two_groups(dir));
  const DoubleBatch b = d.read(1, {"k", "x"});
  ASSERT_EQ(b.rows, 4u);
  ASSERT_EQ(b.values.size(), 2u);
  EXPECT_EQ(b.values[0][3], 103.0);
  EXPECT_EQ(b.values[1][0], 10.0);
  EXPECT_TRUE(std::isnan(b.values[1][2]));
}

TEST(Dataset, OtherWritersFloatStatisticsAreNotTrusted) {
  // DuckDB's file: every column holds NULLs, and its float statistics make no NaN promise.
  const Dataset d =
      Dataset::open(std::string(MOUNTSCREEN_TEST_DATA_DIR) + "/parquet/flat_rowgroups.parquet");
  for (std::size_t b = 0; b < d.num_batches(); ++b) {
    for (const auto& r : d.column_ranges(b, {"c_double", "c_float", "c_int32"}))
      EXPECT_FALSE(r.has_value());
  }
}

TEST(Dataset, CsvColumnsSayWhichAreNumeric) {
  const fixtures::TempDir dir("dataset");
  const std::string path =
      fixtures::write_text(dir.path().string(), "t.csv", "id,name,VDV\n1,a,0.5\n2,b,\n");
  const Dataset d = Dataset::open(path);
  const std::vector<ColumnInfo> cols = d.columns();
  ASSERT_EQ(cols.size(), 3u);
  EXPECT_TRUE(cols[0].numeric);
  EXPECT_FALSE(cols[1].numeric);
  EXPECT_TRUE(cols[2].numeric);
  EXPECT_TRUE(d.has_column("VDV"));
  EXPECT_FALSE(d.has_column("vdv"));
  EXPECT_EQ(d.num_batches(), 1u);
  const DoubleBatch b = d.read(0, {"VDV"});
  EXPECT_EQ(b.values[0][0], 0.5);
  EXPECT_TRUE(std::isnan(b.values[0][1]));  // an empty cell is NULL
  EXPECT_FALSE(d.column_ranges(0, {"VDV"})[0].has_value()) << "CSV has no statistics";
}

TEST(Dataset, BorrowedColumnsAreReadInPlaceInBatches) {
  // 7 rows in batches of 3: [0, 3), [3, 6), [6, 7); the views point into the caller's
  // arrays (no copy), and a column without values is known but not numeric.
  const std::vector<double> x = {0, 1, 2, 3, 4, 5, 6};
  const std::vector<std::uint8_t> valid = {1, 1, 0, 1, 1, 1, 1};
  const Dataset d = Dataset::from_columns(
      "<arrays>", {{"x", x.data(), valid.data()}, {"name", nullptr, nullptr}}, x.size(), 3);
  EXPECT_EQ(d.path(), "<arrays>");
  EXPECT_EQ(d.num_rows(), 7);
  ASSERT_EQ(d.num_batches(), 3u);
  EXPECT_EQ(d.batch_rows(0), 3u);
  EXPECT_EQ(d.batch_rows(2), 1u);
  const std::vector<ColumnInfo> cols = d.columns();
  ASSERT_EQ(cols.size(), 2u);
  EXPECT_TRUE(cols[0].numeric);
  EXPECT_FALSE(cols[1].numeric);
  const std::vector<std::size_t> idx = d.resolve({"name", "x"});
  BatchView view;
  d.reserve_readers(1);
  d.begin_view(1, 2, view);
  d.read_column(1, idx[1], 1, view, 0);
  EXPECT_EQ(view.rows, 3u);
  EXPECT_EQ(view.values[1], x.data() + 3);
  EXPECT_EQ(view.validity[1], valid.data() + 3);
  d.read_column(1, idx[0], 0, view, 0);
  EXPECT_TRUE(std::isnan(view.values[0][0]));
  const DoubleBatch b = d.read(0, {"x"});
  EXPECT_EQ(b.values[0], (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(b.validity[0], (std::vector<std::uint8_t>{1, 1, 0}));
  EXPECT_FALSE(d.column_ranges(0, {"x"})[0].has_value()) << "memory has no statistics";
  EXPECT_FALSE(d.value_bounds("x").has_value());
}

TEST(Dataset, NoBorrowedRowsIsOneEmptyBatch) {
  const Dataset d = Dataset::from_columns("<arrays>", {{"x", nullptr, nullptr}}, 0);
  EXPECT_EQ(d.num_batches(), 1u);
  EXPECT_EQ(d.batch_rows(0), 0u);
}

}  // namespace
}  // namespace mountscreen::io
