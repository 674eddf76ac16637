#include "engine/io/summary.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

namespace mountscreen::io {
namespace {

TEST(Summary, JsonNumbersAndStrings) {
  EXPECT_EQ(json_double(0.1), "0.1");
  EXPECT_EQ(json_double(16777216.0), "16777216");
  EXPECT_EQ(json_double(-0.0), "-0.0");
  EXPECT_EQ(json_double(std::numeric_limits<double>::quiet_NaN()), "\"NaN\"");
  EXPECT_EQ(json_double(-std::numeric_limits<double>::infinity()), "\"-Infinity\"");
  // Shortest round trip: parsing the text gives the same double back.
  for (const double v : {1.0 / 3, 5e-324, 1.7976931348623157e308, 2.0000000000000004}) {
    EXPECT_EQ(nlohmann::json::parse(json_double(v)).get<double>(), v);
  }
  EXPECT_EQ(json_quote("a\"b\\\n\x01"), "\"a\\\"b\\\\\\n\\u0001\"");
  EXPECT_EQ(nlohmann::json::parse(json_quote("😀 tab\t")).get<std::string>(), "😀 tab\t");
}

Table small_table() {
  Table t;
  t.num_rows = 4;
  t.columns.push_back({make_descriptor("d", ValueType::float64, true),
                       std::vector<double>{1.5, std::numeric_limits<double>::quiet_NaN(),
                                           std::numeric_limits<double>::infinity(),
                                           std::numeric_limits<double>::quiet_NaN()},
                       {1, 1, 1, 0}});
  t.columns.push_back({make_descriptor("i", ValueType::int64, false),
                       std::vector<std::int64_t>{std::numeric_limits<std::int64_t>::max(),
                                                 std::numeric_limits<std::int64_t>::max(), -1, 0},
                       {}});
  Column s{make_descriptor("s", ValueType::string, false), StringVector{}, {}};
  for (const char* x : {"b", "a", "é", "ab"}) s.strings().push_back(x);
  t.columns.push_back(std::move(s));
  t.columns.push_back(
      {make_descriptor("b", ValueType::boolean, false), std::vector<std::uint8_t>{0, 0, 1, 0}, {}});
  return t;
}

TEST(Summary, ComputesTheFormatsStatistics) {
  const auto j = nlohmann::json::parse(to_json(summarize(small_table())));
  EXPECT_EQ(j["summary_format"], 1);
  EXPECT_EQ(j["num_rows"], 4);
  EXPECT_EQ(j["row_group_rows"], nlohmann::json::array({4}));
  const auto& d = j["columns"][0];
  EXPECT_EQ(d["count"], 3);
  EXPECT_EQ(d["null_count"], 1);
  EXPECT_EQ(d["nan_count"], 1);
  EXPECT_EQ(d["min"], 1.5);
  EXPECT_EQ(d["max"], "Infinity");
  EXPECT_EQ(d["sum"], 1.5);  // finite values only
  EXPECT_EQ(d["first_values"], nlohmann::json::parse(R"([1.5, "NaN", "Infinity"])"));
  const auto& i = j["columns"][1];
  // 2 * (2^63 - 1) - 1 needs more than 64 bits: exact decimal string.
  EXPECT_EQ(i["sum"], "18446744073709551613");
  EXPECT_EQ(i["min"], "-1");
  const auto& s = j["columns"][2];
  EXPECT_EQ(s["min"], "a");
  EXPECT_EQ(s["max"], "é");  // byte order: 0xC3 > 'b'
  EXPECT_EQ(s["bytes"], "6");
  const auto& b = j["columns"][3];
  EXPECT_EQ(b["true_count"], 1);
  EXPECT_EQ(b["min"], false);
  EXPECT_EQ(b["max"], true);
  EXPECT_EQ(j["schema"][0]["nullable"], true);
  EXPECT_EQ(j["schema"][2]["type"], "VARCHAR");
  EXPECT_EQ(j["schema"][2]["converted_type"], "UTF8");
}

TEST(Summary, TextViewNamesEveryColumn) {
  const std::string text = to_text(summarize(small_table()));
  for (const char* name : {"d ", "i ", "s ", "b "}) EXPECT_NE(text.find(name), std::string::npos);
  EXPECT_NE(text.find("rows:        4"), std::string::npos);
}

TEST(Summary, ColumnNotReadHasNoCounts) {
  // A column the reader could not decode: listed with its layout, no counts at all
  // (not zeros, which would read as data); a chunk's metadata pairs under it.
  DatasetSummary s;
  s.num_rows = 3;
  s.row_group_rows = {3};
  ColumnSummary c;
  c.descriptor = make_descriptor("g.x", ValueType::int32, true);
  c.descriptor.value_type = ValueType::unsupported;
  c.descriptor.unsupported_reason = "nested";
  c.type = "INT32";
  c.read = false;
  c.codecs = {"ZSTD"};
  c.encodings = {"PLAIN"};
  c.key_value_metadata = {{"unit", "mm"}, {"bare", std::nullopt}};
  s.columns.push_back(c);
  const std::string text = to_text(s);
  EXPECT_NE(text.find("(not readable: nested)"), std::string::npos) << text;
  EXPECT_EQ(text.find("count"), std::string::npos) << text;
  EXPECT_NE(text.find("metadata: unit = mm\n"), std::string::npos) << text;
  EXPECT_NE(text.find("metadata: bare = (null)\n"), std::string::npos) << text;
  const auto j = nlohmann::json::parse(to_json(s));
  EXPECT_TRUE(j["columns"][0]["count"].is_null());
  EXPECT_TRUE(j["columns"][0]["null_count"].is_null());
}

}  // namespace
}  // namespace mountscreen::io
