#include "engine/io/parquet/metadata.hpp"

#include <fmt/format.h>
#include <algorithm>

namespace mountscreen::io::parquet {

std::string encoding_name(int e) {
  switch (e) {
    case 0:
      return "PLAIN";
    case 1:
      return "GROUP_VAR_INT";
    case 2:
      return "PLAIN_DICTIONARY";
    case 3:
      return "RLE";
    case 4:
      return "BIT_PACKED";
    case 5:
      return "DELTA_BINARY_PACKED";
    case 6:
      return "DELTA_LENGTH_BYTE_ARRAY";
    case 7:
      return "DELTA_BYTE_ARRAY";
    case 8:
      return "RLE_DICTIONARY";
    case 9:
      return "BYTE_STREAM_SPLIT";
    default:
      return fmt::format("ENCODING({})", e);
  }
}

std::string codec_name(int c) {
  switch (c) {
    case 0:
      return "UNCOMPRESSED";
    case 1:
      return "SNAPPY";
    case 2:
      return "GZIP";
    case 3:
      return "LZO";
    case 4:
      return "BROTLI";
    case 5:
      return "LZ4";
    case 6:
      return "ZSTD";
    case 7:
      return "LZ4_RAW";
    default:
      return fmt::format("CODEC({})", c);
  }
}

namespace {

template <class F>
void read_struct(CompactReader& r, F&& on_field) {
  r.struct_begin();
  FieldHeader h;
  while (r.next_field(h)) {
    if (!on_field(h)) r.skip(h.type);
  }
  r.struct_end();
}

std::int32_t i32(CompactReader& r, const FieldHeader& h) {
  r.expect(h, CType::i32);
  return r.read_i32();
}
std::int64_t i64(CompactReader& r, const FieldHeader& h) {
  r.expect(h, CType::i64);
  return r.read_i64();
}
std::string str(CompactReader& r, const FieldHeader& h) {
  r.expect(h, CType::binary);
  return std::string(r.read_binary());
}
// A list read into `out`, sized once up front (bounded by the bytes left): the
// footer of a wide file holds thousands of column chunks, and growing the vector
// moved each of them several times.
template <class T, class F>
void list_into(CompactReader& r, const FieldHeader& h, CType element, std::vector<T>& out,
               F&& read_one) {
  r.expect(h, CType::list);
  const ListHeader l = r.read_list_header();
  if (l.size > 0 && l.element != element) r.fail("list of unexpected element type");
  out.reserve(out.size() + std::min<std::size_t>(l.size, r.remaining()));
  for (std::uint32_t i = 0; i < l.size; ++i) out.push_back(read_one());
}

LogicalType read_logical(CompactReader& r) {
  using K = LogicalType::Kind;
  LogicalType t;
  read_struct(r, [&](const FieldHeader& h) {
    r.expect(h, CType::structure);
    switch (h.id) {
      case 1:
        t.kind = K::string;
        break;
      case 2:
        t.kind = K::map;
        break;
      case 3:
        t.kind = K::list;
        break;
      case 4:
        t.kind = K::enum_;
        break;
      case 5:
        t.kind = K::decimal;
        break;
      case 6:
        t.kind = K::date;
        break;
      case 7:
        t.kind = K::time;
        break;
      case 8:
        t.kind = K::timestamp;
        break;
      case 10: {
        t.kind = K::integer;
        read_struct(r, [&](const FieldHeader& f) {
          if (f.id == 1) {
            r.expect(f, CType::i8);
            t.bit_width = r.read_i8();
            return true;
          }
          if (f.id == 2) {
            r.expect(f, CType::bool_true);
            t.is_signed = r.read_bool(f);
            return true;
          }
          return false;
        });
        return true;
      }
      case 11:
        t.kind = K::unknown;
        break;
      case 12:
        t.kind = K::json;
        break;
      case 13:
        t.kind = K::bson;
        break;
      case 14:
        t.kind = K::uuid;
        break;
      case 15:
        t.kind = K::float16;
        break;
      case 16:
        t.kind = K::variant;
        break;
      case 17:
        t.kind = K::geometry;
        break;
      case 18:
        t.kind = K::geography;
        break;
      default:
        t.kind = K::other;
        break;
    }
    return false;  // skip the (empty or unused) struct body
  });
  return t;
}

SchemaElement read_schema_element(CompactReader& r) {
  SchemaElement e;
  read_struct(r, [&](const FieldHeader& h) {
    switch (h.id) {
      case 1:
        e.type = i32(r, h);
        return true;
      case 2:
        e.type_length = i32(r, h);
        return true;
      case 3:
        e.repetition = i32(r, h);
        return true;
      case 4:
        e.name = str(r, h);
        return true;
      case 5:
        e.num_children = i32(r, h);
        return true;
      case 6:
        e.converted_type = i32(r, h);
        return true;
      case 7:
        e.scale = i32(r, h);
        return true;
      case 8:
        e.precision = i32(r, h);
        return true;
      case 9:
        e.field_id = i32(r, h);
        return true;
      case 10: {
        r.expect(h, CType::structure);
        const std::size_t from = r.position();
        e.logical = read_logical(r);
        e.logical_bytes = std::string(r.consumed_since(from));
        return true;
      }
      default:
        return false;
    }
  });
  return e;
}

Statistics read_statistics(CompactReader& r) {
  Statistics s;
  read_struct(r, [&](const FieldHeader& h) {
    switch (h.id) {
      case 1:
        s.max = str(r, h);
        return true;
      case 2:
        s.min = str(r, h);
        return true;
      case 3:
        s.null_count = i64(r, h);
        return true;
      case 4:
        s.distinct_count = i64(r, h);
        return true;
      case 5:
        s.max_value = str(r, h);
        return true;
      case 6:
        s.min_value = str(r, h);
        return true;
      default:
        return false;
    }
  });
  return s;
}

KeyValue read_key_value(CompactReader& r) {
  KeyValue kv;
  read_struct(r, [&](const FieldHeader& f) {
    if (f.id == 1)
      kv.key = str(r, f);
    else if (f.id == 2)
      kv.value = str(r, f);
    else
      return false;
    return true;
  });
  return kv;
}

ColumnMetaData read_column_meta(CompactReader& r) {
  ColumnMetaData m;
  read_struct(r, [&](const FieldHeader& h) {
    switch (h.id) {
      case 1:
        m.type = i32(r, h);
        return true;
      case 2:
        list_into(r, h, CType::i32, m.encodings, [&] { return r.read_i32(); });
        return true;
      case 3:
        list_into(r, h, CType::binary, m.path_in_schema,
                  [&] { return std::string(r.read_binary()); });
        return true;
      case 4:
        m.codec = i32(r, h);
        return true;
      case 5:
        m.num_values = i64(r, h);
        return true;
      case 6:
        m.total_uncompressed_size = i64(r, h);
        return true;
      case 7:
        m.total_compressed_size = i64(r, h);
        return true;
      case 8:
        list_into(r, h, CType::structure, m.key_value_metadata, [&] { return read_key_value(r); });
        return true;
      case 9:
        m.data_page_offset = i64(r, h);
        return true;
      case 11:
        m.dictionary_page_offset = i64(r, h);
        return true;
      case 12:
        r.expect(h, CType::structure);
        m.statistics = read_statistics(r);
        return true;
      default:
        return false;
    }
  });
  return m;
}

}  // namespace

ColumnChunk read_column_chunk(CompactReader& r) {
  ColumnChunk c;
  read_struct(r, [&](const FieldHeader& h) {
    switch (h.id) {
      case 1:
        c.file_path = str(r, h);
        return true;
      case 2:
        c.file_offset = i64(r, h);
        return true;
      case 3:
        r.expect(h, CType::structure);
        c.meta_data = read_column_meta(r);
        return true;
      default:
        return false;
    }
  });
  return c;
}

namespace {

// The ColumnChunk is skipped, not parsed (see read_file_metadata_deferred): the skip
// walks every nested field, so its structure is checked all the same.
ChunkSpan skip_column_chunk(CompactReader& r) {
  const std::size_t from = r.position();
  ChunkSpan span;
  span.has_meta_data = r.skip_struct_noting(3);
  // A footer's length is a 4-byte field, so its offsets fit.
  span.offset = static_cast<std::uint32_t>(from);
  span.size = static_cast<std::uint32_t>(r.position() - from);
  return span;
}

// With `spans`, the column chunks are skipped and their spans listed there instead.
RowGroup read_row_group(CompactReader& r, std::vector<ChunkSpan>* spans) {
  RowGroup g;
  read_struct(r, [&](const FieldHeader& h) {
    switch (h.id) {
      case 1:
        if (spans != nullptr) {
          list_into(r, h, CType::structure, *spans, [&] { return skip_column_chunk(r); });
        } else {
          list_into(r, h, CType::structure, g.columns, [&] { return read_column_chunk(r); });
        }
        return true;
      case 2:
        g.total_byte_size = i64(r, h);
        return true;
      case 3:
        g.num_rows = i64(r, h);
        return true;
      default:
        return false;
    }
  });
  return g;
}

// With `chunks`, every row group's column chunks are skipped (read_row_group).
FileMetaData parse_file_metadata(CompactReader& r, std::vector<std::vector<ChunkSpan>>* chunks) {
  FileMetaData m;
  read_struct(r, [&](const FieldHeader& h) {
    switch (h.id) {
      case 1:
        m.version = i32(r, h);
        return true;
      case 2:
        list_into(r, h, CType::structure, m.schema, [&] { return read_schema_element(r); });
        return true;
      case 3:
        m.num_rows = i64(r, h);
        return true;
      case 4:
        list_into(r, h, CType::structure, m.row_groups, [&] {
          if (chunks == nullptr) return read_row_group(r, nullptr);
          return read_row_group(r, &chunks->emplace_back());
        });
        return true;
      case 5:
        list_into(r, h, CType::structure, m.key_value_metadata, [&] { return read_key_value(r); });
        return true;
      case 6:
        m.created_by = str(r, h);
        return true;
      case 7:
        m.has_column_orders = true;
        return false;
      case 8:
        r.fail("the file is encrypted, which is not supported");
      default:
        return false;
    }
  });
  return m;
}

}  // namespace

FileMetaData read_file_metadata(CompactReader& r) { return parse_file_metadata(r, nullptr); }

DeferredFileMetaData read_file_metadata_deferred(CompactReader& r) {
  DeferredFileMetaData d;
  d.meta = parse_file_metadata(r, &d.chunks);
  return d;
}

PageHeader read_page_header(CompactReader& r) {
  PageHeader p;
  read_struct(r, [&](const FieldHeader& h) {
    switch (h.id) {
      case 1:
        p.type = i32(r, h);
        return true;
      case 2:
        p.uncompressed_page_size = i32(r, h);
        return true;
      case 3:
        p.compressed_page_size = i32(r, h);
        return true;
      case 5: {
        r.expect(h, CType::structure);
        DataPageHeader d;
        read_struct(r, [&](const FieldHeader& f) {
          switch (f.id) {
            case 1:
              d.num_values = i32(r, f);
              return true;
            case 2:
              d.encoding = i32(r, f);
              return true;
            case 3:
              d.definition_level_encoding = i32(r, f);
              return true;
            case 4:
              d.repetition_level_encoding = i32(r, f);
              return true;
            default:
              return false;
          }
        });
        p.data = d;
        return true;
      }
      case 7: {
        r.expect(h, CType::structure);
        DictionaryPageHeader d;
        read_struct(r, [&](const FieldHeader& f) {
          switch (f.id) {
            case 1:
              d.num_values = i32(r, f);
              return true;
            case 2:
              d.encoding = i32(r, f);
              return true;
            default:
              return false;
          }
        });
        p.dictionary = d;
        return true;
      }
      case 8: {
        r.expect(h, CType::structure);
        DataPageHeaderV2 d;
        read_struct(r, [&](const FieldHeader& f) {
          switch (f.id) {
            case 1:
              d.num_values = i32(r, f);
              return true;
            case 2:
              d.num_nulls = i32(r, f);
              return true;
            case 3:
              d.num_rows = i32(r, f);
              return true;
            case 4:
              d.encoding = i32(r, f);
              return true;
            case 5:
              d.definition_levels_byte_length = i32(r, f);
              return true;
            case 6:
              d.repetition_levels_byte_length = i32(r, f);
              return true;
            case 7:
              r.expect(f, CType::bool_true);
              d.is_compressed = r.read_bool(f);
              return true;
            default:
              return false;
          }
        });
        p.data_v2 = d;
        return true;
      }
      default:
        return false;
    }
  });
  return p;
}

// ---- writing ----

namespace {

void write_statistics(CompactWriter& w, const Statistics& s) {
  w.struct_begin();
  if (s.null_count) w.field_i64(3, *s.null_count);
  if (s.max_value) w.field_binary(5, *s.max_value);
  if (s.min_value) w.field_binary(6, *s.min_value);
  w.struct_end();
}

// A list<KeyValue>'s header and elements (after the field header).
void write_key_values(CompactWriter& w, const std::vector<KeyValue>& pairs) {
  w.list_header(CType::structure, static_cast<std::uint32_t>(pairs.size()));
  for (const KeyValue& kv : pairs) {
    w.struct_begin();
    w.field_binary(1, kv.key);
    if (kv.value) w.field_binary(2, *kv.value);
    w.struct_end();
  }
}

void write_logical(CompactWriter& w, const LogicalType& t) {
  using K = LogicalType::Kind;
  w.struct_begin();
  if (t.kind == K::string) {
    w.field(1, CType::structure);
    w.struct_begin();
    w.struct_end();
  } else if (t.kind == K::integer) {
    w.field(10, CType::structure);
    w.struct_begin();
    w.field(1, CType::i8);
    w.write_i8(static_cast<std::int8_t>(t.bit_width));
    w.field_bool(2, t.is_signed);
    w.struct_end();
  }
  w.struct_end();
}

}  // namespace

void write_file_metadata(CompactWriter& w, const FileMetaData& m) {
  w.struct_begin();
  w.field_i32(1, m.version);
  w.field(2, CType::list);
  w.list_header(CType::structure, static_cast<std::uint32_t>(m.schema.size()));
  for (const SchemaElement& e : m.schema) {
    w.struct_begin();
    if (e.type) w.field_i32(1, *e.type);
    if (e.type_length) w.field_i32(2, e.type_length);
    if (e.repetition) w.field_i32(3, *e.repetition);
    w.field_binary(4, e.name);
    if (e.num_children) w.field_i32(5, e.num_children);
    if (e.converted_type) w.field_i32(6, *e.converted_type);
    if (e.scale) w.field_i32(7, *e.scale);
    if (e.precision) w.field_i32(8, *e.precision);
    if (!e.logical_bytes.empty()) {
      w.field(10, CType::structure);
      w.write_raw(e.logical_bytes);
    } else if (e.logical.kind == LogicalType::Kind::string ||
               e.logical.kind == LogicalType::Kind::integer) {
      w.field(10, CType::structure);
      write_logical(w, e.logical);
    }
    w.struct_end();
  }
  w.field_i64(3, m.num_rows);
  w.field(4, CType::list);
  w.list_header(CType::structure, static_cast<std::uint32_t>(m.row_groups.size()));
  for (const RowGroup& g : m.row_groups) {
    w.struct_begin();
    w.field(1, CType::list);
    w.list_header(CType::structure, static_cast<std::uint32_t>(g.columns.size()));
    std::int64_t compressed = 0;
    for (const ColumnChunk& c : g.columns) {
      const ColumnMetaData& cm = *c.meta_data;
      compressed += cm.total_compressed_size;
      w.struct_begin();
      w.field_i64(2, c.file_offset);
      w.field(3, CType::structure);
      w.struct_begin();
      w.field_i32(1, cm.type);
      w.field(2, CType::list);
      w.list_header(CType::i32, static_cast<std::uint32_t>(cm.encodings.size()));
      for (int e : cm.encodings) w.write_i32(e);
      w.field(3, CType::list);
      w.list_header(CType::binary, static_cast<std::uint32_t>(cm.path_in_schema.size()));
      for (const std::string& p : cm.path_in_schema) w.write_binary(p);
      w.field_i32(4, cm.codec);
      w.field_i64(5, cm.num_values);
      w.field_i64(6, cm.total_uncompressed_size);
      w.field_i64(7, cm.total_compressed_size);
      if (!cm.key_value_metadata.empty()) {
        w.field(8, CType::list);
        write_key_values(w, cm.key_value_metadata);
      }
      w.field_i64(9, cm.data_page_offset);
      if (cm.dictionary_page_offset) w.field_i64(11, *cm.dictionary_page_offset);
      if (cm.statistics) {
        w.field(12, CType::structure);
        write_statistics(w, *cm.statistics);
      }
      w.struct_end();
      w.struct_end();
    }
    w.field_i64(2, g.total_byte_size);
    w.field_i64(3, g.num_rows);
    if (!g.columns.empty()) {
      w.field_i64(5, g.columns.front().meta_data->dictionary_page_offset.value_or(
                         g.columns.front().meta_data->data_page_offset));
    }
    w.field_i64(6, compressed);
    w.struct_end();
  }
  if (!m.key_value_metadata.empty()) {
    w.field(5, CType::list);
    write_key_values(w, m.key_value_metadata);
  }
  if (m.created_by) w.field_binary(6, *m.created_by);
  if (m.has_column_orders) {
    // One TypeDefinedOrder per leaf column: readers may then trust min_value/max_value.
    std::uint32_t leaves = 0;
    for (const SchemaElement& e : m.schema) leaves += e.num_children == 0 && e.type ? 1 : 0;
    w.field(7, CType::list);
    w.list_header(CType::structure, leaves);
    for (std::uint32_t i = 0; i < leaves; ++i) {
      w.struct_begin();
      w.field(1, CType::structure);
      w.struct_begin();
      w.struct_end();
      w.struct_end();
    }
  }
  w.struct_end();
}

void write_page_header(CompactWriter& w, const PageHeader& h) {
  w.struct_begin();
  w.field_i32(1, h.type);
  w.field_i32(2, h.uncompressed_page_size);
  w.field_i32(3, h.compressed_page_size);
  if (h.data) {
    w.field(5, CType::structure);
    w.struct_begin();
    w.field_i32(1, h.data->num_values);
    w.field_i32(2, h.data->encoding);
    w.field_i32(3, h.data->definition_level_encoding);
    w.field_i32(4, h.data->repetition_level_encoding);
    w.struct_end();
  }
  if (h.dictionary) {
    w.field(7, CType::structure);
    w.struct_begin();
    w.field_i32(1, h.dictionary->num_values);
    w.field_i32(2, h.dictionary->encoding);
    w.struct_end();
  }
  if (h.data_v2) {
    w.field(8, CType::structure);
    w.struct_begin();
    w.field_i32(1, h.data_v2->num_values);
    w.field_i32(2, h.data_v2->num_nulls);
    w.field_i32(3, h.data_v2->num_rows);
    w.field_i32(4, h.data_v2->encoding);
    w.field_i32(5, h.data_v2->definition_levels_byte_length);
    w.field_i32(6, h.data_v2->repetition_levels_byte_length);
    w.field_bool(7, h.data_v2->is_compressed);
    w.struct_end();
  }
  w.struct_end();
}

}  // namespace mountscreen::io::parquet
