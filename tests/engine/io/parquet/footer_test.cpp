// Footer: the column chunks skipped at construction and parsed on first use must give
// what a parse of the whole footer gives, values and errors alike (read_file_metadata
// is the reference: it is what the reader ran at open before).
#include "engine/io/parquet/footer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <thread>

#include "engine/io/parquet/metadata.hpp"
#include "engine/io/parquet/thrift.hpp"
#include "tests/engine/io/io_test_support.hpp"

namespace mountscreen::io::parquet {
namespace {

constexpr std::uint64_t kAt = 5000;  // where the footer "lies in the file": errors name it

// `groups` row groups of `columns` INT64 columns, every chunk distinct.
FileMetaData sample(std::size_t groups, std::size_t columns) {
  FileMetaData m;
  m.version = 1;
  SchemaElement root;
  root.name = "schema";
  root.num_children = static_cast<int>(columns);
  m.schema.push_back(root);
  for (std::size_t c = 0; c < columns; ++c) {
    SchemaElement e;
    e.name = "c" + std::to_string(c);
    e.type = 2;
    e.repetition = 1;
    m.schema.push_back(e);
  }
  for (std::size_t g = 0; g < groups; ++g) {
    RowGroup rg;
    rg.num_rows = 10 + static_cast<std::int64_t>(g);
    for (std::size_t c = 0; c < columns; ++c) {
      const auto k = static_cast<std::int64_t>(g * columns + c);
      ColumnMetaData cm;
      cm.type = 2;
      cm.encodings = {0, 3, 8};
      cm.path_in_schema = {"c" + std::to_string(c)};
      cm.codec = 6;
      cm.num_values = rg.num_rows;
      cm.total_compressed_size = 100 + k;
      cm.total_uncompressed_size = 200 + k;
      cm.data_page_offset = 1000 * k + 50;
      if (c % 2 == 0) cm.dictionary_page_offset = 1000 * k + 4;
      Statistics s;
      s.null_count = k % 3;
      s.min_value = std::string(8, static_cast<char>(k));
      s.max_value = std::string(8, static_cast<char>(k + 1));
      cm.statistics = s;
      ColumnChunk cc;
      cc.file_offset = 1000 * k + 4;
      cc.meta_data = cm;
      rg.columns.push_back(cc);
    }
    m.row_groups.push_back(rg);
  }
  m.num_rows = 0;
  for (const RowGroup& rg : m.row_groups) m.num_rows += rg.num_rows;
  m.created_by = "footer_test";
  return m;
}

std::string encode(const FileMetaData& m) {
  CompactWriter w;
  write_file_metadata(w, m);
  return w.take();
}

Footer make(const std::string& bytes) {
  detail::LargeBlock copy(bytes.size());
  std::memcpy(copy.data(), bytes.data(), bytes.size());
  return Footer(std::move(copy), bytes.size(), "f.parquet", kAt);
}

// The whole footer parsed at once, as the reader did at open before.
FileMetaData full_parse(const std::string& bytes) {
  CompactReader r({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, "f.parquet",
                  kAt, "file footer");
  return read_file_metadata(r);
}

std::vector<std::vector<ChunkSpan>> spans_of(const std::string& bytes) {
  CompactReader r({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, "f", 0,
                  "file footer");
  return read_file_metadata_deferred(r).chunks;
}

void expect_same(const ColumnChunk& got, const ColumnChunk& want) {
  EXPECT_EQ(got.file_path, want.file_path);
  EXPECT_EQ(got.file_offset, want.file_offset);
  ASSERT_EQ(got.meta_data.has_value(), want.meta_data.has_value());
  if (!want.meta_data) return;
  const ColumnMetaData& a = *got.meta_data;
  const ColumnMetaData& b = *want.meta_data;
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.encodings, b.encodings);
  EXPECT_EQ(a.path_in_schema, b.path_in_schema);
  EXPECT_EQ(a.codec, b.codec);
  EXPECT_EQ(a.num_values, b.num_values);
  EXPECT_EQ(a.total_uncompressed_size, b.total_uncompressed_size);
  EXPECT_EQ(a.total_compressed_size, b.total_compressed_size);
  EXPECT_EQ(a.data_page_offset, b.data_page_offset);
  EXPECT_EQ(a.dictionary_page_offset, b.dictionary_page_offset);
  ASSERT_EQ(a.statistics.has_value(), b.statistics.has_value());
  if (b.statistics) {
    EXPECT_EQ(a.statistics->null_count, b.statistics->null_count);
    EXPECT_EQ(a.statistics->min_value, b.statistics->min_value);
    EXPECT_EQ(a.statistics->max_value, b.statistics->max_value);
  }
}

TEST(Footer, ChunksParsedOnUseEqualTheWholeParse) {
  const std::string bytes = encode(sample(3, 5));
  const FileMetaData want = full_parse(bytes);
  const Footer f = make(bytes);
  EXPECT_EQ(f.file(), "f.parquet");
  EXPECT_EQ(f.meta().num_rows, want.num_rows);
  EXPECT_EQ(f.meta().created_by, want.created_by);
  ASSERT_EQ(f.meta().row_groups.size(), 3u);
  for (std::size_t g = 0; g < 3; ++g) {
    EXPECT_TRUE(f.meta().row_groups[g].columns.empty());
    EXPECT_EQ(f.meta().row_groups[g].num_rows, want.row_groups[g].num_rows);
    ASSERT_EQ(f.num_chunks(g), 5u);
    for (std::size_t c = 0; c < 5; ++c) {
      EXPECT_TRUE(f.has_meta_data(g, c));
      const ColumnChunk& got = f.chunk(g, c);
      expect_same(got, want.row_groups[g].columns[c]);
      EXPECT_EQ(&f.chunk(g, c), &got);  // parsed once
      EXPECT_EQ(&f.column_meta(g, c), &*got.meta_data);
    }
  }
  EXPECT_THROW((void)f.chunk(3, 0), std::out_of_range);
  EXPECT_THROW((void)f.chunk(0, 5), std::out_of_range);
}

TEST(Footer, SemanticallyCorruptChunkFailsWhenParsedAsTheWholeParseDid) {
  // Chunk (1, 2)'s file_offset (field 2) turned from i64 into i32: still well-formed
  // Thrift, so the footer opens; the chunk itself fails, with the error a parse of the
  // whole footer gave, every time it is asked for. The others are unharmed.
  std::string bytes = encode(sample(2, 4));
  const ChunkSpan span = spans_of(bytes)[1][2];
  ASSERT_EQ(bytes[span.offset], '\x26');  // delta 2, i64
  bytes[span.offset] = '\x25';            // delta 2, i32
  const Diagnostic want = test::expect_input_error([&] { (void)full_parse(bytes); });
  EXPECT_EQ(want.code, "parquet-corrupt-thrift");
  EXPECT_EQ(want.span.byte_offset, kAt + span.offset + 1);

  const Footer f = make(bytes);
  EXPECT_TRUE(f.has_meta_data(1, 2));
  for (int again = 0; again < 2; ++again) {
    test::expect_same_diagnostic(test::expect_input_error([&] { (void)f.chunk(1, 2); }), want);
    test::expect_same_diagnostic(test::expect_input_error([&] { (void)f.column_meta(1, 2); }),
                                 want);
  }
  const FileMetaData good = full_parse(encode(sample(2, 4)));
  expect_same(f.chunk(1, 1), good.row_groups[1].columns[1]);
  expect_same(f.chunk(1, 3), good.row_groups[1].columns[3]);
}

TEST(Footer, StructurallyCorruptChunksFailAtConstructionAsTheWholeParseDid) {
  const std::string good = encode(sample(2, 3));
  const ChunkSpan span = spans_of(good)[1][1];
  std::vector<std::string> bad;
  // A field of an unknown wire type (13) inside the chunk.
  bad.push_back(good);
  bad.back()[span.offset] = '\x2d';
  // The chunk's last field cut short: the footer ends inside it.
  bad.push_back(good.substr(0, span.offset + span.size / 2));
  // A string in the chunk claiming more bytes than the footer has: the path_in_schema
  // entry, found by its bytes ("c1" behind its length 2), its length made 2^28 - 1.
  bad.push_back(good);
  const std::size_t path = bad.back().find(std::string("\x02"
                                                       "c1",
                                                       3),
                                           span.offset);
  ASSERT_LT(path, span.offset + span.size);
  bad.back().replace(path, 1, "\xff\xff\xff\x7f");
  // A list claiming more elements than there are bytes: the encodings (field 2, delta
  // 1, a list: 0x19; 3 x i32: 0x35), made 2^28 - 1 long.
  bad.push_back(good);
  const std::size_t list = bad.back().find("\x19\x35", span.offset);
  ASSERT_LT(list, span.offset + span.size);
  bad.back().replace(list + 1, 1, "\xf5\xff\xff\xff\x7f");
  for (const std::string& b : bad) {
    const Diagnostic want = test::expect_input_error([&] { (void)full_parse(b); });
    ASSERT_EQ(want.code, "parquet-corrupt-thrift");
    test::expect_same_diagnostic(test::expect_input_error([&] { (void)make(b); }), want);
  }
}

TEST(Footer, MissingMetaDataIsKnownWithoutParsing) {
  // Chunk (0, 1)'s meta_data (field 3) renumbered 4, a field readers skip.
  std::string bytes = encode(sample(1, 3));
  const ChunkSpan span = spans_of(bytes)[0][1];
  const std::size_t at = bytes.find('\x1c', span.offset);  // delta 1, struct
  ASSERT_LT(at, span.offset + span.size);
  bytes[at] = '\x2c';
  const Footer f = make(bytes);
  EXPECT_TRUE(f.has_meta_data(0, 0));
  EXPECT_FALSE(f.has_meta_data(0, 1));
  EXPECT_TRUE(f.has_meta_data(0, 2));
  EXPECT_FALSE(f.chunk(0, 1).meta_data.has_value());
  EXPECT_EQ(f.chunk(0, 1).file_offset, full_parse(bytes).row_groups[0].columns[1].file_offset);
  EXPECT_THROW((void)f.column_meta(0, 1), std::logic_error);
}

TEST(Footer, ConcurrentFirstUseParsesEachChunkOnce) {
  // Threads ask for every chunk in orders of their own, all at once; each chunk must
  // be one object, equal to the whole parse. (Run under the asan preset too.)
  const std::size_t groups = 4, columns = 60;
  const std::string bytes = encode(sample(groups, columns));
  const FileMetaData want = full_parse(bytes);
  const Footer f = make(bytes);
  constexpr int kThreads = 6;
  std::vector<std::vector<const ColumnChunk*>> seen(kThreads);
  {
    std::vector<std::thread> pool;
    for (int t = 0; t < kThreads; ++t) {
      pool.emplace_back([&, t] {
        std::vector<std::size_t> order(groups * columns);
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
        std::shuffle(order.begin(), order.end(), std::mt19937(static_cast<unsigned>(t)));
        seen[t].assign(order.size(), nullptr);
        for (std::size_t i : order) seen[t][i] = &f.chunk(i / columns, i % columns);
      });
    }
    for (std::thread& th : pool) th.join();
  }
  for (std::size_t i = 0; i < groups * columns; ++i) {
    for (int t = 1; t < kThreads; ++t) ASSERT_EQ(seen[t][i], seen[0][i]) << i;
    expect_same(*seen[0][i], want.row_groups[i / columns].columns[i % columns]);
  }
}

}  // namespace
}  // namespace mountscreen::io::parquet
