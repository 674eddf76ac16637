#include "engine/io/csv/csv_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/engine/io/io_test_support.hpp"

namespace mountscreen::io::csv {
namespace {

TEST(Csv, TypesNullsAndQuotes) {
  const std::string text =
      "id,VDV,label,ok,note\n"
      "1,0.5,front,true,\"a, b\"\n"
      "2,,\"re\"\"ar\",false,\"two\nlines\"\n"
      "3,NaN,,TRUE,plain\n"
      "-4,1e3,left,false,\n";
  const Table t = parse_csv(text, "t.csv");
  ASSERT_EQ(t.num_rows, 4u);
  ASSERT_EQ(t.columns.size(), 5u);
  const Column& id = t.columns[0];
  EXPECT_EQ(id.descriptor.value_type, ValueType::int64);
  EXPECT_FALSE(id.descriptor.nullable);
  EXPECT_EQ(id.as<std::int64_t>(), (std::vector<std::int64_t>{1, 2, 3, -4}));
  const Column& vdv = t.columns[1];
  EXPECT_EQ(vdv.descriptor.value_type, ValueType::float64);
  EXPECT_TRUE(vdv.descriptor.nullable);
  EXPECT_EQ(vdv.as<double>()[0], 0.5);
  EXPECT_TRUE(std::isnan(vdv.as<double>()[1]));
  EXPECT_FALSE(vdv.is_valid(1));  // empty -> NULL
  EXPECT_FALSE(vdv.is_valid(2));  // NaN -> NULL
  EXPECT_EQ(vdv.as<double>()[3], 1000.0);
  const Column& label = t.columns[2];
  EXPECT_EQ(label.descriptor.value_type, ValueType::string);
  EXPECT_EQ(label.strings()[1], "re\"ar");
  EXPECT_FALSE(label.is_valid(2));
  const Column& ok = t.columns[3];
  EXPECT_EQ(ok.descriptor.value_type, ValueType::boolean);
  EXPECT_EQ(ok.as<std::uint8_t>(), (std::vector<std::uint8_t>{1, 0, 1, 0}));
  const Column& note = t.columns[4];
  EXPECT_EQ(note.strings()[0], "a, b");
  EXPECT_EQ(note.strings()[1], "two\nlines");
}

TEST(Csv, SemicolonsCrlfBomAndDecimalComma) {
  const std::string text = "\xEF\xBB\xBFx;y\r\n1,5;2\r\n-0,25;3\r\n";
  const Table t = parse_csv(text, "t.csv");
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.columns[0].descriptor.name, "x");
  EXPECT_EQ(t.columns[0].as<double>(), (std::vector<double>{1.5, -0.25}));
  EXPECT_EQ(t.columns[1].as<std::int64_t>(), (std::vector<std::int64_t>{2, 3}));
}

TEST(Csv, HeaderOnlyAndInfinities) {
  const Table empty = parse_csv("a,b\n", "t.csv");
  EXPECT_EQ(empty.num_rows, 0u);
  EXPECT_EQ(empty.columns.size(), 2u);
  const Table inf = parse_csv("a\ninf\n-Infinity\n1\n", "t.csv");
  EXPECT_EQ(inf.columns[0].descriptor.value_type, ValueType::float64);
  EXPECT_EQ(inf.columns[0].as<double>()[1], -INFINITY);
  // Integers beyond int64 become doubles rather than wrapping.
  const Table big = parse_csv("a\n99999999999999999999\n", "t.csv");
  EXPECT_EQ(big.columns[0].descriptor.value_type, ValueType::float64);
}

TEST(Csv, ErrorsCarryLineAndColumn) {
  Diagnostic d = test::expect_input_error([] { (void)parse_csv("a,b\n1,2\n3\n", "t.csv"); });
  EXPECT_EQ(d.code, "csv-field-count");
  EXPECT_EQ(d.span.file, "t.csv");
  EXPECT_EQ(d.span.line, 3u);
  d = test::expect_input_error([] { (void)parse_csv("a,b\n1,\"open\n", "t.csv"); });
  EXPECT_EQ(d.code, "csv-unterminated-quote");
  EXPECT_EQ(d.span.line, 2u);
  EXPECT_EQ(d.span.column, 3u);
  d = test::expect_input_error([] { (void)parse_csv("a,\"x\"y\n", "t.csv"); });
  EXPECT_EQ(d.code, "csv-text-after-quote");
  EXPECT_EQ(test::expect_input_error([] { (void)parse_csv("a,a\n1,2\n", "t.csv"); }).code,
            "csv-duplicate-column");
  EXPECT_EQ(test::expect_input_error([] { (void)parse_csv("a,,b\n", "t.csv"); }).code,
            "csv-empty-header");
  EXPECT_EQ(test::expect_input_error([] { (void)parse_csv("", "t.csv"); }).code, "csv-empty");
  EXPECT_EQ(test::expect_input_error([] { (void)read_csv("/no/such/file.csv"); }).code,
            "csv-open-failed");
  EXPECT_TRUE(looks_like_csv("x/Data.CSV"));
  EXPECT_FALSE(looks_like_csv("x.parquet"));
}

TEST(Csv, SpreadsheetErrorCellsAreNullWithOneWarningPerColumn) {
  const std::string text =
      "id,VDV,EA_CG_z,label\n"
      "1,0.5,12,a\n"
      "2,#DIV/0!,#N/A,#N/A\n"
      "3,#VALUE!,7,c\n"
      "4,#NUM!,8,d\n";
  Diagnostics warnings;
  CsvOptions options;
  options.warnings = &warnings;
  const Table t = parse_csv(text, "t.csv", options);
  const Column& vdv = t.columns[1];
  EXPECT_EQ(vdv.descriptor.value_type, ValueType::float64);
  EXPECT_TRUE(vdv.descriptor.nullable);
  EXPECT_TRUE(vdv.is_valid(0));
  for (std::size_t r = 1; r < 4; ++r) EXPECT_FALSE(vdv.is_valid(r)) << r;
  const Column& ea = t.columns[2];
  EXPECT_EQ(ea.descriptor.value_type, ValueType::int64);
  EXPECT_FALSE(ea.is_valid(1));
  EXPECT_EQ(ea.as<std::int64_t>()[2], 7);
  // In a text column the cell is text like any other.
  EXPECT_EQ(t.columns[3].descriptor.value_type, ValueType::string);
  EXPECT_EQ(t.columns[3].strings()[1], "#N/A");

  ASSERT_EQ(warnings.size(), 2u) << render_text(warnings);
  const Diagnostic& w = warnings.items()[0];
  EXPECT_EQ(w.code, "csv-error-cell");
  EXPECT_EQ(w.severity, Severity::warning);
  EXPECT_EQ(w.span.line, 3u);    // the first error cell of VDV: row 3 (header = row 1)
  EXPECT_EQ(w.span.column, 3u);  // its first character
  EXPECT_NE(w.message.find("'VDV' has 3 spreadsheet error cells (#DIV/0! at row 3, column 2"),
            std::string::npos)
      << w.message;
  EXPECT_NE(warnings.items()[1].message.find("'EA_CG_z' has 1 spreadsheet error cell (#N/A at row 3, column 3"),
            std::string::npos)
      << warnings.items()[1].message;
}

TEST(Csv, NonNumericCellInANumericColumnNamesItsRowAndColumn) {
  const Diagnostic d = test::expect_input_error(
      [] { (void)parse_csv("VDV,EA_CG_z\n1,2\n2,3\n3,1O\n4,5\n", "t.csv"); });
  EXPECT_EQ(d.code, "csv-not-a-number");
  EXPECT_EQ(d.span.line, 4u);
  EXPECT_EQ(d.span.column, 3u);
  EXPECT_NE(d.message.find("'1O' at row 4, column 2 ('EA_CG_z') is not a number"), std::string::npos)
      << d.message;
  // A column that is mostly text stays text.
  const Table t = parse_csv("name\nengine\n1\nrear\n", "t.csv");
  EXPECT_EQ(t.columns[0].descriptor.value_type, ValueType::string);
}

TEST(Csv, HeadersWithUnitsNameTheirColumn) {
  const Table t = parse_csv("EA_CG_z [mm], VDV (N*s^0.25) ,\"f_TX [Hz]\",Gamma_RY_TX_RY\n1,2,3,4\n", "t.csv");
  ASSERT_EQ(t.columns.size(), 4u);
  EXPECT_EQ(t.columns[0].descriptor.name, "EA_CG_z");
  EXPECT_EQ(t.columns[1].descriptor.name, "VDV");
  EXPECT_EQ(t.columns[2].descriptor.name, "f_TX");
  EXPECT_EQ(t.columns[3].descriptor.name, "Gamma_RY_TX_RY");
  // The name without its unit must still be unique.
  EXPECT_EQ(test::expect_input_error([] { (void)parse_csv("a [mm],a (m)\n1,2\n", "t.csv"); }).code,
            "csv-duplicate-column");
}

}  // namespace
}  // namespace mountscreen::io::csv
