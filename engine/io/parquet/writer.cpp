#include "engine/io/parquet/writer.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string_view>
#include <optional>
#include <unordered_map>

#include "engine/diag/diagnostic.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/io/parquet/codec.hpp"
#include "engine/io/parquet/column_statistics.hpp"
#include "engine/io/parquet/encoding.hpp"
#include "engine/io/parquet/metadata.hpp"
#include "engine/io/parquet/thrift.hpp"

namespace mountscreen::io::parquet {

namespace {

Codec codec_of(Compression c) {
  switch (c) {
    case Compression::none:
      return Codec::uncompressed;
    case Compression::snappy:
      return Codec::snappy;
    case Compression::zstd:
      return Codec::zstd;
  }
  return Codec::zstd;
}

std::size_t value_width(ValueType t) {
  switch (t) {
    case ValueType::int32:
    case ValueType::float32:
      return 4;
    case ValueType::int64:
    case ValueType::float64:
      return 8;
    default:
      return 1;
  }
}

// Refuses a batch whose columns do not match `schema` (order, type, length, NULLs).
void check_batch(const std::vector<ColumnDescriptor>& schema, const Table& batch) {
  if (batch.columns.size() != schema.size()) {
    throw std::invalid_argument(
        fmt::format("batch has {} columns, the schema {}", batch.columns.size(), schema.size()));
  }
  for (std::size_t c = 0; c < schema.size(); ++c) {
    if (batch.columns[c].descriptor.value_type != schema[c].value_type ||
        batch.columns[c].size() != batch.num_rows) {
      throw std::invalid_argument(
          fmt::format("batch column '{}' does not match the schema", schema[c].name));
    }
    if (!schema[c].nullable && batch.columns[c].null_count() > 0) {
      throw std::invalid_argument(
          fmt::format("column '{}' is REQUIRED but has NULLs", schema[c].name));
    }
  }
}

// Buffers of page encoding: the page being built and its compressed form.
struct PageScratch {
  std::string page, compressed;
  Compressor compressor;
};

// What encode_pages wrote; offsets relative to the start of its output.
struct PagesWritten {
  std::int64_t uncompressed = 0, compressed = 0;
  std::int64_t data_page_offset = 0;
  std::optional<std::int64_t> dictionary_page_offset;
};

// Appends one page (header + compressed `sc.page`) to `out`.
void put_page(PageHeader h, const WriterOptions& o, PageScratch& sc, std::string& out,
              PagesWritten& w) {
  const std::string& body = sc.page;
  sc.compressor.run(codec_of(o.compression),
                    std::span<const std::uint8_t>(
                        reinterpret_cast<const std::uint8_t*>(body.data()), body.size()),
                    sc.compressed, o.zstd_level);
  h.uncompressed_page_size = static_cast<std::int32_t>(body.size());
  h.compressed_page_size = static_cast<std::int32_t>(sc.compressed.size());
  CompactWriter cw;
  write_page_header(cw, h);
  out += cw.bytes();
  out += sc.compressed;
  w.uncompressed += static_cast<std::int64_t>(cw.bytes().size() + body.size());
  w.compressed += static_cast<std::int64_t>(cw.bytes().size() + sc.compressed.size());
}

void append_levels(const Column& c, std::size_t a, std::size_t b, std::string& body) {
  std::vector<std::uint32_t> lv(b - a);
  for (std::size_t i = a; i < b; ++i) lv[i - a] = c.is_valid(i) ? 1 : 0;
  std::string enc;
  rle_encode(lv, 1, enc);
  const auto len = static_cast<std::uint32_t>(enc.size());
  body.append(reinterpret_cast<const char*>(&len), 4);
  body += enc;
}

std::vector<int> encodings_of(bool dictionary, bool optional) {
  if (dictionary) {
    return {static_cast<int>(Encoding::plain), static_cast<int>(Encoding::rle),
            static_cast<int>(Encoding::rle_dictionary)};
  }
  std::vector<int> e{static_cast<int>(Encoding::plain)};
  if (optional) e.push_back(static_cast<int>(Encoding::rle));
  return e;
}

// Strings as a dictionary page and RLE_DICTIONARY data pages, when the dictionary is
// clearly smaller than the values; false (nothing written) otherwise.
bool encode_dictionary_pages(const Column& c, std::size_t rows, const WriterOptions& o,
                             PageScratch& sc, std::string& out, PagesWritten& w) {
  const StringVector& v = c.strings();
  std::unordered_map<std::string_view, std::uint32_t> ids;
  StringVector dict;
  std::vector<std::uint32_t> indices;
  std::size_t nonnull = 0;
  indices.reserve(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    if (!c.is_valid(i)) continue;
    ++nonnull;
    auto [it, added] = ids.emplace(v[i], static_cast<std::uint32_t>(dict.size()));
    if (added) dict.push_back(v[i]);
    indices.push_back(it->second);
  }
  if (!(nonnull > 0 && dict.size() * 2 <= nonnull && dict.byte_size() <= (std::size_t{1} << 20)))
    return false;
  sc.page.clear();
  for (std::size_t k = 0; k < dict.size(); ++k) {
    const auto len = static_cast<std::uint32_t>(dict[k].size());
    sc.page.append(reinterpret_cast<const char*>(&len), 4);
    sc.page.append(dict[k]);
  }
  PageHeader h;
  h.type = static_cast<int>(PageType::dictionary_page);
  h.dictionary = DictionaryPageHeader{static_cast<std::int32_t>(dict.size()), 0};
  w.dictionary_page_offset = static_cast<std::int64_t>(out.size());
  put_page(h, o, sc, out, w);
  const int width = std::max(1, bit_width_of(dict.size() - 1));
  std::size_t used = 0;  // indices consumed
  bool first = true;
  const std::size_t per_page = std::max<std::size_t>(1, o.page_bytes / 4);
  for (std::size_t a = 0; a < rows || (rows == 0 && first);) {
    const std::size_t b = std::min(rows, a + per_page);
    sc.page.clear();
    if (c.descriptor.nullable) append_levels(c, a, b, sc.page);
    std::size_t present = 0;
    for (std::size_t i = a; i < b; ++i) present += c.is_valid(i);
    sc.page.push_back(static_cast<char>(width));
    rle_encode(std::span<const std::uint32_t>(indices).subspan(used, present), width, sc.page);
    used += present;
    PageHeader ph;
    ph.type = static_cast<int>(PageType::data_page);
    ph.data = DataPageHeader{static_cast<std::int32_t>(b - a),
                             static_cast<int>(Encoding::rle_dictionary), 3, 3};
    if (first) w.data_page_offset = static_cast<std::int64_t>(out.size());
    first = false;
    put_page(ph, o, sc, out, w);
    a = b;
  }
  return true;
}

// The PLAIN body of rows [a, b) of `c` (present values only), appended to `page`.
void append_plain(const Column& c, std::size_t a, std::size_t b, std::string& page) {
  std::visit(
      [&](const auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, StringVector>) {
          for (std::size_t i = a; i < b; ++i) {
            if (!c.is_valid(i)) continue;
            const auto len = static_cast<std::uint32_t>(v[i].size());
            page.append(reinterpret_cast<const char*>(&len), 4);
            page.append(v[i]);
          }
        } else if constexpr (std::is_same_v<V, std::vector<std::uint8_t>>) {
          std::uint8_t acc = 0;
          int nbits = 0;
          for (std::size_t i = a; i < b; ++i) {
            if (!c.is_valid(i)) continue;
            acc = static_cast<std::uint8_t>(acc | ((v[i] ? 1 : 0) << nbits));
            if (++nbits == 8) {
              page.push_back(static_cast<char>(acc));
              acc = 0;
              nbits = 0;
            }
          }
          if (nbits) page.push_back(static_cast<char>(acc));
        } else {
          using T = typename V::value_type;
          if (c.validity.empty()) {
            page.append(reinterpret_cast<const char*>(v.data() + a), (b - a) * sizeof(T));
          } else {
            for (std::size_t i = a; i < b; ++i) {
              if (c.is_valid(i)) page.append(reinterpret_cast<const char*>(&v[i]), sizeof(T));
            }
          }
        }
      },
      c.values);
}

// An upper bound of the bytes encode_pages appends for rows [0, rows) of `c` as
// PLAIN pages, compressed or not (zstd and snappy expand incompressible data by less
// than 1/64, plus a few bytes per page), so that a buffer reserved to it is never
// reallocated while the pages are appended.
std::size_t plain_pages_bound(const Column& c, std::size_t rows, const WriterOptions& o) {
  std::size_t body = 0;
  if (c.descriptor.value_type == ValueType::string) {
    body = c.strings().byte_size() + 4 * rows;
  } else if (c.descriptor.value_type == ValueType::boolean) {
    body = rows / 8 + 1;
  } else {
    body = rows * value_width(c.descriptor.value_type);
  }
  if (c.descriptor.nullable) body += rows / 8 + 16;
  const std::size_t pages = body / std::max<std::size_t>(1, o.page_bytes) + 2;
  return body + body / 64 + pages * 256;
}

// Appends the pages of rows [0, rows) of `c` to `out`: PLAIN data pages of about
// `page_bytes` each, or (`dictionary` and it pays) a dictionary-encoded string chunk.
PagesWritten encode_pages(const Column& c, std::size_t rows, const WriterOptions& o,
                          bool dictionary, PageScratch& sc, std::string& out) {
  PagesWritten w;
  if (c.descriptor.value_type == ValueType::string && dictionary && rows > 0 &&
      encode_dictionary_pages(c, rows, o, sc, out, w))
    return w;
  bool first = true;
  std::size_t a = 0;
  do {
    std::size_t b;
    if (c.descriptor.value_type == ValueType::string) {
      const StringVector& v = c.strings();
      std::size_t bytes = 0;
      b = a;
      while (b < rows && (b == a || bytes < o.page_bytes)) bytes += v[b++].size() + 4;
    } else {
      b = std::min(
          rows, a + std::max<std::size_t>(1, o.page_bytes / value_width(c.descriptor.value_type)));
    }
    sc.page.clear();
    if (c.descriptor.nullable) append_levels(c, a, b, sc.page);
    append_plain(c, a, b, sc.page);
    PageHeader h;
    h.type = static_cast<int>(PageType::data_page);
    h.data =
        DataPageHeader{static_cast<std::int32_t>(b - a), static_cast<int>(Encoding::plain), 3, 3};
    if (first) w.data_page_offset = static_cast<std::int64_t>(out.size());
    first = false;
    put_page(h, o, sc, out, w);
    a = b;
  } while (a < rows);
  return w;
}

// The footer's entry for a column chunk of `rows` rows whose pages `w` describes,
// with offsets relative to the chunk's first byte.
ColumnChunk chunk_entry(const ColumnDescriptor& d, const WriterOptions& o, std::size_t rows,
                        const ColumnStatistics& stats, const PagesWritten& w) {
  ColumnMetaData m;
  m.type = static_cast<int>(d.physical);
  m.path_in_schema = {d.name};
  m.codec = static_cast<int>(codec_of(o.compression));
  m.num_values = static_cast<std::int64_t>(rows);
  m.statistics = stats.footer();
  m.encodings = encodings_of(w.dictionary_page_offset.has_value(), d.nullable);
  m.data_page_offset = w.data_page_offset;
  m.dictionary_page_offset = w.dictionary_page_offset;
  m.total_uncompressed_size = w.uncompressed;
  m.total_compressed_size = w.compressed;
  ColumnChunk cc;
  cc.meta_data = std::move(m);
  return cc;
}

}  // namespace

struct BatchEncoder::Scratch {
  PageScratch pages;
};

BatchEncoder::BatchEncoder(std::vector<ColumnDescriptor> schema, const WriterOptions& options)
    : schema_(std::move(schema)), options_(options), scratch_(std::make_unique<Scratch>()) {}
BatchEncoder::~BatchEncoder() = default;
BatchEncoder::BatchEncoder(BatchEncoder&&) noexcept = default;

void BatchEncoder::encode(const Table& batch, EncodedBatch& out) {
  check_batch(schema_, batch);
  out.num_rows = batch.num_rows;
  out.codec = static_cast<int>(codec_of(options_.compression));
  out.columns.resize(schema_.size());
  for (std::size_t c = 0; c < schema_.size(); ++c) {
    EncodedColumn& e = out.columns[c];
    e.pages.clear();
    // Re-encoding into the same batch then reuses one allocation per column: a
    // buffer regrown now and then churns the heap, and fresh heap pages fault.
    e.pages.reserve(plain_pages_bound(batch.columns[c], batch.num_rows, options_));
    e.statistics = ColumnStatistics::of(batch.columns[c], batch.num_rows);
    e.uncompressed_bytes =
        encode_pages(batch.columns[c], batch.num_rows, options_, false, scratch_->pages, e.pages)
            .uncompressed;
  }
}

// Buffers of one column chunk being encoded from `pending`: its bytes are built in
// `out` with offsets relative to its start, then written out in column order.
struct ChunkScratch {
  PageScratch pages;
  std::string out;
};

constexpr std::size_t kDirectWriteBytes = 64 * 1024;
constexpr std::size_t kBufferBytes = std::size_t{1} << 20;

struct ParquetWriter::Impl {
  std::string path;
  std::vector<ColumnDescriptor> schema;
  WriterOptions options;
  std::optional<AtomicFile> file;  // until closed or discarded
  std::string buffer;               // small writes, gathered
  std::uint64_t offset = 0;
  std::uint64_t written_back = 0;  // bytes handed to start_writeback()
  Table pending;                   // rows from write(), not yet encoded
  // The row group being built from append(): per column its merged statistics and
  // uncompressed size (`pages` unused), and the batches themselves, whose pages are
  // gathered column by column when the group is written (no copy). Batches of
  // written groups are kept as spares whose buffers go back to the caller.
  std::vector<EncodedColumn> encoded;
  std::size_t encoded_rows = 0;
  std::vector<EncodedBatch> held, spare;
  FileMetaData meta;
  bool closed = false;
  std::vector<ChunkScratch> scratch;  // one per column chunk being encoded

  void put(std::string_view bytes) {
    if (bytes.empty()) return;
    offset += bytes.size();
    // Column chunks are large: hand them to the kernel directly rather than copy
    // them through the buffer first.
    if (bytes.size() >= kDirectWriteBytes) {
      flush_buffer();
      file->write(bytes);
      return;
    }
    buffer.append(bytes);
    if (buffer.size() >= kBufferBytes) flush_buffer();
  }

  void flush_buffer() {
    file->write(buffer);
    buffer.clear();
  }

  void add_metadata(std::string key, std::string value) {
    // The writer alone vouches for how its statistics treat NaN (a converted file
    // brings the key of the file it was read from).
    if (key == kFloatStatisticsKey) return;
    meta.key_value_metadata.push_back({std::move(key), std::move(value)});
  }

  // Empties the pending rows, keeping their storage for the next row group.
  void clear_pending() {
    for (Column& c : pending.columns) {
      std::visit([](auto& v) { v.clear(); }, c.values);
      c.validity.clear();
    }
    pending.num_rows = 0;
  }

  // Writes the bytes of a chunk whose entry has offsets relative to its start.
  // Places a column chunk at the current offset: its offsets become absolute, then
  // `write` puts its bytes.
  template <class Write>
  void place(ColumnChunk& cc, RowGroup& g, Write&& write) {
    const auto base = static_cast<std::int64_t>(offset);
    cc.file_offset = base;
    ColumnMetaData& m = *cc.meta_data;
    m.data_page_offset += base;
    if (m.dictionary_page_offset) *m.dictionary_page_offset += base;
    write();
    g.total_byte_size += m.total_uncompressed_size;
    g.columns.push_back(std::move(cc));
  }

  void emit(ColumnChunk& cc, std::string_view bytes, RowGroup& g) {
    place(cc, g, [&] { put(bytes); });
  }

  ColumnChunk write_chunk(const Column& c, std::size_t rows, ChunkScratch& sc) const {
    sc.out.clear();
    const PagesWritten w =
        encode_pages(c, rows, options, options.dictionary_strings, sc.pages, sc.out);
    return chunk_entry(c.descriptor, options, rows, ColumnStatistics::of(c, rows), w);
  }

  void end_group(RowGroup& g) {
    meta.num_rows += g.num_rows;
    meta.row_groups.push_back(std::move(g));
    start_writeback();
  }

  // Has the kernel start writing the bytes so far to disk, without waiting: the
  // fsync in close() then waits for the last row group only, not for the whole file
  // (hundreds of MB for a large `screen generate`). Advisory; close() reports errors.
  void start_writeback() {
    flush_buffer();
#ifdef __linux__
    ::sync_file_range(file->fd(), static_cast<off_t>(written_back),
                      static_cast<off_t>(offset - written_back), SYNC_FILE_RANGE_WRITE);
#endif
    written_back = offset;
  }

  void flush_pending() {
    if (pending.num_rows == 0) return;
    RowGroup g;
    g.num_rows = static_cast<std::int64_t>(pending.num_rows);
    const std::size_t n = pending.columns.size();
    // One thread: encode and write chunk by chunk. Several: encode the whole row
    // group side by side, then write the chunks in order.
    if (options.executor == nullptr || options.executor->threads() == 1 || n == 1) {
      scratch.resize(1);
      for (const Column& c : pending.columns) {
        ColumnChunk cc = write_chunk(c, pending.num_rows, scratch[0]);
        emit(cc, scratch[0].out, g);
      }
    } else {
      scratch.resize(n);
      std::vector<ColumnChunk> chunks(n);
      options.executor->parallel_for(n, [&](std::size_t k) {
        chunks[k] = write_chunk(pending.columns[k], pending.num_rows, scratch[k]);
      });
      for (std::size_t k = 0; k < n; ++k) emit(chunks[k], scratch[k].out, g);
    }
    end_group(g);
    clear_pending();
  }

  void flush_encoded() {
    if (encoded_rows == 0) return;
    RowGroup g;
    g.num_rows = static_cast<std::int64_t>(encoded_rows);
    std::vector<std::string_view> parts(held.size());
    for (std::size_t k = 0; k < schema.size(); ++k) {
      EncodedColumn& e = encoded[k];
      PagesWritten w;  // PLAIN pages only, from the chunk's first byte
      w.uncompressed = e.uncompressed_bytes;
      for (std::size_t b = 0; b < held.size(); ++b) {
        parts[b] = held[b].columns[k].pages;
        w.compressed += static_cast<std::int64_t>(parts[b].size());
      }
      ColumnChunk cc = chunk_entry(schema[k], options, encoded_rows, e.statistics, w);
      emit_parts(cc, parts, g);
      e.uncompressed_bytes = 0;
      e.statistics = {};
    }
    end_group(g);
    encoded_rows = 0;
    for (EncodedBatch& b : held) spare.push_back(std::move(b));
    held.clear();
  }

  // A column chunk whose bytes are several pieces, in order: one writev.
  void emit_parts(ColumnChunk& cc, std::span<const std::string_view> parts, RowGroup& g) {
    place(cc, g, [&] { put_parts(parts); });
  }

  void put_parts(std::span<const std::string_view> parts) {
    std::vector<iovec> iov;
    std::size_t total = 0;
    for (const std::string_view p : parts) {
      if (p.empty()) continue;
      iov.push_back({const_cast<char*>(p.data()), p.size()});
      total += p.size();
    }
    if (total == 0) return;
    flush_buffer();
    offset += total;
    const int fd = file->fd();
    std::size_t first = 0;
    while (first < iov.size()) {
      const int count = static_cast<int>(std::min<std::size_t>(iov.size() - first, IOV_MAX));
      const ssize_t n = ::writev(fd, iov.data() + first, count);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) file->fail(std::strerror(n < 0 ? errno : ENOSPC));
      // Skip what was written, possibly part of an iovec.
      auto left = static_cast<std::size_t>(n);
      while (left > 0 && left >= iov[first].iov_len) left -= iov[first++].iov_len;
      if (left > 0) {
        iov[first].iov_base = static_cast<char*>(iov[first].iov_base) + left;
        iov[first].iov_len -= left;
      }
    }
  }

  EncodedBatch take_spare() {
    if (spare.empty()) return {};
    EncodedBatch b = std::move(spare.back());
    spare.pop_back();
    return b;
  }

  void flush_group() {
    flush_pending();
    flush_encoded();
  }

  void discard() { file.reset(); }
};

ParquetWriter::ParquetWriter(std::string path, std::vector<ColumnDescriptor> schema,
                             WriterOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.path = std::move(path);
  w.schema = std::move(schema);
  w.options = options;
  if (w.options.row_group_rows == 0) throw std::invalid_argument("row_group_rows must be positive");
  for (const ColumnDescriptor& d : w.schema) {
    if (d.value_type == ValueType::unsupported) {
      Diagnostic diag;
      diag.code = "parquet-unsupported-column";
      diag.span.file = w.path;
      diag.message = fmt::format("column '{}' holds {}, which cannot be written", d.name,
                                 d.unsupported_reason);
      throw InputError(std::move(diag));
    }
  }
  w.file.emplace(w.path);
  w.buffer.reserve(kBufferBytes);
  w.put("PAR1");
  w.pending = empty_table(w.schema);
  w.encoded.resize(w.schema.size());
  w.meta.version = 1;
  w.meta.created_by = "mountscreen version " MOUNTSCREEN_IO_VERSION;
  w.meta.key_value_metadata.push_back(
      {std::string(kFloatStatisticsKey), std::string(kFloatStatisticsNanFree)});
  for (auto& [k, v] : w.options.key_value_metadata) w.add_metadata(k, v);
}

ParquetWriter::~ParquetWriter() {
  if (impl_ && !impl_->closed) impl_->discard();
}

void ParquetWriter::add_metadata(std::string key, std::string value) {
  impl_->add_metadata(std::move(key), std::move(value));
}

void ParquetWriter::end_row_group() { impl_->flush_group(); }

std::uint64_t ParquetWriter::rows_written() const {
  return static_cast<std::uint64_t>(impl_->meta.num_rows) + impl_->pending.num_rows +
         impl_->encoded_rows;
}

BatchEncoder ParquetWriter::encoder() const { return BatchEncoder(impl_->schema, impl_->options); }

void ParquetWriter::append(const EncodedBatch& batch) {
  EncodedBatch copy = impl_->take_spare();
  copy = batch;  // the spare's strings keep their capacity
  append_and_recycle(copy);
}

void ParquetWriter::append_and_recycle(EncodedBatch& batch) {
  Impl& w = *impl_;
  if (w.closed) throw std::logic_error("ParquetWriter::append after close");
  if (batch.columns.size() != w.schema.size() ||
      batch.codec != static_cast<int>(codec_of(w.options.compression))) {
    throw std::invalid_argument("the encoded batch was not made by this writer's encoder()");
  }
  w.flush_pending();
  if (w.encoded_rows > 0 && w.encoded_rows + batch.num_rows > w.options.row_group_rows)
    w.flush_encoded();
  for (std::size_t k = 0; k < w.schema.size(); ++k) {
    const EncodedColumn& src = batch.columns[k];
    EncodedColumn& dst = w.encoded[k];
    dst.uncompressed_bytes += src.uncompressed_bytes;
    dst.statistics.merge(src.statistics);
  }
  w.encoded_rows += batch.num_rows;
  // Keep the batch's buffers; hand the caller a spare's (or empty ones) instead.
  EncodedBatch taken = w.take_spare();
  std::swap(taken, batch);
  w.held.push_back(std::move(taken));
  if (w.encoded_rows >= w.options.row_group_rows) w.flush_encoded();
}

void ParquetWriter::write(const Table& batch) {
  Impl& w = *impl_;
  if (w.closed) throw std::logic_error("ParquetWriter::write after close");
  check_batch(w.schema, batch);
  w.flush_encoded();
  // Copy rows into the pending group, flushing each time it fills.
  std::size_t from = 0;
  while (from < batch.num_rows) {
    const std::size_t take =
        std::min(batch.num_rows - from, w.options.row_group_rows - w.pending.num_rows);
    for (std::size_t c = 0; c < w.schema.size(); ++c)
      append_rows(w.pending.columns[c], batch.columns[c], from, from + take);
    w.pending.num_rows += take;
    from += take;
    if (w.pending.num_rows == w.options.row_group_rows) w.flush_pending();
  }
}

void ParquetWriter::close() {
  Impl& w = *impl_;
  if (w.closed) return;
  try {
    w.flush_group();
    SchemaElement root;
    root.name = "schema";
    root.num_children = static_cast<int>(w.schema.size());
    w.meta.schema.push_back(root);
    for (const ColumnDescriptor& d : w.schema) {
      SchemaElement e;
      e.type = static_cast<int>(d.physical);
      e.repetition = d.nullable ? 1 : 0;
      e.name = d.name;
      if (d.converted != ConvertedType::none) e.converted_type = static_cast<int>(d.converted);
      e.logical = d.logical;
      e.logical_bytes = d.parquet_logical_bytes;
      if (d.scale) e.scale = d.scale;
      if (d.precision) e.precision = d.precision;
      w.meta.schema.push_back(e);
    }
    w.meta.has_column_orders = true;
    CompactWriter cw;
    write_file_metadata(cw, w.meta);
    w.put(cw.bytes());
    const auto len = static_cast<std::uint32_t>(cw.bytes().size());
    w.put(std::string_view(reinterpret_cast<const char*>(&len), 4));
    w.put("PAR1");
    w.flush_buffer();
    w.file->commit();
    w.file.reset();
    w.closed = true;
  } catch (...) {
    w.discard();
    w.closed = true;
    throw;
  }
}

void write_parquet(const std::string& path, const Table& table, WriterOptions options) {
  ParquetWriter w(path, table.schema(), std::move(options));
  w.write(table);
  w.close();
}

}  // namespace mountscreen::io::parquet
