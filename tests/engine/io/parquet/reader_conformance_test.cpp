// The reader on valid layouts that other writers produce and ours does not (the third
// test file of reader.cpp): RLE-encoded booleans in v1 and v2 pages, v2 pages whose
// compressed section is empty, column chunks with key-value metadata of their own.
// Three of these files are kept in tests/data/parquet (they seed the fuzzer, and the
// interop tests read them with DuckDB); DuckDB's summaries and row dumps of them are
// checked by reader_test. Here: that the kept files are what this code builds, and the
// values read against the values the files were built from.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "engine/io/parquet/reader.hpp"
#include "engine/io/summary.hpp"
#include "tests/engine/io/io_test_support.hpp"
#include "tests/engine/io/parquet/hand_made.hpp"

namespace mountscreen::io::parquet {
namespace {

using hand::HandChunk;
using hand::HandColumn;
using hand::HandRowGroup;
using hand::hybrid;
using hand::le32;

// ---- bool_rle.parquet: optional BOOLEAN values RLE-encoded, v1 and v2 pages ----

// Row i of both columns: NULL (nullopt) or the boolean.
std::optional<bool> bool_row(std::size_t i) {
  if (i >= 100 || i % 11 == 2) return std::nullopt;
  if (i >= 64 && i < 96) return true;  // a long run of one value: an RLE run
  if (i >= 96) return false;
  return (i * 5 + i / 4) % 3 != 0;
}
constexpr std::size_t kBoolRows = 104;
// Pages [0, 60), [60, 100) and [100, 104), the last all NULL.
constexpr std::size_t kBoolPages[] = {0, 60, 100, kBoolRows};

struct Levels {
  std::string definition;  // hybrid, bit width 1, no length prefix
  std::string values;      // the present values: 4-byte length, then the hybrid
  std::int32_t nulls = 0;
};
Levels bool_levels(std::size_t from, std::size_t to) {
  std::vector<std::uint32_t> def, present;
  Levels l;
  for (std::size_t i = from; i < to; ++i) {
    const auto v = bool_row(i);
    def.push_back(v ? 1 : 0);
    if (v) present.push_back(*v ? 1 : 0);
    l.nulls += v ? 0 : 1;
  }
  l.definition = hybrid(def, 1);
  const std::string runs = hybrid(present, 1);
  l.values = le32(static_cast<std::uint32_t>(runs.size())) + runs;
  return l;
}

// b_v1: v1 pages, uncompressed. b_v2: v2 pages, SNAPPY; the first page carries a
// repetition-level section although the column is flat (runs of bit width 0, as
// some writers emit). The all-NULL pages hold a run length of 0 and no runs.
std::string bool_rle_file() {
  std::string v1, v2;
  for (std::size_t p = 0; p + 1 < std::size(kBoolPages); ++p) {
    const std::size_t from = kBoolPages[p], to = kBoolPages[p + 1];
    const auto n = static_cast<std::int32_t>(to - from);
    const Levels l = bool_levels(from, to);
    v1 += hand::v1_data_page(
        n, Encoding::rle,
        le32(static_cast<std::uint32_t>(l.definition.size())) + l.definition + l.values);
    const std::string repetition =
        p == 0 ? hybrid(std::vector<std::uint32_t>(to - from, 0), 0) : std::string();
    v2 += hand::v2_data_page(n, l.nulls, Encoding::rle, repetition, l.definition, l.values,
                             Codec::snappy);
  }
  const HandChunk c1 = hand::chunk(v1, Codec::uncompressed, {3});
  const HandChunk c2 = hand::chunk(v2, Codec::snappy, {3});
  return hand::hand_made_file(
      {{"b_v1", PhysicalType::boolean, true}, {"b_v2", PhysicalType::boolean, true}},
      {HandRowGroup{static_cast<std::int64_t>(kBoolRows), {c1, c2}}});
}

// ---- v2_empty_values.parquet: one NULL row, a v2 page with no value bytes, per codec ----

// The codecs DuckDB reads, each a column "f_<codec>" (FLOAT).
constexpr Codec kEmptyCodecs[] = {Codec::uncompressed, Codec::snappy,  Codec::gzip,
                                  Codec::zstd,         Codec::lz4_raw, Codec::brotli};

std::string empty_values_page() {
  return hand::v2_data_page(1, 1, Encoding::plain, "", hybrid({0}, 1), "", Codec::snappy);
}

std::string v2_empty_values_file(std::span<const Codec> codecs) {
  std::vector<HandColumn> columns;
  HandRowGroup g{1, {}};
  for (const Codec c : codecs) {
    std::string name = codec_name(static_cast<int>(c));
    for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    columns.push_back({"f_" + name, PhysicalType::float32, true});
    HandChunk chunk = hand::chunk(empty_values_page(), c, {0, 3});
    chunk.null_count = 1;
    g.chunks.push_back(chunk);
  }
  return hand::hand_made_file(columns, {g});
}

// ---- column_chunk_kv.parquet: column chunks with key-value metadata ----

std::vector<KeyValue> chunk_pairs(bool with_empty) {
  std::vector<KeyValue> kv{{"foo", "bar"}, {"thisiskeywithoutvalue", std::nullopt}};
  if (with_empty) kv.push_back({"empty", ""});
  return kv;
}

std::string int32s(std::initializer_list<std::int32_t> v) {
  std::string s;
  for (const std::int32_t x : v) s += le32(static_cast<std::uint32_t>(x));
  return s;
}

std::string with_levels(const std::vector<std::uint32_t>& def, const std::string& values) {
  const std::string l = hybrid(def, 1);
  return le32(static_cast<std::uint32_t>(l.size())) + l + values;
}

// Two optional INT32 columns. Row group 0 has no rows: each chunk is one empty
// dictionary page and its data page offset is 0 (what Arrow writes for such a chunk).
// Row group 1: column1 = [1, NULL, 3] dictionary encoded, column2 = [NULL, 5, 6] PLAIN.
// Column1's chunks carry key-value metadata, a key without a value among it.
std::string column_chunk_kv_file() {
  // Row group 0: no rows, only an empty dictionary page per chunk.
  HandRowGroup none{0, {}};
  for (int k = 0; k < 2; ++k) {
    HandChunk c = hand::chunk("", Codec::uncompressed, {0, 3, 8});
    c.dictionary_page = hand::dictionary_page(0, "");
    c.no_data_page_offset = true;
    c.null_count = 0;
    if (k == 0) c.key_value_metadata = chunk_pairs(false);
    none.chunks.push_back(c);
  }
  // Row group 1: three rows.
  const std::string indices = std::string(1, '\x01') + hybrid({0, 1}, 1);
  HandChunk c1 =
      hand::chunk(hand::v1_data_page(3, Encoding::rle_dictionary, with_levels({1, 0, 1}, indices)),
                  Codec::uncompressed, {0, 3, 8});
  c1.dictionary_page = hand::dictionary_page(2, int32s({1, 3}));
  c1.key_value_metadata = chunk_pairs(true);
  c1.null_count = 1;
  HandChunk c2 =
      hand::chunk(hand::v1_data_page(3, Encoding::plain, with_levels({0, 1, 1}, int32s({5, 6}))),
                  Codec::uncompressed, {0, 3});
  c2.null_count = 1;
  const HandRowGroup three{3, {c1, c2}};
  return hand::hand_made_file(
      {{"column1", PhysicalType::int32, true}, {"column2", PhysicalType::int32, true}},
      {none, three});
}

// ---- the kept files ----

struct Kept {
  const char* name;
  std::string bytes;
};
std::vector<Kept> kept_files() {
  return {{"bool_rle.parquet", bool_rle_file()},
          {"v2_empty_values.parquet", v2_empty_values_file(kEmptyCodecs)},
          {"column_chunk_kv.parquet", column_chunk_kv_file()}};
}

TEST(Conformance, KeptFilesAreWhatThisCodeBuilds) {
  // MOUNTSCREEN_WRITE_HAND_MADE=DIR writes them there (to refresh tests/data/parquet).
  if (const char* dir = std::getenv("MOUNTSCREEN_WRITE_HAND_MADE")) {
    for (const Kept& k : kept_files()) test::write_file(std::string(dir) + "/" + k.name, k.bytes);
  }
  for (const Kept& k : kept_files()) {
    EXPECT_TRUE(test::read_file(test::fixture(k.name)) == k.bytes)
        << k.name << " differs from what reader_conformance_test.cpp builds";
  }
}

ParquetReader open_bytes(const fixtures::TempDir& dir, const std::string& bytes,
                         const std::string& name = "f.parquet") {
  const std::string path = dir.file(name);
  test::write_file(path, bytes);
  return ParquetReader::open(path);
}

TEST(Conformance, RleBooleansInV1AndV2Pages) {
  fixtures::TempDir dir("io");
  const auto r = open_bytes(dir, bool_rle_file());
  const Table t = r.read_row_group(0);
  ASSERT_EQ(t.num_rows, kBoolRows);
  for (std::size_t c = 0; c < 2; ++c) {
    const Column& col = t.columns[c];
    for (std::size_t i = 0; i < kBoolRows; ++i) {
      const auto want = bool_row(i);
      ASSERT_EQ(col.is_valid(i), want.has_value()) << col.descriptor.name << " row " << i;
      if (want) {
        EXPECT_EQ(col.as<std::uint8_t>()[i] != 0, *want) << col.descriptor.name << " " << i;
      }
    }
  }
}

TEST(Conformance, RleBooleanRunOfAnotherValueIsCorrupt) {
  // One RLE run of 3 values repeating 2: the run's value byte holds more than a bit.
  const std::string runs = std::string("\x06\x02", 2);
  const std::string body = le32(2) + runs;
  const HandChunk c =
      hand::chunk(hand::v1_data_page(3, Encoding::rle, body), Codec::uncompressed, {3});
  fixtures::TempDir dir("io");
  const auto r = open_bytes(
      dir, hand::hand_made_file({{"b", PhysicalType::boolean, false}}, {HandRowGroup{3, {c}}}));
  const Diagnostic d = test::expect_input_error([&] { (void)r.read_row_group(0); });
  EXPECT_EQ(d.code, "parquet-corrupt-page");
  EXPECT_NE(d.message.find("not a boolean"), std::string::npos) << d.message;
}

TEST(Conformance, EmptyCompressedSectionIsAnEmptyBodyForEveryCodec) {
  // LZ4 (Hadoop's framing) too, which DuckDB does not read (so not in the kept file).
  std::vector<Codec> codecs(std::begin(kEmptyCodecs), std::end(kEmptyCodecs));
  codecs.push_back(Codec::lz4);
  fixtures::TempDir dir("io");
  const auto r = open_bytes(dir, v2_empty_values_file(codecs));
  const Table t = r.read_row_group(0);
  ASSERT_EQ(t.columns.size(), codecs.size());
  for (const Column& col : t.columns) {
    ASSERT_EQ(col.size(), 1u) << col.descriptor.name;
    EXPECT_FALSE(col.is_valid(0)) << col.descriptor.name;
    EXPECT_TRUE(std::isnan(col.as<float>()[0])) << col.descriptor.name;
  }
}

TEST(Conformance, EmptyCompressedSectionClaimingBytesIsRefused) {
  // The same page, but its header says the (empty) value section is 4 bytes long.
  for (const Codec codec : {Codec::snappy, Codec::zstd, Codec::gzip}) {
    PageHeader h;
    h.type = static_cast<int>(PageType::data_page_v2);
    const std::string def = hybrid({1}, 1);
    h.uncompressed_page_size = static_cast<std::int32_t>(def.size() + 4);
    h.compressed_page_size = static_cast<std::int32_t>(def.size());
    DataPageHeaderV2 v;
    v.num_values = v.num_rows = 1;
    v.definition_levels_byte_length = static_cast<std::int32_t>(def.size());
    h.data_v2 = v;
    const HandChunk c = hand::chunk(hand::page(h, def), codec, {0});
    fixtures::TempDir dir("io");
    const auto r = open_bytes(
        dir, hand::hand_made_file({{"f", PhysicalType::float32, true}}, {HandRowGroup{1, {c}}}));
    const Diagnostic d = test::expect_input_error([&] { (void)r.read_row_group(0); });
    EXPECT_EQ(d.code, "parquet-bad-compressed-data") << codec_name(static_cast<int>(codec));
    EXPECT_EQ(d.span.byte_offset, 4u);
  }
}

TEST(Conformance, ColumnChunkKeyValueMetadataAndRealOffsets) {
  fixtures::TempDir dir("io");
  const auto r = open_bytes(dir, column_chunk_kv_file());
  ASSERT_EQ(r.num_row_groups(), 2u);
  EXPECT_EQ(r.row_group_rows(0), 0);
  const std::vector<KeyValueEntry> want0{{"foo", "bar"}, {"thisiskeywithoutvalue", std::nullopt}};
  ASSERT_EQ(r.chunk(0, 0).key_value_metadata.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(r.chunk(0, 0).key_value_metadata[i].key, want0[i].key);
    EXPECT_EQ(r.chunk(0, 0).key_value_metadata[i].value, want0[i].value);
  }
  EXPECT_EQ(r.chunk(1, 0).key_value_metadata.size(), 3u);
  EXPECT_EQ(r.chunk(1, 0).key_value_metadata[2].value, std::optional<std::string>(""));
  EXPECT_TRUE(r.chunk(0, 1).key_value_metadata.empty());
  EXPECT_EQ(r.chunk(0, 0).num_values, 0);
  const Table none = r.read_row_group(0);
  EXPECT_EQ(none.num_rows, 0u);
  ASSERT_EQ(none.columns.size(), 2u);
  EXPECT_EQ(none.columns[0].size(), 0u);
  const Table three = r.read_row_group(1);
  EXPECT_EQ(three.columns[0].as<std::int32_t>()[0], 1);
  EXPECT_FALSE(three.columns[0].is_valid(1));
  EXPECT_EQ(three.columns[0].as<std::int32_t>()[2], 3);
  EXPECT_FALSE(three.columns[1].is_valid(0));
  EXPECT_EQ(three.columns[1].as<std::int32_t>()[1], 5);
  EXPECT_EQ(three.columns[1].as<std::int32_t>()[2], 6);

  // `inspect` shows each column's pairs once, a key without a value as "(null)".
  const std::string text = to_text(summarize(r));
  EXPECT_NE(text.find("metadata: foo = bar\n"), std::string::npos) << text;
  EXPECT_NE(text.find("metadata: thisiskeywithoutvalue = (null)\n"), std::string::npos) << text;
  EXPECT_NE(text.find("metadata: empty = \n"), std::string::npos) << text;
  EXPECT_EQ(text.find("foo = bar", text.find("foo = bar") + 1), std::string::npos) << text;
}

TEST(Conformance, ZeroRowChunkIsNotRead) {
  // A chunk of a zero-row row group whose offsets point nowhere: nothing of it is read.
  HandChunk c = hand::chunk("", Codec::uncompressed, {0});
  c.no_data_page_offset = true;
  fixtures::TempDir dir("io");
  const auto r = open_bytes(
      dir, hand::hand_made_file({{"x", PhysicalType::int64, true}}, {HandRowGroup{0, {c}}}));
  EXPECT_EQ(r.read_row_group(0).columns.at(0).size(), 0u);
}

}  // namespace
}  // namespace mountscreen::io::parquet
