// The reader on damaged and hostile input (the second test file of reader.cpp):
// every case must end in an InputError with a `parquet-…` code, the file name and a
// byte offset — never a crash, never an allocation sized by a lie in the file.
// Hand-made files are assembled with our own Thrift writer, so each case breaks
// exactly one thing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "engine/io/parquet/codec.hpp"
#include "engine/io/parquet/encoding.hpp"
#include "engine/io/parquet/metadata.hpp"
#include "engine/io/parquet/reader.hpp"
#include "engine/io/parquet/thrift.hpp"
#include "tests/engine/io/io_test_support.hpp"
#include "tests/engine/io/parquet/hand_made.hpp"
#include "tests/support/run.hpp"

namespace mountscreen::io::parquet {
namespace {

using test::fixture;

// Reads `bytes` as a file through the library (every row group) and, with default
// options, through `screen inspect` too: the same code must reach the user as
// `error[CODE]` with the file and byte offset, exit code 2, nothing on stdout.
Diagnostic read_error(const std::string& bytes, ReaderOptions options = {}, bool cli = true) {
  fixtures::TempDir dir("io");
  const std::string path = dir.file("bad.parquet");
  test::write_file(path, bytes);
  Diagnostic d = test::expect_input_error([&] {
    const auto r = ParquetReader::open(path, options);
    for (std::size_t g = 0; g < r.num_row_groups(); ++g) (void)r.read_row_group(g);
  });
  EXPECT_TRUE(d.code.starts_with("parquet-")) << d.code;
  EXPECT_EQ(d.span.file, path);
  if (cli) {
    const auto run = fixtures::run_screen({"inspect", path});
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_NE(run.err.find("error[" + d.code + "]"), std::string::npos) << run.err;
    if (d.span.byte_offset) {
      EXPECT_NE(run.err.find(path + ": byte " + std::to_string(*d.span.byte_offset)),
                std::string::npos)
          << run.err;
    }
    EXPECT_TRUE(run.out.empty());
  }
  return d;
}

using hand::le32;
using hand::page;
using hand::parquet_file;

// The footer of a file of one REQUIRED DOUBLE column "x" with `rows` rows, made of
// `pages` (already serialised, from byte 4 on), with the given codec.
FileMetaData craft_meta(const std::string& pages, std::int64_t rows, int codec,
                        bool has_dict = false, PhysicalType type = PhysicalType::float64,
                        bool optional = false) {
  FileMetaData m;
  m.version = 1;
  SchemaElement root;
  root.name = "schema";
  root.num_children = 1;
  SchemaElement x;
  x.name = "x";
  x.type = static_cast<int>(type);
  x.repetition = optional ? 1 : 0;
  m.schema = {root, x};
  m.num_rows = rows;
  ColumnMetaData cm;
  cm.type = x.type.value();
  cm.encodings = {0};
  cm.path_in_schema = {"x"};
  cm.codec = codec;
  cm.num_values = rows;
  cm.total_compressed_size = static_cast<std::int64_t>(pages.size());
  cm.total_uncompressed_size = cm.total_compressed_size;
  cm.data_page_offset = 4;
  if (has_dict) cm.dictionary_page_offset = 4;
  RowGroup g;
  g.num_rows = rows;
  ColumnChunk cc;
  cc.file_offset = 4;
  cc.meta_data = cm;
  g.columns.push_back(cc);
  m.row_groups.push_back(g);
  return m;
}

// That file.
std::string craft(const std::string& pages, std::int64_t rows, int codec, bool has_dict = false,
                  PhysicalType type = PhysicalType::float64, bool optional = false) {
  return parquet_file(pages, craft_meta(pages, rows, codec, has_dict, type, optional));
}

PageHeader data_header(std::int32_t values, int encoding, std::size_t body, std::size_t usize) {
  PageHeader h;
  h.type = static_cast<int>(PageType::data_page);
  h.uncompressed_page_size = static_cast<std::int32_t>(usize);
  h.compressed_page_size = static_cast<std::int32_t>(body);
  h.data = DataPageHeader{values, encoding, 3, 3};
  return h;
}

std::string doubles(std::initializer_list<double> v) {
  std::string s(v.size() * 8, '\0');
  std::memcpy(s.data(), std::data(v), s.size());
  return s;
}

TEST(BadInput, CraftedFileIsValidToBeginWith) {
  // The control: the hand-made layout reads back, so the cases below fail for
  // the one thing each of them breaks.
  const std::string body = doubles({1.5, -2.0});
  fixtures::TempDir dir("io");
  test::write_file(dir.file("ok.parquet"),
                   craft(page(data_header(2, 0, body.size(), body.size()), body), 2, 0));
  const auto r = ParquetReader::open(dir.file("ok.parquet"));
  const Table t = r.read_row_group(0);
  EXPECT_EQ(t.columns[0].as<double>(), (std::vector<double>{1.5, -2.0}));
}

// ---- compressed PLAIN pages of DOUBLE values, with and without definition levels ----
// (read both as a Column and as a DoubleChunk: level prefixes of every layout, NULLs,
// v1 and v2 pages, several pages to a chunk.)

std::string zstd(const std::string& body) {
  std::string out;
  compress(Codec::zstd, std::span(reinterpret_cast<const std::uint8_t*>(body.data()), body.size()),
           out, 3);
  return out;
}

// `n` values from `first` on, step 0.5.
std::vector<double> ramp(double first, std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = first + 0.5 * static_cast<double>(i);
  return v;
}

std::string bytes_of(const std::vector<double>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * 8);
}

// A zstd v1 data page of an OPTIONAL column: `levels` (RLE/bit-packed, without the
// length prefix), then `values`, then `tail` (bytes a reader must ignore).
std::string v1_page(std::int32_t n, const std::string& levels, const std::string& values,
                    const std::string& tail = {}) {
  const std::string body = le32(static_cast<std::uint32_t>(levels.size())) + levels + values + tail;
  const std::string packed = zstd(body);
  return page(data_header(n, 0, packed.size(), body.size()), packed);
}

// n levels of 1 (present) as one RLE run: varint(n << 1), the level byte.
std::string present_run(std::uint32_t n) {
  std::string s;
  for (std::uint64_t h = std::uint64_t{n} << 1;; h >>= 7) {
    s.push_back(static_cast<char>((h & 0x7f) | (h >= 0x80 ? 0x80 : 0)));
    if (h < 0x80) break;
  }
  return s + '\x01';
}

// The file read both ways: as a Column (read_row_group) and as a DoubleChunk, which
// is decoded into storage of its own. Returns the values
// and validity of each.
struct ReadBoth {
  std::vector<double> column, chunk;
  std::vector<std::uint8_t> column_valid, chunk_valid;
};
ReadBoth read_both(const std::string& bytes) {
  fixtures::TempDir dir("io");
  const std::string path = dir.file("x.parquet");
  test::write_file(path, bytes);
  const auto r = ParquetReader::open(path);
  ReadBoth out;
  const Table t = r.read_row_group(0);
  out.column = t.columns[0].as<double>();
  out.column_valid = t.columns[0].validity;
  r.reserve_workers(1);
  DoubleChunk c;
  for (int again = 0; again < 2; ++again) {  // the second read reuses the storage
    r.read_double_chunk(0, 0, c, 0);
    out.chunk.assign(c.values(), c.values() + c.size());
    out.chunk_valid = c.validity();
  }
  return out;
}

void expect_same_doubles(const std::vector<double>& got, const std::vector<double>& want,
                         const char* what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < want.size(); ++i) {
    if (std::isnan(want[i])) {
      EXPECT_TRUE(std::isnan(got[i])) << what << " row " << i;
    } else {
      EXPECT_EQ(got[i], want[i]) << what << " row " << i;
    }
  }
}

TEST(CompressedPages, OptionalV1PagesKeepTheRowsBeforeThem) {
  // Three pages, 5 + 300 + 7 values, every one present: the rows of each page
  // follow those of the page before. 5 and 7 present levels are bit-packed by rle_encode (the same size as
  // a run), 300 are one run.
  std::string pages;
  std::vector<double> want;
  std::size_t at = 0;
  for (const std::uint32_t n : {5U, 300U, 7U}) {
    const std::vector<double> v = ramp(1000.0 * static_cast<double>(at), n);
    std::string levels;
    rle_encode(std::vector<std::uint32_t>(n, 1), 1, levels);
    pages += v1_page(static_cast<std::int32_t>(n), levels, bytes_of(v));
    want.insert(want.end(), v.begin(), v.end());
    at += n;
  }
  const ReadBoth got =
      read_both(craft(pages, static_cast<std::int64_t>(at), static_cast<int>(Codec::zstd), false,
                      PhysicalType::float64, true));
  expect_same_doubles(got.column, want, "column");
  expect_same_doubles(got.chunk, want, "chunk");
  EXPECT_TRUE(got.column_valid.empty());
  EXPECT_TRUE(got.chunk_valid.empty());
}

TEST(CompressedPages, LevelsLaidOutOtherwise) {
  // Both pages have exactly the size of 8 present values behind one RLE run
  // (4 + 2 + 64 bytes), but hold a NULL in row 0:
  //  (a) levels of 10 bytes (bit-packed, then 8 bytes of padding inside their length),
  //      7 values;
  //  (b) levels of 2 bytes, bit-packed with a 0 first, 7 values and 8
  //      bytes after them.
  const std::string packed_null_first = std::string("\x03", 1) + '\xfe';
  const std::vector<double> seven = ramp(-3.0, 7);
  std::vector<double> want{std::nan("")};
  want.insert(want.end(), seven.begin(), seven.end());
  const std::string pad(8, '\x5a');
  for (const std::string& p : {v1_page(8, packed_null_first + pad, bytes_of(seven)),
                               v1_page(8, packed_null_first, bytes_of(seven), pad)}) {
    const ReadBoth got =
        read_both(craft(p, 8, static_cast<int>(Codec::zstd), false, PhysicalType::float64, true));
    const std::vector<std::uint8_t> valid{0, 1, 1, 1, 1, 1, 1, 1};
    expect_same_doubles(got.column, want, "column");
    expect_same_doubles(got.chunk, want, "chunk");
    EXPECT_EQ(got.column_valid, valid);
    EXPECT_EQ(got.chunk_valid, valid);
  }
}

TEST(CompressedPages, V2AndRequiredPages) {
  // A v2 page keeps its levels outside the compressed values; a REQUIRED column has
  // none.
  const std::vector<double> a = ramp(0.25, 40), b = ramp(99.0, 9);
  std::vector<double> want = a;
  want.insert(want.end(), b.begin(), b.end());
  std::string v2;
  for (const auto* v : {&a, &b}) {
    const std::string levels = present_run(static_cast<std::uint32_t>(v->size()));
    const std::string packed = zstd(bytes_of(*v));
    PageHeader h;
    h.type = static_cast<int>(PageType::data_page_v2);
    h.uncompressed_page_size = static_cast<std::int32_t>(levels.size() + v->size() * 8);
    h.compressed_page_size = static_cast<std::int32_t>(levels.size() + packed.size());
    DataPageHeaderV2 d;
    d.num_values = d.num_rows = static_cast<std::int32_t>(v->size());
    d.definition_levels_byte_length = static_cast<std::int32_t>(levels.size());
    h.data_v2 = d;
    v2 += page(h, levels + packed);
  }
  const ReadBoth got2 =
      read_both(craft(v2, 49, static_cast<int>(Codec::zstd), false, PhysicalType::float64, true));
  expect_same_doubles(got2.column, want, "v2 column");
  expect_same_doubles(got2.chunk, want, "v2 chunk");

  std::string required;
  for (const auto* v : {&a, &b}) {
    const std::string packed = zstd(bytes_of(*v));
    required += page(
        data_header(static_cast<std::int32_t>(v->size()), 0, packed.size(), v->size() * 8), packed);
  }
  const ReadBoth got1 = read_both(craft(required, 49, static_cast<int>(Codec::zstd)));
  expect_same_doubles(got1.column, want, "required column");
  expect_same_doubles(got1.chunk, want, "required chunk");
}

// ---- large multi-page zstd chunks (over 600 kB) through read_double_chunk ----

std::vector<double> random_doubles(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  return v;
}

TEST(LargeZstdChunks, RequiredPagesOfEveryCompressibility) {
  // A compressible first page before four random (incompressible) ones and a
  // compressible last one: zstd's compressed and raw blocks.
  std::string pages;
  std::vector<double> want;
  for (const auto& v : {ramp(0.0, 20000), random_doubles(20000, 1), random_doubles(20000, 2),
                        random_doubles(20000, 3), random_doubles(20000, 4), ramp(7.0, 5000)}) {
    const std::string packed = zstd(bytes_of(v));
    pages += page(data_header(static_cast<std::int32_t>(v.size()), 0, packed.size(), v.size() * 8),
                  packed);
    want.insert(want.end(), v.begin(), v.end());
  }
  ASSERT_GT(pages.size(), std::size_t{600} << 10);
  const ReadBoth got = read_both(
      craft(pages, static_cast<std::int64_t>(want.size()), static_cast<int>(Codec::zstd)));
  expect_same_doubles(got.column, want, "column");
  expect_same_doubles(got.chunk, want, "chunk");
}

TEST(LargeZstdChunks, OneLargePage) {
  const std::vector<double> want = random_doubles(90000, 5);
  const std::string packed = zstd(bytes_of(want));
  const std::string one = page(data_header(90000, 0, packed.size(), want.size() * 8), packed);
  const ReadBoth got = read_both(craft(one, 90000, static_cast<int>(Codec::zstd)));
  expect_same_doubles(got.column, want, "column");
  expect_same_doubles(got.chunk, want, "chunk");
}

TEST(LargeZstdChunks, OptionalV2PagesCompressedOrNot) {
  // v2 pages of an OPTIONAL column: their levels precede the compressed values; the
  // middle page is not compressed (is_compressed false).
  const std::vector<std::vector<double>> parts{random_doubles(30000, 6), random_doubles(20000, 7),
                                               random_doubles(30000, 8)};
  std::string v2;
  std::vector<double> want;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const std::vector<double>& v = parts[k];
    const bool compressed = k != 1;
    const std::string levels = present_run(static_cast<std::uint32_t>(v.size()));
    const std::string values = compressed ? zstd(bytes_of(v)) : bytes_of(v);
    PageHeader h;
    h.type = static_cast<int>(PageType::data_page_v2);
    h.uncompressed_page_size = static_cast<std::int32_t>(levels.size() + v.size() * 8);
    h.compressed_page_size = static_cast<std::int32_t>(levels.size() + values.size());
    DataPageHeaderV2 d;
    d.num_values = d.num_rows = static_cast<std::int32_t>(v.size());
    d.definition_levels_byte_length = static_cast<std::int32_t>(levels.size());
    d.is_compressed = compressed;
    h.data_v2 = d;
    v2 += page(h, levels + values);
    want.insert(want.end(), v.begin(), v.end());
  }
  const ReadBoth got =
      read_both(craft(v2, static_cast<std::int64_t>(want.size()), static_cast<int>(Codec::zstd),
                      false, PhysicalType::float64, true));
  expect_same_doubles(got.column, want, "column");
  expect_same_doubles(got.chunk, want, "chunk");
  EXPECT_TRUE(got.chunk_valid.empty());
}

TEST(LargeZstdChunks, OptionalV1PagesWithNulls) {
  // v1 pages of an OPTIONAL column; the second holds NULLs (bit-packed levels).
  std::string pages;
  std::vector<double> want;
  std::vector<std::uint8_t> valid;
  for (int k = 0; k < 3; ++k) {
    const std::vector<double> v = random_doubles(30000, 10 + static_cast<std::uint64_t>(k));
    std::vector<std::uint32_t> lv(v.size(), 1);
    std::vector<double> present;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (k == 1 && i % 97 == 3) lv[i] = 0;
      if (lv[i] != 0) present.push_back(v[i]);
      want.push_back(lv[i] != 0 ? v[i] : std::nan(""));
      valid.push_back(static_cast<std::uint8_t>(lv[i]));
    }
    std::string levels;
    rle_encode(lv, 1, levels);
    pages += v1_page(static_cast<std::int32_t>(v.size()), levels, bytes_of(present));
  }
  const ReadBoth got =
      read_both(craft(pages, static_cast<std::int64_t>(want.size()), static_cast<int>(Codec::zstd),
                      false, PhysicalType::float64, true));
  expect_same_doubles(got.column, want, "column");
  expect_same_doubles(got.chunk, want, "chunk");
  EXPECT_EQ(got.column_valid, valid);
  EXPECT_EQ(got.chunk_valid, valid);
}

TEST(BadInput, TruncatedFiles) {
  const std::string good = test::read_file(fixture("flat_zstd.parquet"));
  for (const std::size_t keep : {std::size_t{0}, std::size_t{3}, std::size_t{11}, std::size_t{100},
                                 good.size() / 2, good.size() - 1, good.size() - 9}) {
    const Diagnostic d = read_error(good.substr(0, keep));
    EXPECT_TRUE(d.code == "parquet-truncated" || d.code == "parquet-bad-magic")
        << keep << ": " << d.code;
    EXPECT_TRUE(d.span.byte_offset.has_value());
  }
}

TEST(BadInput, WrongMagic) {
  std::string bytes = test::read_file(fixture("one_row.parquet"));
  bytes.replace(0, 4, "PAR2");
  const Diagnostic d = read_error(bytes);
  EXPECT_EQ(d.code, "parquet-bad-magic");
  EXPECT_EQ(d.span.byte_offset, 0u);
  EXPECT_EQ(read_error("this is a CSV file, not Parquet\n").code, "parquet-bad-magic");
}

TEST(BadInput, FooterLengthPastTheFile) {
  std::string bytes = test::read_file(fixture("one_row.parquet"));
  const std::uint32_t huge = 0x7fffffff;
  std::memcpy(bytes.data() + bytes.size() - 8, &huge, 4);
  const Diagnostic d = read_error(bytes);
  EXPECT_EQ(d.code, "parquet-footer-out-of-bounds");
  EXPECT_EQ(d.span.byte_offset, bytes.size() - 8);
}

TEST(BadInput, CorruptThrift) {
  std::string bytes = test::read_file(fixture("one_row.parquet"));
  std::uint32_t len;
  std::memcpy(&len, bytes.data() + bytes.size() - 8, 4);
  const std::size_t footer = bytes.size() - 8 - len;
  std::string garbage = bytes;
  std::memset(garbage.data() + footer, 0xff, len);
  const Diagnostic d = read_error(garbage);
  EXPECT_EQ(d.code, "parquet-corrupt-thrift");
  ASSERT_TRUE(d.span.byte_offset.has_value());
  EXPECT_GE(*d.span.byte_offset, footer);
  EXPECT_LE(*d.span.byte_offset, footer + len);

  // Random damage anywhere in the footer: an error or (if harmless) success, never a crash.
  std::mt19937 rng(7);
  fixtures::TempDir dir("io");
  const std::string path = dir.file("flip.parquet");
  for (int trial = 0; trial < 300; ++trial) {
    std::string b = bytes;
    for (int k = 0; k < 3; ++k) {
      b[footer + rng() % len] = static_cast<char>(rng());
    }
    test::write_file(path, b);
    try {
      const auto r = ParquetReader::open(path);
      for (std::size_t g = 0; g < r.num_row_groups(); ++g) (void)r.read_row_group(g);
    } catch (const InputError& e) {
      EXPECT_TRUE(e.diagnostics().items().front().code.starts_with("parquet-"));
    }
  }
}

// ---- column chunks parsed on first use (footer.hpp) ----
// At open the footer's ColumnChunk structs are only skipped; each is parsed when it is
// first used. What a parse of the whole footer at open would find must still be
// found, with the same code, message and offset: structural damage and a missing
// meta_data at open, the rest when the chunk is read.

// Two REQUIRED DOUBLE columns x and y in two row groups of two rows; all four chunks
// are the same page, {1.5, -2.5}.
std::string two_columns() {
  const std::string body = doubles({1.5, -2.5});
  const std::string pages = page(data_header(2, 0, body.size(), body.size()), body);
  FileMetaData m = craft_meta(pages, 2, 0);
  m.schema[0].num_children = 2;
  m.schema.push_back(m.schema[1]);
  m.schema[2].name = "y";
  ColumnChunk y = m.row_groups[0].columns[0];
  y.meta_data->path_in_schema = {"y"};
  m.row_groups[0].columns.push_back(y);
  m.row_groups.push_back(m.row_groups[0]);
  m.num_rows = 4;
  return parquet_file(pages, m);
}

// Where the footer of a file image starts, and where chunk (group, column) lies in it.
std::size_t footer_at(const std::string& file) {
  std::uint32_t len;
  std::memcpy(&len, file.data() + file.size() - 8, 4);
  return file.size() - 8 - len;
}
ChunkSpan chunk_span(const std::string& file, std::size_t group, std::size_t column) {
  const std::size_t at = footer_at(file);
  CompactReader r({reinterpret_cast<const std::uint8_t*>(file.data()) + at, file.size() - 8 - at},
                  "x", 0, "file footer");
  return read_file_metadata_deferred(r).chunks.at(group).at(column);
}

// The error a parse of the whole footer gives: what opening the file raised before.
Diagnostic whole_footer_error(const std::string& file, const std::string& path) {
  const std::size_t at = footer_at(file);
  CompactReader r({reinterpret_cast<const std::uint8_t*>(file.data()) + at, file.size() - 8 - at},
                  path, at, "file footer");
  return test::expect_input_error([&] { (void)read_file_metadata(r); });
}

TEST(BadInput, CorruptChunkOfAnUnreadColumnFailsOnlyWhenRead) {
  // y's chunk in row group 1: file_offset (field 2) an i32 instead of an i64. Well-formed
  // Thrift, so the file opens and everything else reads; y of row group 1 fails with the
  // error that a parse of the whole footer at open would raise.
  std::string bytes = two_columns();
  const std::size_t at = footer_at(bytes) + chunk_span(bytes, 1, 1).offset;
  ASSERT_EQ(bytes[at], '\x26');  // delta 2, i64
  bytes[at] = '\x25';            // delta 2, i32
  fixtures::TempDir dir("io");
  const std::string path = dir.file("y.parquet");
  test::write_file(path, bytes);
  const Diagnostic want = whole_footer_error(bytes, path);
  EXPECT_EQ(want.code, "parquet-corrupt-thrift");
  EXPECT_EQ(want.span.byte_offset, at + 1);

  const auto r = ParquetReader::open(path);
  const std::vector<std::size_t> x{0}, y{1};
  for (std::size_t g = 0; g < 2; ++g) {
    EXPECT_EQ(r.read_row_group(g, x).columns[0].as<double>(), (std::vector<double>{1.5, -2.5}));
  }
  EXPECT_EQ(r.read_row_group(0, y).columns[0].as<double>(), (std::vector<double>{1.5, -2.5}));
  test::expect_same_diagnostic(test::expect_input_error([&] { (void)r.read_row_group(1, y); }),
                               want);
  test::expect_same_diagnostic(test::expect_input_error([&] { (void)r.chunk(1, 1); }), want);
  r.reserve_workers(1);
  DoubleChunk c;
  test::expect_same_diagnostic(test::expect_input_error([&] { r.read_double_chunk(1, 1, c, 0); }),
                               want);
  // Through `screen inspect` (which reads every chunk) the same error reaches the user.
  const Diagnostic cli = read_error(bytes);  // (a file of its own name)
  EXPECT_EQ(cli.code, want.code);
  EXPECT_EQ(cli.message, want.message);
  EXPECT_EQ(cli.span.byte_offset, want.span.byte_offset);
}

TEST(BadInput, ChunkWithoutMetadataStillFailsAtOpen) {
  // y's chunk in row group 1 with its meta_data renumbered field 4 (skipped by readers).
  std::string bytes = two_columns();
  const ChunkSpan span = chunk_span(bytes, 1, 1);
  const std::size_t at = bytes.find('\x1c', footer_at(bytes) + span.offset);  // delta 1, struct
  ASSERT_LT(at, footer_at(bytes) + span.offset + span.size);
  bytes[at] = '\x2c';
  fixtures::TempDir dir("io");
  const std::string path = dir.file("y.parquet");
  test::write_file(path, bytes);
  const Diagnostic d = test::expect_input_error([&] { (void)ParquetReader::open(path); });
  EXPECT_EQ(d.code, "parquet-corrupt-metadata");
  EXPECT_EQ(d.message, "column 'y' of row group 1 has no metadata");
  EXPECT_EQ(d.span.file, path);
}

TEST(BadInput, StructurallyCorruptChunkStillFailsAtOpen) {
  // A field of an unknown wire type (13) in y's chunk of row group 1, and the footer cut
  // short inside that chunk: open fails, with the whole parse's error.
  const std::string good = two_columns();
  const std::size_t at = footer_at(good) + chunk_span(good, 1, 1).offset;
  std::string unknown = good;
  unknown[at] = '\x2d';
  std::string cut = good.substr(0, at + 6);
  const std::string tail = good.substr(good.size() - 8);
  cut += tail;
  const auto len = static_cast<std::uint32_t>(at + 6 - footer_at(good));
  std::memcpy(cut.data() + cut.size() - 8, &len, 4);
  for (const std::string* b : {&unknown, &cut}) {
    fixtures::TempDir dir("io");
    const std::string path = dir.file("y.parquet");
    test::write_file(path, *b);
    const Diagnostic want = whole_footer_error(*b, path);
    EXPECT_EQ(want.code, "parquet-corrupt-thrift");
    test::expect_same_diagnostic(test::expect_input_error([&] { (void)ParquetReader::open(path); }),
                                 want);
  }
}

TEST(BadInput, PageClaimingGigabytes) {
  const std::string body = doubles({1.0, 2.0});
  // Uncompressed: the sizes must agree; zstd: 16 bytes cannot honestly become 2 GB.
  Diagnostic d = read_error(craft(page(data_header(2, 0, body.size(), 0x7ffffff0), body), 2, 0));
  EXPECT_EQ(d.code, "parquet-page-too-large");
  EXPECT_EQ(d.span.byte_offset, 4u);
  d = read_error(craft(page(data_header(2, 0, body.size(), 0x7ffffff0), body), 2, 6));
  EXPECT_EQ(d.code, "parquet-page-too-large");
  // A page longer than its chunk.
  PageHeader h = data_header(2, 0, 1 << 30, body.size());
  d = read_error(craft(page(h, body), 2, 0));
  EXPECT_EQ(d.code, "parquet-page-out-of-bounds");
  // A row group claiming 2^40 rows: refused before the value vector is sized.
  d = read_error(
      craft(page(data_header(2, 0, body.size(), body.size()), body), std::int64_t{1} << 40, 0));
  EXPECT_EQ(d.code, "parquet-too-large");
}

TEST(BadInput, BadCompressedData) {
  const std::string junk = "\x13\x37 this is not compressed at all \xfe\xed\xfa\xce";
  for (const Codec c : {Codec::snappy, Codec::gzip, Codec::zstd, Codec::lz4_raw, Codec::brotli}) {
    const Diagnostic d =
        read_error(craft(page(data_header(2, 0, junk.size(), 16), junk), 2, static_cast<int>(c)));
    EXPECT_EQ(d.code, "parquet-bad-compressed-data") << codec_name(static_cast<int>(c));
    EXPECT_EQ(d.span.byte_offset, 4u);
  }
}

TEST(BadInput, DictionaryIndexOutOfRange) {
  PageHeader dh;
  dh.type = static_cast<int>(PageType::dictionary_page);
  const std::string dict = doubles({10.0, 20.0});
  dh.uncompressed_page_size = dh.compressed_page_size = static_cast<std::int32_t>(dict.size());
  dh.dictionary = DictionaryPageHeader{2, 0};
  std::string idx(1, '\x03');                        // bit width 3
  const std::vector<std::uint32_t> values{0, 1, 5};  // 5 is not in the dictionary
  rle_encode(values, 3, idx);
  const std::string first = page(dh, dict);
  const std::string pages = first + page(data_header(3, 8, idx.size(), idx.size()), idx);
  const Diagnostic d = read_error(craft(pages, 3, 0, true));
  EXPECT_EQ(d.code, "parquet-dictionary-index");
  EXPECT_EQ(d.span.byte_offset, 4 + first.size());

  // Without the bad index the same layout reads (the control).
  std::string ok(1, '\x03');
  const std::vector<std::uint32_t> good{0, 1, 1};
  rle_encode(good, 3, ok);
  fixtures::TempDir dir("io");
  test::write_file(dir.file("ok.parquet"),
                   craft(first + page(data_header(3, 8, ok.size(), ok.size()), ok), 3, 0, true));
  const Table t = ParquetReader::open(dir.file("ok.parquet")).read_row_group(0);
  EXPECT_EQ(t.columns[0].as<double>(), (std::vector<double>{10.0, 20.0, 20.0}));
}

TEST(BadInput, MissingDictionaryAndUnsupportedEncoding) {
  std::string idx(1, '\x01');
  const std::vector<std::uint32_t> v{0, 0};
  rle_encode(v, 1, idx);
  EXPECT_EQ(read_error(craft(page(data_header(2, 8, idx.size(), idx.size()), idx), 2, 0)).code,
            "parquet-missing-dictionary");
  const std::string body = doubles({1.0, 2.0});
  EXPECT_EQ(read_error(craft(page(data_header(2, 7, body.size(), body.size()), body), 2, 0)).code,
            "parquet-unsupported-encoding");
}

TEST(BadInput, ValuesShortOfTheRowCount) {
  const std::string body = doubles({1.0, 2.0});
  // The footer says 5 rows, the only page holds 2: the chunk ends early.
  EXPECT_EQ(read_error(craft(page(data_header(2, 0, body.size(), body.size()), body), 5, 0)).code,
            "parquet-truncated");
  // A page whose values need more bytes than it has.
  EXPECT_EQ(read_error(craft(page(data_header(9, 0, body.size(), body.size()), body), 9, 0)).code,
            "parquet-corrupt-page");
}

TEST(BadInput, UnsupportedColumnsAreListedAndRefusedOnlyWhenAsked) {
  // Schema: root { optional group g { optional int32 x }, required double y,
  // required int96 t }. Only y has real pages; the others are never read unless asked.
  const std::string body = doubles({4.0, 5.0});
  const std::string pages = page(data_header(2, 0, body.size(), body.size()), body);
  std::string file = "PAR1" + pages;
  FileMetaData m;
  m.version = 1;
  SchemaElement root, g, x, y, t;
  root.name = "schema";
  root.num_children = 3;
  g.name = "g";
  g.num_children = 1;
  g.repetition = 1;
  x.name = "x";
  x.type = 1;
  x.repetition = 1;
  y.name = "y";
  y.type = 5;
  y.repetition = 0;
  t.name = "t";
  t.type = 3;
  t.repetition = 0;
  m.schema = {root, g, x, y, t};
  m.num_rows = 2;
  RowGroup rg;
  rg.num_rows = 2;
  for (const auto& [name, type] : {std::pair{"x", 1}, std::pair{"y", 5}, std::pair{"t", 3}}) {
    ColumnChunk cc;
    ColumnMetaData cm;
    cm.type = type;
    cm.encodings = {0};
    cm.path_in_schema = {name};
    cm.num_values = 2;
    cm.data_page_offset = 4;
    cm.total_compressed_size = cm.total_uncompressed_size = static_cast<std::int64_t>(pages.size());
    Statistics st;
    st.null_count = 1;
    cm.statistics = st;
    cc.meta_data = cm;
    rg.columns.push_back(cc);
  }
  m.row_groups = {rg};
  CompactWriter w;
  write_file_metadata(w, m);
  const auto len = static_cast<std::uint32_t>(w.bytes().size());
  file += w.bytes();
  file.append(reinterpret_cast<const char*>(&len), 4);
  file += "PAR1";
  fixtures::TempDir dir("io");
  const std::string path = dir.file("nested.parquet");
  test::write_file(path, file);

  const auto r = ParquetReader::open(path);
  ASSERT_EQ(r.schema().size(), 3u);
  EXPECT_EQ(r.schema()[0].name, "g.x");
  EXPECT_EQ(r.schema()[0].value_type, ValueType::unsupported);
  EXPECT_EQ(r.schema()[0].unsupported_reason, "nested");
  EXPECT_EQ(r.schema()[2].value_type, ValueType::unsupported);
  const Table all = r.read_row_group(0);  // the supported ones
  ASSERT_EQ(all.columns.size(), 1u);
  EXPECT_EQ(all.columns[0].as<double>(), (std::vector<double>{4.0, 5.0}));
  const std::vector<std::size_t> ask{0};
  const Diagnostic d = test::expect_input_error([&] { (void)r.read_row_group(0, ask); });
  EXPECT_EQ(d.code, "parquet-unsupported-column");
  EXPECT_NE(d.message.find("g.x"), std::string::npos);
  // `inspect` lists the unread columns without counts (their statistics say 1 NULL of
  // 2 values, which a count line would present as data), and counts y.
  const auto text = fixtures::run_screen({"inspect", path});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_EQ(text.out.find("count 1, nulls 1"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("count 2, nulls 0"), std::string::npos) << text.out;
  const auto json = fixtures::run_screen({"inspect", path, "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_TRUE(j["columns"][0]["count"].is_null());
  EXPECT_TRUE(j["columns"][2]["null_count"].is_null());
  EXPECT_EQ(j["columns"][1]["count"], 2);
}

TEST(BadInput, SchemaNestedTooDeeply) {
  FileMetaData m;
  m.version = 1;
  SchemaElement root;
  root.name = "schema";
  root.num_children = 1;
  m.schema.push_back(root);
  for (int d = 0; d < 200; ++d) {
    SchemaElement g;
    g.name = "g";
    g.num_children = 1;
    g.repetition = 1;
    m.schema.push_back(g);
  }
  SchemaElement leaf;
  leaf.name = "x";
  leaf.type = 5;
  leaf.repetition = 1;
  m.schema.push_back(leaf);
  CompactWriter w;
  write_file_metadata(w, m);
  const auto len = static_cast<std::uint32_t>(w.bytes().size());
  std::string file = "PAR1" + w.bytes();
  file.append(reinterpret_cast<const char*>(&len), 4);
  file += "PAR1";
  EXPECT_EQ(read_error(file).code, "parquet-corrupt-metadata");
}

TEST(BadInput, DeltaByteArrayBombIsBounded) {
  // Each string repeats the whole previous one plus one byte: 4 kB of input would
  // spell n^2/2 = 2 GB of strings for n = 64 Ki. Refused at the reader's limit.
  const std::uint32_t n = 1 << 16;
  const auto uleb = [](std::string& s, std::uint64_t v) {
    while (v >= 0x80) {
      s.push_back(static_cast<char>((v & 0x7f) | 0x80));
      v >>= 7;
    }
    s.push_back(static_cast<char>(v));
  };
  // DELTA_BINARY_PACKED of a constant-step sequence: every miniblock has width 0.
  const auto dbp = [&](std::int64_t first, std::int64_t step) {
    std::string s;
    uleb(s, 128);
    uleb(s, 4);
    uleb(s, n);
    uleb(s, static_cast<std::uint64_t>((first << 1) ^ (first >> 63)));
    for (std::uint32_t left = n - 1; left > 0; left -= std::min<std::uint32_t>(left, 128)) {
      uleb(s, static_cast<std::uint64_t>((step << 1) ^ (step >> 63)));
      s += std::string(4, '\0');
    }
    return s;
  };
  const std::string body = dbp(0, 1) + dbp(1, 0) + std::string(n, 'a');
  const std::string file =
      craft(page(data_header(static_cast<std::int32_t>(n), 7, body.size(), body.size()), body), n,
            0, false, PhysicalType::byte_array);
  ReaderOptions small;
  small.max_chunk_bytes = 8 << 20;
  const Diagnostic d = read_error(file, small, false);
  EXPECT_EQ(d.code, "parquet-corrupt-page");
  EXPECT_NE(d.message.find("exceed"), std::string::npos) << d.message;
}

TEST(BadInput, EveryInputThatEverCrashedTheFuzzer) {
  // tests/data/parquet/crashes/ keeps every input libFuzzer found; each must now be a
  // clean InputError or a successful read. A missing or empty folder fails: a replay of
  // nothing would pass whatever the reader does.
  const std::string dir = std::string(MOUNTSCREEN_TEST_DATA_DIR) + "/parquet/crashes";
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir << " is missing";
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename().string().starts_with(".")) continue;
    const std::string bytes = test::read_file(e.path().string());
    try {
      (void)read_parquet_bytes(
          std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                        bytes.size()),
          e.path().string(), ReaderOptions{std::uint64_t{64} << 20});
    } catch (const InputError& err) {
      EXPECT_TRUE(err.diagnostics().items().front().code.starts_with("parquet-")) << e.path();
    }
    ++n;
  }
  EXPECT_GE(n, 1u) << dir << " holds no input";
  SUCCEED() << n << " crash inputs replayed";
}

}  // namespace
}  // namespace mountscreen::io::parquet
