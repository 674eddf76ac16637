#include "engine/io/parquet/metadata.hpp"

#include <gtest/gtest.h>

namespace mountscreen::io::parquet {
namespace {

TEST(Metadata, FileMetaDataRoundTrip) {
  FileMetaData m;
  m.version = 1;
  SchemaElement root;
  root.name = "schema";
  root.num_children = 2;
  SchemaElement a;
  a.name = "a";
  a.type = 6;
  a.repetition = 1;
  a.converted_type = 0;
  a.logical.kind = LogicalType::Kind::string;
  SchemaElement b;
  b.name = "b";
  b.type = 1;
  b.repetition = 0;
  b.logical = {LogicalType::Kind::integer, 16, false};
  m.schema = {root, a, b};
  m.num_rows = 7;
  RowGroup g;
  g.num_rows = 7;
  for (const char* name : {"a", "b"}) {
    ColumnChunk c;
    c.file_offset = 4;
    ColumnMetaData cm;
    cm.type = 1;
    cm.encodings = {0, 3, 8};
    cm.path_in_schema = {name};
    cm.codec = 6;
    cm.num_values = 7;
    cm.total_compressed_size = 100;
    cm.total_uncompressed_size = 200;
    cm.data_page_offset = 50;
    cm.dictionary_page_offset = 4;
    cm.key_value_metadata = {{"unit", std::string(name) == "a" ? "mm" : ""},
                             {"bare", std::nullopt}};
    Statistics s;
    s.null_count = 2;
    s.min_value = std::string("\x01\x00\x00\x00", 4);
    s.max_value = std::string("\x09\x00\x00\x00", 4);
    cm.statistics = s;
    c.meta_data = cm;
    g.columns.push_back(c);
  }
  m.row_groups = {g};
  m.key_value_metadata = {{"k", "v"}, {"empty", std::nullopt}};
  m.created_by = "test";
  m.has_column_orders = true;
  CompactWriter w;
  write_file_metadata(w, m);
  const std::string bytes = w.bytes();
  CompactReader r({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, "f", 0,
                  "footer");
  const FileMetaData back = read_file_metadata(r);
  EXPECT_EQ(r.position(), bytes.size());
  EXPECT_EQ(back.version, 1);
  ASSERT_EQ(back.schema.size(), 3u);
  EXPECT_EQ(back.schema[1].name, "a");
  EXPECT_EQ(back.schema[1].logical.kind, LogicalType::Kind::string);
  EXPECT_EQ(back.schema[2].logical, (LogicalType{LogicalType::Kind::integer, 16, false}));
  EXPECT_EQ(back.schema[2].repetition, 0);
  EXPECT_EQ(back.num_rows, 7);
  ASSERT_EQ(back.row_groups.size(), 1u);
  const ColumnMetaData& cm = *back.row_groups[0].columns[1].meta_data;
  EXPECT_EQ(cm.encodings, (std::vector<int>{0, 3, 8}));
  EXPECT_EQ(cm.path_in_schema, std::vector<std::string>{"b"});
  EXPECT_EQ(cm.dictionary_page_offset, 4);
  EXPECT_EQ(cm.statistics->null_count, 2);
  EXPECT_EQ(cm.statistics->max_value, std::string("\x09\x00\x00\x00", 4));
  ASSERT_EQ(cm.key_value_metadata.size(), 2u);
  EXPECT_EQ(cm.key_value_metadata[0].value, std::optional<std::string>(""));
  EXPECT_FALSE(cm.key_value_metadata[1].value.has_value());
  EXPECT_EQ(back.row_groups[0].columns[0].meta_data->key_value_metadata[0].value, "mm");
  ASSERT_EQ(back.key_value_metadata.size(), 2u);
  EXPECT_EQ(back.key_value_metadata[0].value, "v");
  EXPECT_FALSE(back.key_value_metadata[1].value.has_value());
  EXPECT_EQ(back.created_by, "test");
  EXPECT_TRUE(back.has_column_orders);
}

TEST(Metadata, ColumnChunkKeyValueMetadata) {
  // A ColumnChunk encoded by hand from the compact protocol: ColumnMetaData field 8
  // is a list of two KeyValue structs, the second without its value (field 2); the
  // data page offset is 0 and the dictionary page offset 4.
  const std::string kv1 = std::string("\x18\x03") + "foo" + "\x18\x03" + "bar" + '\0';
  const std::string kv2 = std::string("\x18\x15") + "thisiskeywithoutvalue" + '\0';
  const std::string bytes =
      std::string("\x26\x08\x1c", 3) +                      // file_offset 4, meta_data
      std::string("\x15\x02\x19\x15\x00", 5) +              // type INT32, encodings [PLAIN]
      std::string("\x19\x18\x01", 3) + "c" +                // path_in_schema ["c"]
      std::string("\x15\x00\x16\x00\x16\x1c\x16\x1c", 8) +  // codec, sizes
      std::string("\x19\x2c", 2) + kv1 + kv2 +              // key_value_metadata
      std::string("\x16\x00\x26\x08\x00\x00", 6);           // offsets 0 and 4, STOPs
  CompactReader r({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, "f", 0,
                  "footer");
  const ColumnChunk c = read_column_chunk(r);
  EXPECT_EQ(r.position(), bytes.size());
  ASSERT_TRUE(c.meta_data.has_value());
  const ColumnMetaData& m = *c.meta_data;
  EXPECT_EQ(m.total_compressed_size, 14);
  ASSERT_EQ(m.key_value_metadata.size(), 2u);
  EXPECT_EQ(m.key_value_metadata[0].key, "foo");
  EXPECT_EQ(m.key_value_metadata[0].value, "bar");
  EXPECT_EQ(m.key_value_metadata[1].key, "thisiskeywithoutvalue");
  EXPECT_FALSE(m.key_value_metadata[1].value.has_value());
  EXPECT_EQ(m.data_page_offset, 0);
  EXPECT_EQ(m.dictionary_page_offset, 4);
}

TEST(Metadata, LogicalTypeBytesPassThrough) {
  // A TIMESTAMP(isAdjustedToUTC=true, unit=NANOS) logical type, as a reader keeps it
  // (raw bytes) and a writer puts it back: the bytes must survive unchanged.
  CompactWriter lt;
  lt.struct_begin();
  lt.field(8, CType::structure);  // TIMESTAMP
  lt.struct_begin();
  lt.field_bool(1, true);         // isAdjustedToUTC
  lt.field(2, CType::structure);  // unit
  lt.struct_begin();
  lt.field(3, CType::structure);  // NANOS
  lt.struct_begin();
  lt.struct_end();
  lt.struct_end();
  lt.struct_end();
  lt.struct_end();
  FileMetaData m;
  SchemaElement root;
  root.name = "schema";
  root.num_children = 1;
  SchemaElement t;
  t.name = "t";
  t.type = 2;
  t.repetition = 1;
  t.logical_bytes = lt.bytes();
  m.schema = {root, t};
  CompactWriter w;
  write_file_metadata(w, m);
  const std::string bytes = w.bytes();
  CompactReader r({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, "f", 0,
                  "footer");
  const FileMetaData back = read_file_metadata(r);
  ASSERT_EQ(back.schema.size(), 2u);
  EXPECT_EQ(back.schema[1].logical.kind, LogicalType::Kind::timestamp);
  EXPECT_EQ(back.schema[1].logical_bytes, lt.bytes());
}

TEST(Metadata, PageHeaderRoundTrip) {
  PageHeader h;
  h.type = 0;
  h.uncompressed_page_size = 1234;
  h.compressed_page_size = 99;
  h.data = DataPageHeader{10, 8, 3, 3};
  CompactWriter w;
  write_page_header(w, h);
  const std::string bytes = w.bytes();
  CompactReader r({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, "f", 0,
                  "page");
  const PageHeader back = read_page_header(r);
  EXPECT_EQ(back.uncompressed_page_size, 1234);
  EXPECT_EQ(back.compressed_page_size, 99);
  ASSERT_TRUE(back.data.has_value());
  EXPECT_EQ(back.data->num_values, 10);
  EXPECT_EQ(back.data->encoding, 8);
  EXPECT_EQ(encoding_name(8), "RLE_DICTIONARY");
  EXPECT_EQ(codec_name(7), "LZ4_RAW");
}

}  // namespace
}  // namespace mountscreen::io::parquet
