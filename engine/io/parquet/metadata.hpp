// The parts of the Parquet footer (FileMetaData) and page headers that a flat reader
// and writer need, with Thrift field ids as in parquet-format's parquet.thrift.
// Fields this code does not use are skipped on reading and not written.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/io/parquet/thrift.hpp"
#include "engine/io/table.hpp"

namespace mountscreen::io::parquet {

// parquet.thrift `Encoding`.
enum class Encoding : int {
  plain = 0,
  plain_dictionary = 2,
  rle = 3,
  bit_packed = 4,
  delta_binary_packed = 5,
  delta_length_byte_array = 6,
  delta_byte_array = 7,
  rle_dictionary = 8,
  byte_stream_split = 9,
};
std::string encoding_name(int e);

// parquet.thrift `CompressionCodec`.
enum class Codec : int {
  uncompressed = 0,
  snappy = 1,
  gzip = 2,
  lzo = 3,
  brotli = 4,
  lz4 = 5,
  zstd = 6,
  lz4_raw = 7,
};
std::string codec_name(int c);

enum class PageType : int { data_page = 0, index_page = 1, dictionary_page = 2, data_page_v2 = 3 };

struct SchemaElement {
  std::optional<int> type;  // PhysicalType, absent for groups
  int type_length = 0;
  std::optional<int> repetition;  // 0 REQUIRED, 1 OPTIONAL, 2 REPEATED
  std::string name;
  int num_children = 0;
  std::optional<int> converted_type;
  std::optional<int> scale, precision, field_id;
  LogicalType logical;
  std::string logical_bytes;  // the LogicalType struct as encoded, when present
};

// Min/max are the PLAIN encoding of one value (strings: the bytes).
struct Statistics {
  std::optional<std::string> max, min;  // deprecated fields 1, 2 (signed order)
  std::optional<std::int64_t> null_count;
  std::optional<std::int64_t> distinct_count;
  std::optional<std::string> max_value, min_value;  // fields 5, 6 (column order)
};

// A key without a value has no value (not an empty one): writers may omit field 2.
struct KeyValue {
  std::string key;
  std::optional<std::string> value;
};

struct ColumnMetaData {
  int type = 0;
  std::vector<int> encodings;
  std::vector<std::string> path_in_schema;
  int codec = 0;
  std::int64_t num_values = 0;
  std::int64_t total_uncompressed_size = 0;
  std::int64_t total_compressed_size = 0;
  std::vector<KeyValue> key_value_metadata;  // field 8: the column chunk's own pairs
  std::int64_t data_page_offset = 0;
  std::optional<std::int64_t> dictionary_page_offset;
  std::optional<Statistics> statistics;
};

struct ColumnChunk {
  std::string file_path;
  std::int64_t file_offset = 0;
  std::optional<ColumnMetaData> meta_data;
};

struct RowGroup {
  std::vector<ColumnChunk> columns;
  std::int64_t total_byte_size = 0;
  std::int64_t num_rows = 0;
};

struct FileMetaData {
  int version = 0;
  std::vector<SchemaElement> schema;
  std::int64_t num_rows = 0;
  std::vector<RowGroup> row_groups;
  std::vector<KeyValue> key_value_metadata;
  std::optional<std::string> created_by;
  bool has_column_orders = false;  // every column's order is TYPE_DEFINED_ORDER
};

struct DataPageHeader {
  std::int32_t num_values = 0;
  int encoding = 0;
  int definition_level_encoding = 3;
  int repetition_level_encoding = 3;
};
struct DictionaryPageHeader {
  std::int32_t num_values = 0;
  int encoding = 0;
};
struct DataPageHeaderV2 {
  std::int32_t num_values = 0, num_nulls = 0, num_rows = 0;
  int encoding = 0;
  std::int32_t definition_levels_byte_length = 0;
  std::int32_t repetition_levels_byte_length = 0;
  bool is_compressed = true;
};
struct PageHeader {
  int type = 0;
  std::int32_t uncompressed_page_size = 0;
  std::int32_t compressed_page_size = 0;
  std::optional<DataPageHeader> data;
  std::optional<DictionaryPageHeader> dictionary;
  std::optional<DataPageHeaderV2> data_v2;
};

// Where one ColumnChunk struct lies in the footer bytes, for a reader that parses it
// later (read_column_chunk on exactly these bytes gives what read_file_metadata would).
struct ChunkSpan {
  std::uint32_t offset = 0;    // from the first byte of the footer reader's data
  std::uint32_t size = 0;      // through the struct's STOP byte
  bool has_meta_data = false;  // field 3 (ColumnMetaData) is present, whatever its wire type
};

// FileMetaData with its column chunks left unparsed: `meta.row_groups[g].columns` is
// empty and `chunks[g]` says where each of them lies instead.
struct DeferredFileMetaData {
  FileMetaData meta;
  std::vector<std::vector<ChunkSpan>> chunks;  // [row group][column chunk]
};

FileMetaData read_file_metadata(CompactReader& r);
// The same, but each ColumnChunk is only skipped: a wide file's footer is mostly
// column chunks, of which a scan reads a few. Skipping still checks the chunk's
// structure (field types, lengths, bounds, nesting), so structurally corrupt bytes
// fail here as in read_file_metadata; what only parsing sees (a known field of the
// wrong wire type, an i32 out of range) is left to read_column_chunk.
DeferredFileMetaData read_file_metadata_deferred(CompactReader& r);
// One ColumnChunk struct, `r` at its first field header (a span's first byte).
ColumnChunk read_column_chunk(CompactReader& r);
PageHeader read_page_header(CompactReader& r);

void write_file_metadata(CompactWriter& w, const FileMetaData& m);
void write_page_header(CompactWriter& w, const PageHeader& h);

}  // namespace mountscreen::io::parquet
