#include "engine/io/csv/csv_writer.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>

#include "engine/io/csv/csv_reader.hpp"
#include "tests/engine/io/io_test_support.hpp"

namespace mountscreen::io::csv {
namespace {

Column column(std::string name, ValueType type, bool nullable) {
  Column c;
  c.descriptor = make_descriptor(std::move(name), type, nullable);
  c.values = make_values(type);
  return c;
}

// One column of each type, with NULLs, awkward strings and special doubles.
Table mixed() {
  Table t;
  t.num_rows = 4;
  Column id = column("id", ValueType::int64, false);
  id.as<std::int64_t>() = {1, -2, 9007199254740993, 0};
  Column vdv = column("VDV [N*s^(1/4)]", ValueType::float64, true);
  vdv.as<double>() = {0.1, std::nan(""), -0.0, 1e-300};
  vdv.validity = {1, 0, 1, 1};
  Column ok = column("ok", ValueType::boolean, false);
  ok.as<std::uint8_t>() = {1, 0, 1, 0};
  Column note = column("note", ValueType::string, true);
  for (const char* s : {"a, b", "say \"hi\"", "", "two\nlines"}) note.strings().push_back(s);
  note.validity = {1, 1, 0, 1};
  Column f = column("f", ValueType::float32, false);
  f.as<float>() = {0.1f, std::numeric_limits<float>::infinity(), -1.5f, 3e38f};
  t.columns = {std::move(id), std::move(vdv), std::move(ok), std::move(note), std::move(f)};
  return t;
}

TEST(CsvWriter, Rfc4180TextWrittenOutByHand) {
  // Quotes only where RFC 4180 needs them (',', '"', line breaks), '"' doubled,
  // CRLF line ends, NULL as the empty field, the shortest round-trip numbers.
  EXPECT_EQ(to_csv(mixed()),
            "id,VDV [N*s^(1/4)],ok,note,f\r\n"
            "1,0.1,true,\"a, b\",0.1\r\n"
            "-2,,false,\"say \"\"hi\"\"\",inf\r\n"
            "9007199254740993,-0,true,,-1.5\r\n"
            "0,1e-300,false,\"two\nlines\",3e+38\r\n");
}

TEST(CsvWriter, EmptyStringIsNotNull) {
  Table t;
  t.num_rows = 2;
  Column s = column("s", ValueType::string, true);
  s.strings().push_back("");
  s.strings().push_back("");
  s.validity = {1, 0};
  Column blank = column(" x", ValueType::string, false);
  blank.strings().push_back(" padded ");
  blank.strings().push_back("-");
  t.columns = {std::move(s), std::move(blank)};
  EXPECT_EQ(to_csv(t), "s,\" x\"\r\n\"\",\" padded \"\r\n,-\r\n");
}

TEST(CsvWriter, DoublesReadBackBitForBit) {
  // strtod is the independent reader: every written number parses to the same bits.
  std::mt19937_64 rng(7);
  Table t;
  t.num_rows = 20000;
  Column x = column("x", ValueType::float64, false);
  for (std::size_t i = 0; i < t.num_rows; ++i) {
    double v;
    do {
      v = std::bit_cast<double>(rng());
    } while (!std::isfinite(v));
    x.as<double>().push_back(v);
  }
  x.as<double>()[0] = std::numeric_limits<double>::denorm_min();
  x.as<double>()[1] = std::numeric_limits<double>::max();
  x.as<double>()[2] = 0.1 + 0.2;
  t.columns.push_back(std::move(x));
  const std::string text = to_csv(t);
  std::size_t pos = text.find("\r\n") + 2;
  for (std::size_t i = 0; i < t.num_rows; ++i) {
    const std::size_t end = text.find("\r\n", pos);
    const std::string field = text.substr(pos, end - pos);
    const double back = std::strtod(field.c_str(), nullptr);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(t.columns[0].as<double>()[i]))
        << field;
    ASSERT_LE(field.size(), 24u) << field;  // shortest form, not 17 digits padded
    pos = end + 2;
  }
}

TEST(CsvWriter, StreamsBatchesIntoOneFileThatTheReaderReadsBack) {
  fixtures::TempDir dir("io");
  const std::string path = dir.file("out.csv");
  const Table t = mixed();
  {
    CsvWriter w(path, t.schema());
    w.write(t);
    w.write(slice_rows(t, 1, 3));
    EXPECT_FALSE(std::filesystem::exists(path));  // only the temporary until close()
    w.close();
    EXPECT_EQ(w.rows_written(), 6u);
  }
  const Table back = read_csv(path);
  ASSERT_EQ(back.num_rows, 6u);
  EXPECT_EQ(back.columns[0].as<std::int64_t>(),
            (std::vector<std::int64_t>{1, -2, 9007199254740993, 0, -2, 9007199254740993}));
  EXPECT_EQ(back.columns[1].as<double>()[0], 0.1);
  EXPECT_FALSE(back.columns[1].is_valid(1));
  EXPECT_TRUE(std::signbit(back.columns[1].as<double>()[2]));
  EXPECT_EQ(back.columns[1].as<double>()[3], 1e-300);
  EXPECT_EQ(back.columns[3].strings()[1], "say \"hi\"");
  EXPECT_EQ(back.columns[3].strings()[3], "two\nlines");
  EXPECT_EQ(back.columns[4].as<double>()[1], std::numeric_limits<double>::infinity());
  // The directory holds the file and nothing else.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);
}

TEST(CsvWriter, AbandonedWriterLeavesNothing) {
  fixtures::TempDir dir("io");
  const std::string path = dir.file("out.csv");
  {
    CsvWriter w(path, mixed().schema());
    w.write(mixed());
  }  // destroyed without close(), as when an exception unwinds
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  EXPECT_THROW(CsvWriter(dir.file("no/such/dir.csv"), mixed().schema()), std::runtime_error);
}

TEST(CsvWriter, CsvPaths) {
  EXPECT_TRUE(is_csv_path("a.csv"));
  EXPECT_TRUE(is_csv_path("dir.x/A.CSV"));
  EXPECT_FALSE(is_csv_path("a.csv.parquet"));
  EXPECT_FALSE(is_csv_path("csv"));
  EXPECT_FALSE(is_csv_path("a.txt"));
}

}  // namespace
}  // namespace mountscreen::io::csv
