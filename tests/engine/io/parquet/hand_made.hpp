// Parquet files assembled by hand, for the reader's tests: pages and footers put
// together with our own Thrift writer and encoders, so that a test can build a layout
// our ParquetWriter never writes (v2 pages, RLE booleans, column chunk metadata, …)
// or break exactly one thing in one.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/io/parquet/codec.hpp"
#include "engine/io/parquet/encoding.hpp"
#include "engine/io/parquet/metadata.hpp"
#include "engine/io/parquet/thrift.hpp"

namespace mountscreen::io::parquet::hand {

inline std::string le32(std::uint32_t v) {
  return std::string(reinterpret_cast<const char*>(&v), 4);
}

// A page: its header, then `body` (already compressed, if it is).
inline std::string page(const PageHeader& h, const std::string& body) {
  CompactWriter w;
  write_page_header(w, h);
  return w.bytes() + body;
}

// "PAR1", the serialised `pages`, then the footer `m`, its length and "PAR1".
inline std::string parquet_file(const std::string& pages, const FileMetaData& m) {
  CompactWriter w;
  write_file_metadata(w, m);
  const auto len = static_cast<std::uint32_t>(w.bytes().size());
  return "PAR1" + pages + w.bytes() + le32(len) + "PAR1";
}

// `bytes` compressed with `codec` (UNCOMPRESSED, SNAPPY or ZSTD: what compress() writes).
inline std::string compressed(Codec codec, const std::string& bytes) {
  std::string out;
  compress(codec, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), out,
           3);
  return out;
}

// The RLE/bit-packing hybrid of `values` at `bit_width`, without a length prefix.
inline std::string hybrid(const std::vector<std::uint32_t>& values, int bit_width) {
  std::string out;
  rle_encode(values, bit_width, out);
  return out;
}

// ---- files of several columns and row groups ----

struct HandColumn {
  std::string name;
  PhysicalType type = PhysicalType::int32;
  bool optional = true;
};

// One column chunk: its pages, already serialised, and what the footer says of it.
struct HandChunk {
  std::string dictionary_page;  // header and body; empty: none
  std::string data_pages;       // headers and bodies
  Codec codec = Codec::uncompressed;
  std::vector<int> encodings;
  std::vector<KeyValue> key_value_metadata;
  std::optional<std::int64_t> null_count;
  // Written as 0, as writers do for a chunk whose only page is its dictionary.
  bool no_data_page_offset = false;
};

// A chunk of `data_pages` (no dictionary page) with `codec` and `encodings`.
inline HandChunk chunk(std::string data_pages, Codec codec, std::vector<int> encodings) {
  HandChunk c;
  c.data_pages = std::move(data_pages);
  c.codec = codec;
  c.encodings = std::move(encodings);
  return c;
}

struct HandRowGroup {
  std::int64_t rows = 0;
  std::vector<HandChunk> chunks;  // one per column
};

// Row groups one after another, each chunk's dictionary page before its data pages;
// a flat schema of `columns` (root "schema").
inline std::string hand_made_file(const std::vector<HandColumn>& columns,
                                  const std::vector<HandRowGroup>& groups,
                                  const std::string& created_by = "mountscreen tests") {
  FileMetaData m;
  m.version = 2;
  m.created_by = created_by;
  SchemaElement root;
  root.name = "schema";
  root.num_children = static_cast<int>(columns.size());
  m.schema.push_back(root);
  for (const HandColumn& c : columns) {
    SchemaElement e;
    e.name = c.name;
    e.type = static_cast<int>(c.type);
    e.repetition = c.optional ? 1 : 0;
    m.schema.push_back(e);
  }
  std::string pages;
  for (const HandRowGroup& g : groups) {
    RowGroup rg;
    rg.num_rows = g.rows;
    m.num_rows += g.rows;
    for (std::size_t k = 0; k < columns.size(); ++k) {
      const HandChunk& h = g.chunks.at(k);
      const auto at = static_cast<std::int64_t>(4 + pages.size());
      ColumnMetaData cm;
      cm.type = static_cast<int>(columns[k].type);
      cm.encodings = h.encodings;
      cm.path_in_schema = {columns[k].name};
      cm.codec = static_cast<int>(h.codec);
      cm.num_values = g.rows;
      cm.total_compressed_size =
          static_cast<std::int64_t>(h.dictionary_page.size() + h.data_pages.size());
      cm.total_uncompressed_size = cm.total_compressed_size;
      cm.key_value_metadata = h.key_value_metadata;
      if (!h.dictionary_page.empty()) cm.dictionary_page_offset = at;
      cm.data_page_offset =
          h.no_data_page_offset ? 0 : at + static_cast<std::int64_t>(h.dictionary_page.size());
      if (h.null_count) {
        Statistics s;
        s.null_count = h.null_count;
        cm.statistics = s;
      }
      ColumnChunk cc;
      cc.file_offset = at;
      cc.meta_data = cm;
      rg.columns.push_back(cc);
      pages += h.dictionary_page + h.data_pages;
    }
    m.row_groups.push_back(rg);
  }
  return parquet_file(pages, m);
}

// A v1 data page of `n` rows: `body` (definition levels with their length, then the
// values) compressed with `codec`.
inline std::string v1_data_page(std::int32_t n, Encoding encoding, const std::string& body,
                                Codec codec = Codec::uncompressed) {
  const std::string packed = compressed(codec, body);
  PageHeader h;
  h.type = static_cast<int>(PageType::data_page);
  h.uncompressed_page_size = static_cast<std::int32_t>(body.size());
  h.compressed_page_size = static_cast<std::int32_t>(packed.size());
  h.data = DataPageHeader{n, static_cast<int>(encoding), 3, 3};
  return page(h, packed);
}

// A v2 data page of `n` rows, `nulls` of them NULL: the level sections as given (not
// compressed), then `values`, compressed with `codec` when `is_compressed`. An empty
// `values` is an empty section, whatever the codec.
inline std::string v2_data_page(std::int32_t n, std::int32_t nulls, Encoding encoding,
                                const std::string& repetition, const std::string& definition,
                                const std::string& values, Codec codec, bool is_compressed = true) {
  const std::string packed = values.empty() || !is_compressed ? values : compressed(codec, values);
  PageHeader h;
  h.type = static_cast<int>(PageType::data_page_v2);
  const std::size_t levels = repetition.size() + definition.size();
  h.uncompressed_page_size = static_cast<std::int32_t>(levels + values.size());
  h.compressed_page_size = static_cast<std::int32_t>(levels + packed.size());
  DataPageHeaderV2 d;
  d.num_values = d.num_rows = n;
  d.num_nulls = nulls;
  d.encoding = static_cast<int>(encoding);
  d.definition_levels_byte_length = static_cast<std::int32_t>(definition.size());
  d.repetition_levels_byte_length = static_cast<std::int32_t>(repetition.size());
  d.is_compressed = is_compressed;
  h.data_v2 = d;
  return page(h, repetition + definition + packed);
}

// A dictionary page of `n` PLAIN values `body`, uncompressed.
inline std::string dictionary_page(std::int32_t n, const std::string& body) {
  PageHeader h;
  h.type = static_cast<int>(PageType::dictionary_page);
  h.uncompressed_page_size = h.compressed_page_size = static_cast<std::int32_t>(body.size());
  h.dictionary = DictionaryPageHeader{n, static_cast<int>(Encoding::plain)};
  return page(h, body);
}

}  // namespace mountscreen::io::parquet::hand
