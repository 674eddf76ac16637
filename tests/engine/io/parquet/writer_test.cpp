// Writer → reader round trips on random tables (every type, NULLs, special values,
// each codec, several row groups and page sizes), plus atomic output.
#include "engine/io/parquet/writer.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <thread>

#include "engine/io/parquet/reader.hpp"
#include "tests/engine/io/io_test_support.hpp"

namespace mountscreen::io::parquet {
namespace {

Table random_table(std::size_t rows, std::uint32_t seed, bool nulls) {
  std::mt19937_64 rng(seed);
  const auto maybe_null = [&](Column& c, std::size_t i) {
    if (nulls && rng() % 7 == 0) {
      if (c.validity.empty()) c.validity.assign(rows, 1);
      c.validity[i] = 0;
      return true;
    }
    return false;
  };
  static const double specials[] = {std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity(),
                                    -0.0,
                                    std::numeric_limits<double>::denorm_min(),
                                    std::numeric_limits<double>::max(),
                                    9007199254740993.0};
  Table t;
  t.num_rows = rows;
  Column d{
      make_descriptor("Gamma_5_1_5", ValueType::float64, nulls), std::vector<double>(rows), {}};
  Column f{make_descriptor("f", ValueType::float32, nulls), std::vector<float>(rows), {}};
  Column i32{make_descriptor("i32", ValueType::int32, nulls), std::vector<std::int32_t>(rows), {}};
  Column i64{make_descriptor("i64", ValueType::int64, nulls), std::vector<std::int64_t>(rows), {}};
  Column b{make_descriptor("b", ValueType::boolean, nulls), std::vector<std::uint8_t>(rows), {}};
  Column s{make_descriptor("label", ValueType::string, nulls), StringVector{}, {}};
  Column u{make_descriptor("unique text", ValueType::string, nulls), StringVector{}, {}};
  for (std::size_t r = 0; r < rows; ++r) {
    d.as<double>()[r] = maybe_null(d, r)  ? std::numeric_limits<double>::quiet_NaN()
                        : rng() % 10 == 0 ? specials[rng() % 7]
                                          : std::ldexp(static_cast<double>(rng() % 1000000) - 5e5,
                                                       static_cast<int>(rng() % 40) - 20);
    f.as<float>()[r] = maybe_null(f, r)
                           ? std::numeric_limits<float>::quiet_NaN()
                           : static_cast<float>(static_cast<int>(rng() % 2000) - 1000) / 8.0f;
    i32.as<std::int32_t>()[r] = maybe_null(i32, r) ? 0 : static_cast<std::int32_t>(rng());
    i64.as<std::int64_t>()[r] = maybe_null(i64, r) ? 0 : static_cast<std::int64_t>(rng());
    b.as<std::uint8_t>()[r] = maybe_null(b, r) ? 0 : static_cast<std::uint8_t>(rng() & 1);
    static const char* labels[] = {"front", "rear", "left", "right", "", "ü-mount 😀"};
    s.strings().push_back(maybe_null(s, r) ? "" : labels[rng() % 6]);
    u.strings().push_back(
        maybe_null(u, r) ? "" : "row " + std::to_string(r) + std::string(rng() % 30, 'x'));
  }
  for (Column* c : {&d, &f, &i32, &i64, &b, &s, &u}) t.columns.push_back(std::move(*c));
  return t;
}

// Bitwise equality of two columns (NaN payloads aside: NaN equals NaN).
void expect_same(const Column& a, const Column& b, std::size_t offset) {
  ASSERT_EQ(a.descriptor.value_type, b.descriptor.value_type);
  for (std::size_t i = 0; i < b.size(); ++i) {
    const std::size_t r = offset + i;
    ASSERT_EQ(a.is_valid(r), b.is_valid(i)) << a.descriptor.name << " row " << r;
    if (!b.is_valid(i)) continue;
    std::visit(
        [&](const auto& va) {
          using V = std::decay_t<decltype(va)>;
          const V& vb = std::get<V>(b.values);
          if constexpr (std::is_same_v<V, std::vector<double>> ||
                        std::is_same_v<V, std::vector<float>>) {
            if (std::isnan(va[r])) {
              ASSERT_TRUE(std::isnan(vb[i])) << a.descriptor.name << " row " << r;
            } else {
              ASSERT_EQ(va[r], vb[i]) << a.descriptor.name << " row " << r;
              ASSERT_EQ(std::signbit(va[r]), std::signbit(vb[i]));
            }
          } else {
            ASSERT_EQ(va[r], vb[i]) << a.descriptor.name << " row " << r;
          }
        },
        a.values);
  }
}

// The rows of every row group of `r`, in order, equal those of `t`.
void expect_rows(const ParquetReader& r, const Table& t) {
  std::size_t offset = 0;
  for (std::size_t g = 0; g < r.num_row_groups(); ++g) {
    const Table part = r.read_row_group(g);
    ASSERT_EQ(part.columns.size(), t.columns.size());
    for (std::size_t c = 0; c < t.columns.size(); ++c)
      expect_same(t.columns[c], part.columns[c], offset);
    offset += part.num_rows;
  }
  EXPECT_EQ(offset, t.num_rows);
}

void round_trip(const Table& t, WriterOptions o) {
  fixtures::TempDir dir("io");
  const std::string path = dir.file("t.parquet");
  write_parquet(path, t, o);
  const auto r = ParquetReader::open(path);
  // Read back, each descriptor also carries the LogicalType bytes the writer put in
  // the footer (a table built in memory has none); everything else must be equal.
  auto read_schema = r.schema();
  for (ColumnDescriptor& d : read_schema) d.parquet_logical_bytes.clear();
  EXPECT_EQ(read_schema, t.schema());
  EXPECT_EQ(static_cast<std::size_t>(r.num_rows()), t.num_rows);
  const std::size_t groups = (t.num_rows + o.row_group_rows - 1) / o.row_group_rows;
  ASSERT_EQ(r.num_row_groups(), groups);
  expect_rows(r, t);
}

TEST(ParquetWriter, RoundTripEveryCodec) {
  for (const Compression c : {Compression::zstd, Compression::snappy, Compression::none}) {
    WriterOptions o;
    o.compression = c;
    o.row_group_rows = 1000;
    round_trip(random_table(2500, 11, true), o);
  }
}

TEST(ParquetWriter, RoundTripManySeedsAndShapes) {
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    std::mt19937 rng(seed);
    WriterOptions o;
    o.row_group_rows = 1 + rng() % 700;
    o.page_bytes = 64 + rng() % 4000;  // several pages per chunk
    o.dictionary_strings = seed % 3 != 0;
    round_trip(random_table(rng() % 2000, seed, seed % 2 == 0), o);
  }
}

TEST(ParquetWriter, RoundTripLongRunsOfNullAndDefinedValues) {
  // Definition levels in runs longer than the reader's level block (4096): a long
  // defined run, a long NULL run, an alternating stretch (bit-packed), all defined,
  // and a column with no NULL at all (which must read back without validity bytes).
  const std::size_t rows = 20000;
  Table t;
  t.num_rows = rows;
  Column mixed{make_descriptor("mixed", ValueType::float64, true), std::vector<double>(rows), {}};
  Column none{make_descriptor("none", ValueType::float64, true), std::vector<double>(rows), {}};
  mixed.validity.assign(rows, 1);
  for (std::size_t i = 0; i < rows; ++i) {
    const bool null = (i >= 5000 && i < 13000) || (i >= 13000 && i < 15000 && i % 2 == 0);
    mixed.validity[i] = null ? 0 : 1;
    mixed.as<double>()[i] =
        null ? std::numeric_limits<double>::quiet_NaN() : 0.5 * static_cast<double>(i);
    none.as<double>()[i] = -static_cast<double>(i);
  }
  t.columns.push_back(std::move(mixed));
  t.columns.push_back(std::move(none));
  WriterOptions o;
  o.row_group_rows = rows;
  round_trip(t, o);
  fixtures::TempDir dir("io");
  write_parquet(dir.file("t.parquet"), t, o);
  const Table back = ParquetReader::open(dir.file("t.parquet")).read_row_group(0);
  EXPECT_EQ(back.columns[0].null_count(), 8000u + 1000u);
  EXPECT_TRUE(back.columns[1].validity.empty());
}

TEST(ParquetWriter, ZeroRowsAndOneRow) {
  WriterOptions o;
  round_trip(random_table(0, 1, true), o);
  round_trip(random_table(1, 2, true), o);
}

TEST(ParquetWriter, StatisticsAndMetadata) {
  // Two row groups: the first holds a NaN, the second none.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Table t;
  t.num_rows = 8;
  t.columns.push_back({make_descriptor("x", ValueType::float64, true),
                       std::vector<double>{0.0, nan, 2.5, nan, 0.0, -7.25, 3.0, nan},
                       {1, 1, 1, 0, 1, 1, 1, 0}});
  t.columns.push_back({make_descriptor("f", ValueType::float32, false),
                       std::vector<float>{1, 2, 3, 4, -0.0f, 8, NAN, 2},
                       {}});
  fixtures::TempDir dir("io");
  const std::string path = dir.file("s.parquet");
  WriterOptions o;
  o.row_group_rows = 4;
  o.key_value_metadata = {{"mountscreen.units", "{\"x\": \"mm\"}"},
                          {std::string(kFloatStatisticsKey), "stale, from a converted file"}};
  write_parquet(path, t, o);
  const auto r = ParquetReader::open(path);
  ASSERT_EQ(r.num_row_groups(), 2u);
  // A chunk with a NaN has no min/max, but its null count.
  const ChunkStatistics& s0 = r.chunk(0, 0).statistics;
  EXPECT_EQ(s0.null_count, 1);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(s0.min));
  EXPECT_TRUE(std::holds_alternative<std::monostate>(s0.max));
  // NaN-free: the true extremes of the present values {0, -7.25, 3}.
  const ChunkStatistics& s1 = r.chunk(1, 0).statistics;
  EXPECT_EQ(s1.null_count, 1);
  EXPECT_EQ(std::get<double>(s1.min), -7.25);
  EXPECT_EQ(std::get<double>(s1.max), 3.0);
  // FLOAT likewise.
  EXPECT_EQ(std::get<double>(r.chunk(0, 1).statistics.min), 1.0);
  EXPECT_EQ(std::get<double>(r.chunk(0, 1).statistics.max), 4.0);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(r.chunk(1, 1).statistics.min));
  std::map<std::string, std::string> kv;
  for (const auto& e : r.key_value_metadata()) kv[e.key] = e.value.value_or("");
  ASSERT_EQ(r.key_value_metadata().size(), 2u);
  EXPECT_EQ(kv["mountscreen.units"], "{\"x\": \"mm\"}");
  EXPECT_EQ(kv[std::string(kFloatStatisticsKey)], "nan-free");
  EXPECT_EQ(r.chunk(0, 0).codec, "ZSTD");
}

TEST(ParquetWriter, ZeroMinimumIsNegativeZero) {
  Table t;
  t.num_rows = 3;
  t.columns.push_back(
      {make_descriptor("x", ValueType::float64, false), std::vector<double>{0.0, 2.5, -0.0}, {}});
  fixtures::TempDir dir("io");
  write_parquet(dir.file("z.parquet"), t);
  const ChunkStatistics s = ParquetReader::open(dir.file("z.parquet")).chunk(0, 0).statistics;
  EXPECT_EQ(std::get<double>(s.min), 0.0);
  EXPECT_TRUE(std::signbit(std::get<double>(s.min)));
  EXPECT_EQ(std::get<double>(s.max), 2.5);
}

TEST(ParquetWriter, RepeatedStringsUseADictionary) {
  Table t = random_table(3000, 5, false);
  fixtures::TempDir dir("io");
  write_parquet(dir.file("d.parquet"), t);
  const auto r = ParquetReader::open(dir.file("d.parquet"));
  const auto& labels = r.chunk(0, *r.column_index("label")).encodings;
  EXPECT_NE(std::find(labels.begin(), labels.end(), "RLE_DICTIONARY"), labels.end());
  const auto& unique = r.chunk(0, *r.column_index("unique text")).encodings;
  EXPECT_EQ(std::find(unique.begin(), unique.end(), "RLE_DICTIONARY"), unique.end());
}

TEST(ParquetWriter, StreamingBatchesEqualOneBatch) {
  const Table t = random_table(1000, 9, true);
  fixtures::TempDir dir("io");
  WriterOptions o;
  o.row_group_rows = 300;
  {
    ParquetWriter w(dir.file("b.parquet"), t.schema(), o);
    // Feed the rows in uneven batches: the row groups must not depend on them.
    std::size_t from = 0;
    for (const std::size_t n : {1u, 299u, 7u, 500u, 193u}) {
      w.write(slice_rows(t, from, from + n));
      from += n;
    }
    w.close();
  }
  write_parquet(dir.file("a.parquet"), t, o);
  EXPECT_EQ(test::read_file(dir.file("a.parquet")), test::read_file(dir.file("b.parquet")));
}

// Writes `t` through encoder() + append() in batches of the given sizes (cycled),
// each encoded on a thread of its own, appended in order.
void write_appended(const std::string& path, const Table& t, const WriterOptions& o,
                    const std::vector<std::size_t>& sizes) {
  ParquetWriter w(path, t.schema(), o);
  std::vector<Table> parts;
  for (std::size_t from = 0, k = 0; from < t.num_rows; ++k) {
    const std::size_t n = std::min(t.num_rows - from, sizes[k % sizes.size()]);
    parts.push_back(slice_rows(t, from, from + n));
    from += n;
  }
  std::vector<EncodedBatch> encoded(parts.size());
  std::vector<std::thread> pool;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    pool.emplace_back([&, k, e = w.encoder()]() mutable { e.encode(parts[k], encoded[k]); });
  }
  for (std::thread& th : pool) th.join();
  for (const EncodedBatch& b : encoded) w.append(b);
  w.close();
}

std::vector<std::int64_t> row_group_sizes(const ParquetReader& r) {
  std::vector<std::int64_t> n;
  for (std::size_t g = 0; g < r.num_row_groups(); ++g) n.push_back(r.row_group_rows(g));
  return n;
}

TEST(ParquetWriter, AppendedBatchesHoldTheRowsOfTheTablePath) {
  for (const Compression c : {Compression::zstd, Compression::snappy, Compression::none}) {
    const Table t = random_table(2500, 21, true);
    fixtures::TempDir dir("io");
    WriterOptions o;
    o.compression = c;
    o.row_group_rows = 1000;
    write_parquet(dir.file("table.parquet"), t, o);
    write_appended(dir.file("batches.parquet"), t, o, {250});
    const auto a = ParquetReader::open(dir.file("table.parquet"));
    const auto b = ParquetReader::open(dir.file("batches.parquet"));
    EXPECT_EQ(row_group_sizes(b), (std::vector<std::int64_t>{1000, 1000, 500}));
    ASSERT_EQ(row_group_sizes(a), row_group_sizes(b));
    std::size_t offset = 0;
    for (std::size_t g = 0; g < b.num_row_groups(); ++g) {
      const Table part = b.read_row_group(g);
      for (std::size_t k = 0; k < t.columns.size(); ++k) {
        expect_same(t.columns[k], part.columns[k], offset);
        // Merged batch statistics equal those of the whole chunk.
        const ChunkStatistics& sa = a.chunk(g, k).statistics;
        const ChunkStatistics& sb = b.chunk(g, k).statistics;
        EXPECT_EQ(sa.null_count, sb.null_count) << k;
        EXPECT_EQ(sa.min, sb.min) << t.columns[k].descriptor.name << " group " << g;
        EXPECT_EQ(sa.max, sb.max) << t.columns[k].descriptor.name << " group " << g;
        EXPECT_EQ(a.chunk(g, k).codec, b.chunk(g, k).codec);
      }
      offset += part.num_rows;
    }
    // Strings are PLAIN on this path: a dictionary page cannot be per batch.
    const auto& enc = b.chunk(0, *b.column_index("label")).encodings;
    EXPECT_EQ(std::find(enc.begin(), enc.end(), "RLE_DICTIONARY"), enc.end());
    EXPECT_EQ(b.key_value_metadata().at(0).key, kFloatStatisticsKey);
  }
}

TEST(ParquetWriter, AppendedRowGroupsHoldWholeBatches) {
  const Table t = random_table(4001, 4, false);
  fixtures::TempDir dir("io");
  WriterOptions o;
  o.row_group_rows = 1000;
  // 400+600 fill a group; 500+500 too; 2000 alone exceeds it; 1 is left for close().
  write_appended(dir.file("a.parquet"), t, o, {400, 600, 500, 500, 2000, 1});
  const auto r = ParquetReader::open(dir.file("a.parquet"));
  EXPECT_EQ(row_group_sizes(r), (std::vector<std::int64_t>{1000, 1000, 2000, 1}));
  // 300-row batches: a group ends before the batch that would pass 1000 rows.
  write_appended(dir.file("b.parquet"), t, o, {300});
  const auto q = ParquetReader::open(dir.file("b.parquet"));
  EXPECT_EQ(row_group_sizes(q), (std::vector<std::int64_t>{900, 900, 900, 900, 401}));
  expect_rows(q, t);
}

TEST(ParquetWriter, AppendAndWriteMixInOrder) {
  const Table t = random_table(900, 6, true);
  fixtures::TempDir dir("io");
  WriterOptions o;
  o.row_group_rows = 500;
  {
    ParquetWriter w(dir.file("m.parquet"), t.schema(), o);
    BatchEncoder e = w.encoder();
    EncodedBatch b;
    w.write(slice_rows(t, 0, 100));
    e.encode(slice_rows(t, 100, 400), b);
    w.append(b);                       // ends the group of the 100 written rows
    w.write(slice_rows(t, 400, 900));  // ends the appended group
    EXPECT_EQ(w.rows_written(), 900u);
    w.close();
  }
  const auto r = ParquetReader::open(dir.file("m.parquet"));
  EXPECT_EQ(row_group_sizes(r), (std::vector<std::int64_t>{100, 300, 500}));
  expect_rows(r, t);
  // A batch from an encoder of another codec is refused.
  WriterOptions snappy = o;
  snappy.compression = Compression::snappy;
  ParquetWriter w(dir.file("x.parquet"), t.schema(), o);
  EncodedBatch b;
  BatchEncoder(t.schema(), snappy).encode(t, b);
  EXPECT_THROW(w.append(b), std::invalid_argument);
  Table wrong = t;
  wrong.columns.pop_back();
  EXPECT_THROW(w.encoder().encode(wrong, b), std::invalid_argument);
}

TEST(ParquetWriter, FailedWriteLeavesNoFile) {
  fixtures::TempDir dir("io");
  const std::string path = dir.file("out.parquet");
  const Table t = random_table(100, 3, false);
  {
    ParquetWriter w(path, t.schema());
    w.write(t);
    // Destroyed without close(), as when an exception unwinds the caller.
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  // An existing target is untouched by a write that does not finish.
  test::write_file(path, "old");
  {
    ParquetWriter w(path, t.schema());
    w.write(t);
  }
  EXPECT_EQ(test::read_file(path), "old");
  // A batch that does not match the schema is refused and leaves nothing behind.
  Table wrong = t;
  wrong.columns.pop_back();
  {
    ParquetWriter w(path + "2", t.schema());
    EXPECT_THROW(w.write(wrong), std::invalid_argument);
  }
  EXPECT_FALSE(std::filesystem::exists(path + "2"));
  // A directory that does not exist: a run failure with a diagnostic, not a crash.
  try {
    write_parquet(dir.file("no/such/dir.parquet"), t);
    ADD_FAILURE() << "no error";
  } catch (const RunError& e) {
    EXPECT_EQ(e.diagnostics().items().front().code, "write-failed");
  }
}

}  // namespace
}  // namespace mountscreen::io::parquet
