#include "engine/io/parquet/reader.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "engine/diag/diagnostic.hpp"
#include "engine/diag/suggest.hpp"
#include "engine/io/manifest.hpp"
#include "engine/io/parquet/codec.hpp"
#include "engine/io/parquet/encoding.hpp"
#include "engine/io/parquet/footer.hpp"
#include "engine/io/parquet/metadata.hpp"
#include "engine/io/parquet/thrift.hpp"

namespace mountscreen::io::parquet {

namespace {

[[noreturn]] void fail(std::string code, const std::string& file,
                       std::optional<std::uint64_t> offset, std::string message,
                       std::string hint = {}) {
  Diagnostic d;
  d.code = std::move(code);
  d.span.file = file;
  d.span.byte_offset = offset;
  d.message = std::move(message);
  d.hint = std::move(hint);
  throw InputError(std::move(d));
}

// Where bytes come from: a file (pread) or a memory image.
class Source {
 public:
  virtual ~Source() = default;
  [[nodiscard]] virtual std::uint64_t size() const = 0;
  virtual void read(std::uint64_t offset, std::size_t n, std::uint8_t* out) const = 0;
  [[nodiscard]] const std::string& name() const { return name_; }

 protected:
  explicit Source(std::string name) : name_(std::move(name)) {}
  std::string name_;
};

class FileSource final : public Source {
 public:
  explicit FileSource(const std::string& path) : Source(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) {
      fail("parquet-open-failed", path, std::nullopt,
           fmt::format("cannot open the file: {}", std::strerror(errno)));
    }
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      fail("parquet-open-failed", path, std::nullopt, "not a regular file");
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  ~FileSource() override { ::close(fd_); }
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;
  [[nodiscard]] std::uint64_t size() const override { return size_; }
  void read(std::uint64_t offset, std::size_t n, std::uint8_t* out) const override {
    std::size_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd_, out + done, n - done, static_cast<off_t>(offset + done));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) {
        fail("parquet-read-failed", name_, offset + done,
             r < 0 ? fmt::format("read failed: {}", std::strerror(errno))
                   : std::string("the file ended while reading (was it truncated meanwhile?)"));
      }
      done += static_cast<std::size_t>(r);
    }
  }

 private:
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

class MemorySource final : public Source {
 public:
  MemorySource(std::span<const std::uint8_t> bytes, std::string name)
      : Source(std::move(name)), bytes_(bytes) {}
  [[nodiscard]] std::uint64_t size() const override { return bytes_.size(); }
  void read(std::uint64_t offset, std::size_t n, std::uint8_t* out) const override {
    if (offset > bytes_.size() || n > bytes_.size() - offset) {
      fail("parquet-read-failed", name_, offset, "read past the end of the data");
    }
    if (n) std::memcpy(out, bytes_.data() + offset, n);
  }

 private:
  std::span<const std::uint8_t> bytes_;
};

// One leaf column of the schema and where its chunks sit in each row group.
struct Leaf {
  ColumnDescriptor descriptor;
  std::size_t chunk_index = 0;  // position in RowGroup::columns
  int max_definition_level = 0;
};

struct Part {
  std::shared_ptr<const Source> source;
  std::unique_ptr<const Footer> footer;  // owns the footer's bytes
};

struct GroupRef {
  std::size_t part = 0;
  std::size_t group = 0;
};

ColumnDescriptor describe(const SchemaElement& e, bool nested, bool repeated) {
  ColumnDescriptor d;
  d.name = e.name;
  d.physical = static_cast<PhysicalType>(e.type.value_or(0));
  d.converted =
      e.converted_type ? static_cast<ConvertedType>(*e.converted_type) : ConvertedType::none;
  d.logical = e.logical;
  d.nullable = e.repetition.value_or(1) != 0;
  d.type_length = e.type_length;
  d.scale = e.scale.value_or(0);
  d.precision = e.precision.value_or(0);
  d.parquet_logical_bytes = e.logical_bytes;
  if (nested) {
    d.value_type = ValueType::unsupported;
    d.unsupported_reason = "nested";
    return d;
  }
  if (repeated) {
    d.value_type = ValueType::unsupported;
    d.unsupported_reason = "repeated";
    return d;
  }
  switch (d.physical) {
    case PhysicalType::boolean:
      d.value_type = ValueType::boolean;
      break;
    case PhysicalType::int32:
      d.value_type = ValueType::int32;
      break;
    case PhysicalType::int64:
      d.value_type = ValueType::int64;
      break;
    case PhysicalType::float32:
      d.value_type = ValueType::float32;
      break;
    case PhysicalType::float64:
      d.value_type = ValueType::float64;
      break;
    case PhysicalType::byte_array:
      d.value_type = ValueType::string;
      break;
    case PhysicalType::int96:
      d.value_type = ValueType::unsupported;
      d.unsupported_reason = "INT96 values";
      break;
    case PhysicalType::fixed_len_byte_array:
      d.value_type = ValueType::unsupported;
      d.unsupported_reason = "FIXED_LEN_BYTE_ARRAY values";
      break;
    default:
      d.value_type = ValueType::unsupported;
      d.unsupported_reason = "an unknown physical type";
      break;
  }
  return d;
}

// Walks the depth-first schema list, producing leaves in column-chunk order.
constexpr int kMaxSchemaDepth = 64;

void walk_schema(const std::vector<SchemaElement>& s, std::size_t& i, const std::string& prefix,
                 int def_level, int depth, std::vector<Leaf>& leaves, const std::string& file) {
  if (depth > kMaxSchemaDepth) {
    fail("parquet-corrupt-metadata", file, std::nullopt,
         fmt::format("the schema nests groups more than {} deep", kMaxSchemaDepth));
  }
  const bool nested = depth > 0;
  const SchemaElement& e = s[i++];
  const bool repeated = e.repetition.value_or(0) == 2;
  const int level = def_level + (e.repetition.value_or(0) != 0 ? 1 : 0);
  const std::string name = prefix.empty() ? e.name : prefix + "." + e.name;
  if (e.num_children > 0) {
    for (int c = 0; c < e.num_children; ++c) {
      if (i >= s.size()) {
        fail("parquet-corrupt-metadata", file, std::nullopt,
             "the schema lists fewer elements than its groups claim");
      }
      walk_schema(s, i, name, level, depth + 1, leaves, file);
    }
    return;
  }
  if (e.num_children < 0 || !e.type) {
    fail("parquet-corrupt-metadata", file, std::nullopt,
         fmt::format("schema element '{}' has neither a type nor children", e.name));
  }
  Leaf leaf;
  leaf.descriptor = describe(e, nested, repeated);
  leaf.descriptor.name = name;
  leaf.chunk_index = leaves.size();
  leaf.max_definition_level = level;
  leaves.push_back(std::move(leaf));
}

StatValue decode_stat(const std::string& bytes, const ColumnDescriptor& d) {
  switch (d.physical) {
    case PhysicalType::boolean:
      if (bytes.size() == 1) return bytes[0] != 0;
      break;
    case PhysicalType::int32:
      if (bytes.size() == 4) {
        std::int32_t v;
        std::memcpy(&v, bytes.data(), 4);
        const bool unsigned_ =
            d.converted == ConvertedType::uint_32 ||
            (d.logical.kind == LogicalType::Kind::integer && !d.logical.is_signed);
        return unsigned_ ? static_cast<std::int64_t>(static_cast<std::uint32_t>(v))
                         : static_cast<std::int64_t>(v);
      }
      break;
    case PhysicalType::int64:
      if (bytes.size() == 8) {
        std::int64_t v;
        std::memcpy(&v, bytes.data(), 8);
        return v;
      }
      break;
    case PhysicalType::float32:
      if (bytes.size() == 4) {
        float v;
        std::memcpy(&v, bytes.data(), 4);
        return static_cast<double>(v);
      }
      break;
    case PhysicalType::float64:
      if (bytes.size() == 8) {
        double v;
        std::memcpy(&v, bytes.data(), 8);
        return v;
      }
      break;
    case PhysicalType::byte_array:
      return bytes;
    default:
      break;
  }
  return std::monostate{};
}

ChunkInfo chunk_info(const ColumnMetaData& m, const ColumnDescriptor& d) {
  ChunkInfo c;
  c.codec = codec_name(m.codec);
  for (int e : m.encodings) c.encodings.push_back(encoding_name(e));
  c.num_values = m.num_values;
  c.compressed_bytes = m.total_compressed_size;
  c.uncompressed_bytes = m.total_uncompressed_size;
  for (const KeyValue& e : m.key_value_metadata) c.key_value_metadata.push_back({e.key, e.value});
  if (m.statistics) {
    const Statistics& s = *m.statistics;
    c.statistics.null_count = s.null_count;
    if (s.min_value && s.max_value) {
      c.statistics.min = decode_stat(*s.min_value, d);
      c.statistics.max = decode_stat(*s.max_value, d);
    } else if (s.min && s.max && d.physical != PhysicalType::byte_array &&
               !(d.logical.kind == LogicalType::Kind::integer && !d.logical.is_signed) &&
               !(static_cast<int>(d.converted) >= 11 && static_cast<int>(d.converted) <= 14)) {
      // The deprecated fields use signed order: right for signed numbers only.
      c.statistics.min = decode_stat(*s.min, d);
      c.statistics.max = decode_stat(*s.max, d);
    }
  }
  return c;
}

std::unique_ptr<const Footer> read_footer(const Source& src) {
  const std::string& file = src.name();
  const std::uint64_t size = src.size();
  if (size < 12) {
    fail("parquet-truncated", file, size,
         fmt::format("the file has {} bytes; a Parquet file has at least 12", size),
         "the file is truncated or is not a Parquet file");
  }
  std::uint8_t head[4], tail[8];
  src.read(0, 4, head);
  src.read(size - 8, 8, tail);
  if (std::memcmp(head, "PAR1", 4) != 0) {
    fail("parquet-bad-magic", file, 0, "the file does not start with the Parquet magic 'PAR1'",
         "this is not a Parquet file");
  }
  if (std::memcmp(tail + 4, "PARE", 4) == 0) {
    fail("parquet-encrypted", file, size - 4,
         "the file has an encrypted footer, which is not supported");
  }
  if (std::memcmp(tail + 4, "PAR1", 4) != 0) {
    fail("parquet-bad-magic", file, size - 4, "the file does not end with the Parquet magic 'PAR1'",
         "the file is truncated (an interrupted copy or write?) or is not a Parquet file");
  }
  std::uint32_t footer_len;
  std::memcpy(&footer_len, tail, 4);
  if (footer_len > size - 12) {
    fail("parquet-footer-out-of-bounds", file, size - 8,
         fmt::format("the footer claims {} bytes but the file has only {} before it", footer_len,
                     size - 12),
         "the file is truncated or corrupt");
  }
  const std::uint64_t footer_at = size - 8 - footer_len;
  detail::LargeBlock footer(footer_len);
  src.read(footer_at, footer_len, static_cast<std::uint8_t*>(footer.data()));
  auto parsed = std::make_unique<const Footer>(std::move(footer), footer_len, file, footer_at);
  const FileMetaData& m = parsed->meta();
  if (m.schema.empty())
    fail("parquet-corrupt-metadata", file, footer_at, "the footer has no schema");
  std::int64_t rows = 0;
  for (const RowGroup& g : m.row_groups) {
    if (g.num_rows < 0 || g.num_rows > std::numeric_limits<std::int64_t>::max() - rows) {
      fail("parquet-corrupt-metadata", file, footer_at, "a row group has an impossible row count");
    }
    rows += g.num_rows;
  }
  if (m.num_rows != rows) {
    fail("parquet-corrupt-metadata", file, footer_at,
         fmt::format("the footer says {} rows but its row groups hold {}", m.num_rows, rows));
  }
  return parsed;
}

std::vector<Leaf> leaves_of(const Footer& footer, const std::string& file) {
  const FileMetaData& m = footer.meta();
  std::vector<Leaf> leaves;
  const SchemaElement& root = m.schema[0];
  std::size_t i = 1;
  for (int c = 0; c < root.num_children; ++c) {
    if (i >= m.schema.size()) {
      fail("parquet-corrupt-metadata", file, std::nullopt,
           "the schema lists fewer columns than its root claims");
    }
    walk_schema(m.schema, i, "", 0, 0, leaves, file);
  }
  for (std::size_t g = 0; g < m.row_groups.size(); ++g) {
    if (footer.num_chunks(g) != leaves.size()) {
      fail("parquet-corrupt-metadata", file, std::nullopt,
           fmt::format("a row group has {} column chunks for {} schema columns",
                       footer.num_chunks(g), leaves.size()));
    }
  }
  return leaves;
}

// ---- column chunk decoding ----

// Scratch buffers reused from chunk to chunk and row group to row group: fresh
// multi-megabyte buffers cost a page fault per 4 KiB on every use, which would be
// most of the time spent reading (their first use is in huge pages: buffer.hpp).
// Pages decompress into `scratch`, which stays in cache, and are copied to their rows
// from there: zstd reads back what it has just written, and writing straight into the
// batch's values (out of cache on a large file) makes it slower than the copy costs.
struct Workspace {
  // Grown with an eighth of headroom: the column chunks of one file, a few percent
  // apart in size, share one allocation (a std::vector doubled, and copied, for a
  // chunk slightly larger than the first).
  detail::OverwrittenBuffer<std::uint8_t> chunk;
  detail::OverwrittenBuffer<std::uint8_t> scratch;
  std::vector<std::uint32_t> levels, idx;
  Decompressor decompressor;
};

class ChunkDecoder {
 public:
  ChunkDecoder(const Source& src, const ColumnMetaData& meta, const Leaf& leaf, std::int64_t rows,
               const ReaderOptions& options, Workspace& ws)
      : src_(src),
        meta_(meta),
        leaf_(leaf),
        rows_(static_cast<std::size_t>(rows)),
        options_(options),
        ws_(ws) {}

  // Decodes the chunk into `reuse`, whose vectors' capacity is kept.
  Column decode(Column reuse = {});
  // DOUBLE values go to `allocate(rows)` (called once the row count is checked)
  // instead of the Column's vector: for read_double_chunk. The returned Column then
  // carries only the validity.
  void decode_into(std::function<double*(std::size_t rows)> allocate) {
    allocate_ = std::move(allocate);
  }

 private:
  [[noreturn]] void page_fail(const std::string& code, const std::string& message) const {
    fail(code, src_.name(), page_offset_,
         fmt::format("column '{}': {}", leaf_.descriptor.name, message),
         "the file is damaged; re-export it, or check it with DuckDB");
  }
  template <class T>
  void decode_values(std::span<const std::uint8_t> data, int encoding, std::size_t n, T* out);
  void decode_strings(std::span<const std::uint8_t> data, int encoding, std::size_t n,
                      StringVector& out);
  void read_dictionary(std::span<const std::uint8_t> data, std::size_t n);
  void data_page(std::span<const std::uint8_t> values, std::span<const std::uint8_t> levels,
                 bool levels_prefixed, std::size_t n, int encoding);
  void indices(std::span<const std::uint8_t> data, std::size_t n, std::size_t dict_size);
  std::size_t read_levels(std::span<const std::uint8_t> levels, std::size_t n);
  template <class T>
  T* values_base(std::vector<T>& v) {
    if constexpr (std::is_same_v<T, double>) {
      if (direct_ != nullptr) return direct_;
    }
    return v.data();
  }
  void require_dictionary() const {
    if (!have_dict_)
      page_fail("parquet-missing-dictionary", "a dictionary-encoded page has no dictionary");
  }

  const Source& src_;
  const ColumnMetaData& meta_;
  const Leaf& leaf_;
  std::size_t rows_;
  const ReaderOptions& options_;
  std::uint64_t page_offset_ = 0;
  Column column_;
  std::size_t row_ = 0;  // rows decoded so far
  bool have_dict_ = false;
  ColumnValues dict_;
  Workspace& ws_;

  std::function<double*(std::size_t)> allocate_;  // see decode_into
  double* direct_ = nullptr;
};

void ChunkDecoder::indices(std::span<const std::uint8_t> data, std::size_t n,
                           std::size_t dict_size) {
  require_dictionary();
  if (data.empty()) {
    if (n == 0) return;
    page_fail("parquet-corrupt-page", "dictionary indices are missing");
  }
  const int width = data[0];
  if (width > 32) page_fail("parquet-corrupt-page", fmt::format("index bit width {}", width));
  ws_.idx.resize(n);
  RleDecoder dec(data.subspan(1), width);
  dec.decode(ws_.idx.data(), n);
  for (std::size_t i = 0; i < n; ++i) {
    if (ws_.idx[i] >= dict_size) {
      page_fail("parquet-dictionary-index",
                fmt::format("dictionary index {} is out of range (the dictionary has {} entries)",
                            ws_.idx[i], dict_size));
    }
  }
}

template <class T>
void ChunkDecoder::decode_values(std::span<const std::uint8_t> data, int encoding, std::size_t n,
                                 T* out) {
  switch (static_cast<Encoding>(encoding)) {
    case Encoding::plain:
      if constexpr (std::is_same_v<T, std::uint8_t>) {
        decode_plain_bool(data, out, n);
      } else {
        decode_plain<T>(data, out, n);
      }
      return;
    case Encoding::plain_dictionary:
    case Encoding::rle_dictionary: {
      require_dictionary();
      const auto& dict = std::get<std::vector<T>>(dict_);
      indices(data, n, dict.size());
      for (std::size_t i = 0; i < n; ++i) out[i] = dict[ws_.idx[i]];
      return;
    }
    case Encoding::rle:
      if constexpr (std::is_same_v<T, std::uint8_t>) {
        if (data.size() < 4) throw DecodeError("RLE booleans lack their length", 0);
        std::uint32_t len;
        std::memcpy(&len, data.data(), 4);
        if (len > data.size() - 4) throw DecodeError("RLE booleans run past the page", 0);
        ws_.idx.resize(n);
        RleDecoder(data.subspan(4, len), 1).decode(ws_.idx.data(), n);
        for (std::size_t i = 0; i < n; ++i) {
          // A repeated run stores its value in a whole byte: only 0 and 1 are booleans.
          if (ws_.idx[i] > 1) {
            throw DecodeError(fmt::format("an RLE run repeats {}, not a boolean", ws_.idx[i]), 0);
          }
          out[i] = static_cast<std::uint8_t>(ws_.idx[i]);
        }
        return;
      }
      break;
    case Encoding::delta_binary_packed:
      if constexpr (std::is_same_v<T, std::int32_t> || std::is_same_v<T, std::int64_t>) {
        decode_delta_binary_packed<T>(data, out, n);
        return;
      }
      break;
    case Encoding::byte_stream_split:
      if constexpr (!std::is_same_v<T, std::uint8_t>) {
        // The whole page body is the n values' byte streams.
        if (data.size() != n * sizeof(T)) {
          throw DecodeError(
              fmt::format("BYTE_STREAM_SPLIT page has {} bytes for {} values", data.size(), n), 0);
        }
        decode_byte_stream_split<T>(data, out, n);
        return;
      }
      break;
    default:
      break;
  }
  page_fail("parquet-unsupported-encoding",
            fmt::format("encoding {} is not supported for {} values", encoding_name(encoding),
                        to_string(leaf_.descriptor.physical)));
}

void ChunkDecoder::decode_strings(std::span<const std::uint8_t> data, int encoding, std::size_t n,
                                  StringVector& out) {
  switch (static_cast<Encoding>(encoding)) {
    case Encoding::plain:
      decode_plain_strings(data, n, out);
      return;
    case Encoding::plain_dictionary:
    case Encoding::rle_dictionary: {
      require_dictionary();
      const auto& dict = std::get<StringVector>(dict_);
      indices(data, n, dict.size());
      for (std::size_t i = 0; i < n; ++i) {
        out.push_back(dict[ws_.idx[i]]);
        // Long dictionary entries repeated by 1-bit indices can spell terabytes.
        if (out.byte_size() > options_.max_chunk_bytes) {
          page_fail("parquet-too-large",
                    "the strings of one column chunk exceed the reader's limit");
        }
      }
      return;
    }
    case Encoding::delta_length_byte_array:
      decode_delta_length_strings(data, n, out);
      return;
    case Encoding::delta_byte_array:
      decode_delta_strings(data, n, out, options_.max_chunk_bytes);
      return;
    default:
      break;
  }
  page_fail("parquet-unsupported-encoding",
            fmt::format("encoding {} is not supported for strings", encoding_name(encoding)));
}

void ChunkDecoder::read_dictionary(std::span<const std::uint8_t> data, std::size_t n) {
  // Every dictionary entry takes at least one byte (four for strings): a count
  // beyond that is corrupt, and checking it first bounds the allocation.
  if (n > data.size())
    page_fail("parquet-corrupt-page", "the dictionary claims more entries than bytes");
  dict_ = make_values(leaf_.descriptor.value_type);
  std::visit(
      [&](auto& d) {
        using V = std::decay_t<decltype(d)>;
        if constexpr (std::is_same_v<V, StringVector>) {
          decode_plain_strings(data, n, d);
        } else {
          d.resize(n);
          if constexpr (std::is_same_v<V, std::vector<std::uint8_t>>) {
            decode_plain_bool(data, d.data(), n);
          } else {
            decode_plain<typename V::value_type>(data, d.data(), n);
          }
        }
      },
      dict_);
  have_dict_ = true;
}

// The definition levels of a page's n rows (from row_ on): how many are present.
// Run by run: a run of defined values costs nothing, and the validity bytes exist only
// once a NULL has been seen (most columns have none).
std::size_t ChunkDecoder::read_levels(std::span<const std::uint8_t> lv, std::size_t n) {
  constexpr std::size_t kLevelBlock = 4096;
  ws_.levels.resize(kLevelBlock);
  RleDecoder levels_in(lv, bit_width_of(static_cast<std::uint64_t>(leaf_.max_definition_level)));
  const auto maxdef = static_cast<std::uint32_t>(leaf_.max_definition_level);
  const auto validity = [&]() -> std::uint8_t* {
    if (column_.validity.empty()) column_.validity.assign(rows_, 1);
    return column_.validity.data() + row_;
  };
  std::size_t present = 0;
  for (std::size_t i = 0; i < n;) {
    bool repeated = false;
    std::uint32_t level = 0;
    const std::size_t k =
        levels_in.next_values(ws_.levels.data(), std::min(n - i, kLevelBlock), &repeated, &level);
    if (repeated) {
      if (level == maxdef)
        present += k;
      else
        std::memset(validity() + i, 0, k);
    } else {
      std::size_t defined = 0;
      for (std::size_t j = 0; j < k; ++j) defined += ws_.levels[j] == maxdef ? 1 : 0;
      present += defined;
      if (defined != k) {
        std::uint8_t* v = validity() + i;
        for (std::size_t j = 0; j < k; ++j) v[j] = ws_.levels[j] == maxdef ? 1 : 0;
      }
    }
    i += k;
  }
  return present;
}

void ChunkDecoder::data_page(std::span<const std::uint8_t> values,
                             std::span<const std::uint8_t> levels, bool prefixed, std::size_t n,
                             int encoding) {
  if (n > rows_ - row_) {
    page_fail("parquet-corrupt-page",
              fmt::format("the pages hold more values than the row group's {} rows", rows_));
  }
  std::size_t present = n;
  const bool optional = leaf_.max_definition_level > 0;
  if (optional) {
    std::span<const std::uint8_t> lv = levels;
    if (prefixed) {
      if (lv.size() < 4) throw DecodeError("definition levels lack their length", 0);
      std::uint32_t len;
      std::memcpy(&len, lv.data(), 4);
      if (len > lv.size() - 4) throw DecodeError("definition levels run past the page", 0);
      lv = lv.subspan(4, len);
      values = values.subspan(4 + len);
    }
    present = read_levels(lv, n);
  }
  std::visit(
      [&](auto& out) {
        using V = std::decay_t<decltype(out)>;
        // A page of NULLs only has no values to decode: its value section may well be
        // empty (a v2 page's, when nothing but levels was written).
        if (present == 0) {
          if constexpr (std::is_same_v<V, StringVector>) {
            for (std::size_t i = 0; i < n; ++i) out.push_back(std::string_view{});
          } else {
            using T = typename V::value_type;
            T fill{};
            if constexpr (std::is_floating_point_v<T>) fill = std::numeric_limits<T>::quiet_NaN();
            std::fill_n(values_base(out) + row_, n, fill);
          }
          return;
        }
        if constexpr (std::is_same_v<V, StringVector>) {
          if (present == n) {
            decode_strings(values, encoding, n, out);
          } else {
            StringVector dense;
            decode_strings(values, encoding, present, dense);
            std::size_t j = 0;
            for (std::size_t i = 0; i < n; ++i) {
              out.push_back(column_.validity[row_ + i] ? dense[j++] : std::string_view{});
            }
          }
        } else {
          using T = typename V::value_type;
          T* dst = values_base(out) + row_;
          decode_values<T>(values, encoding, present, dst);
          if (present != n) {
            // Spread the dense values to their rows, back to front (in place).
            T fill{};
            if constexpr (std::is_floating_point_v<T>) fill = std::numeric_limits<T>::quiet_NaN();
            std::size_t j = present;
            for (std::size_t i = n; i-- > 0;) {
              dst[i] = column_.validity[row_ + i] ? dst[--j] : fill;
            }
          }
        }
      },
      column_.values);
  row_ += n;
}

Column ChunkDecoder::decode(Column reuse) {
  const std::string& file = src_.name();
  column_ = std::move(reuse);
  column_.descriptor = leaf_.descriptor;
  {
    ColumnValues fresh = make_values(leaf_.descriptor.value_type);
    if (column_.values.index() != fresh.index()) column_.values = std::move(fresh);
    if (auto* sv = std::get_if<StringVector>(&column_.values)) sv->clear();
  }
  column_.validity.clear();
  if (meta_.type != static_cast<int>(leaf_.descriptor.physical)) {
    fail("parquet-corrupt-metadata", file, std::nullopt,
         fmt::format("column '{}': the chunk's type differs from the schema's",
                     leaf_.descriptor.name));
  }
  if (!codec_supported(meta_.codec)) {
    fail("parquet-unsupported-codec", file, std::nullopt,
         fmt::format("column '{}' is compressed with {}, which is not supported",
                     leaf_.descriptor.name, codec_name(meta_.codec)));
  }
  // The chunk begins at its first page: the dictionary page, if any, else the first
  // data page. No page can begin inside the leading magic, so an offset below 4 marks
  // a page that is not there (a data page offset of 0 beside a dictionary page).
  std::int64_t start = meta_.data_page_offset;
  if (meta_.dictionary_page_offset && *meta_.dictionary_page_offset >= 4 &&
      (start < 4 || *meta_.dictionary_page_offset < start)) {
    start = *meta_.dictionary_page_offset;
  }
  const std::uint64_t size = src_.size();
  // A chunk of no rows holds no values: none of it is read, so its place is not
  // checked either (writers differ in what they put there).
  if (rows_ > 0 &&
      (start < 4 || meta_.total_compressed_size < 0 || static_cast<std::uint64_t>(start) > size ||
       static_cast<std::uint64_t>(meta_.total_compressed_size) >
           size - static_cast<std::uint64_t>(start))) {
    fail("parquet-chunk-out-of-bounds", file,
         static_cast<std::uint64_t>(std::max<std::int64_t>(start, 0)),
         fmt::format(
             "column '{}': the chunk at byte {} of {} bytes lies outside the file ({} bytes)",
             leaf_.descriptor.name, start, meta_.total_compressed_size, size),
         "the file is truncated or corrupt");
  }
  // Decoded size check before any allocation sized by the row count.
  std::size_t width = 1;
  switch (leaf_.descriptor.value_type) {
    case ValueType::int32:
    case ValueType::float32:
      width = 4;
      break;
    case ValueType::int64:
    case ValueType::float64:
      width = 8;
      break;
    case ValueType::string:
      width = 8;
      break;  // offsets
    default:
      break;
  }
  if (static_cast<std::uint64_t>(rows_) * (width + 1) > options_.max_chunk_bytes) {
    fail("parquet-too-large", file, static_cast<std::uint64_t>(start),
         fmt::format("column '{}': a row group of {} rows is larger than the reader's limit of {} "
                     "bytes per column chunk",
                     leaf_.descriptor.name, rows_, options_.max_chunk_bytes));
  }
  const auto chunk_len = rows_ == 0 ? 0 : static_cast<std::size_t>(meta_.total_compressed_size);
  std::visit(
      [&](auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, StringVector>) {
          v.reserve(rows_, 0);
        } else if (!allocate_) {
          v.resize(rows_);
        } else if constexpr (std::is_same_v<V, std::vector<double>>) {
          direct_ = allocate_(rows_);
        } else {
          throw std::logic_error("ChunkDecoder::decode_into: only for DOUBLE columns");
        }
      },
      column_.values);
  if (rows_ == 0) return std::move(column_);
  std::uint8_t* const bytes = ws_.chunk.get(chunk_len, chunk_len / 8);
  src_.read(static_cast<std::uint64_t>(start), chunk_len, bytes);
  const std::span<const std::uint8_t> buf(bytes, chunk_len);

  std::size_t pos = 0;
  std::uint64_t string_bytes = 0;
  while (row_ < rows_) {
    page_offset_ = static_cast<std::uint64_t>(start) + pos;
    if (pos >= chunk_len) {
      fail("parquet-truncated", file, page_offset_,
           fmt::format("column '{}': the chunk ends after {} of {} values", leaf_.descriptor.name,
                       row_, rows_),
           "the file is truncated or corrupt");
    }
    CompactReader hr(buf.subspan(pos), file, page_offset_, "page header");
    const PageHeader ph = read_page_header(hr);
    pos += hr.position();
    if (ph.compressed_page_size < 0 ||
        static_cast<std::size_t>(ph.compressed_page_size) > chunk_len - pos) {
      page_fail("parquet-page-out-of-bounds",
                fmt::format("a page of {} bytes runs past the end of its column chunk",
                            ph.compressed_page_size));
    }
    const auto body = buf.subspan(pos, static_cast<std::size_t>(ph.compressed_page_size));
    pos += static_cast<std::size_t>(ph.compressed_page_size);
    const auto page_type = static_cast<PageType>(ph.type);
    if (page_type == PageType::index_page) continue;
    if (page_type != PageType::data_page && page_type != PageType::data_page_v2 &&
        page_type != PageType::dictionary_page) {
      continue;  // unknown page kinds are skippable by design
    }
    if (ph.uncompressed_page_size < 0 ||
        static_cast<std::uint64_t>(ph.uncompressed_page_size) >
            max_expansion(meta_.codec, static_cast<std::uint64_t>(ph.compressed_page_size))) {
      page_fail(
          "parquet-page-too-large",
          fmt::format("a page of {} compressed bytes claims {} bytes uncompressed, more than {} "
                      "can produce",
                      ph.compressed_page_size, ph.uncompressed_page_size, codec_name(meta_.codec)));
    }
    const auto usize = static_cast<std::size_t>(ph.uncompressed_page_size);
    try {
      auto decompress_to = [&](std::span<const std::uint8_t> in, std::size_t out_size) {
        const std::span<std::uint8_t> out(ws_.scratch.get(out_size, out_size / 8), out_size);
        try {
          ws_.decompressor.run(meta_.codec, in, out);
        } catch (const CodecError& e) {
          page_fail("parquet-bad-compressed-data", e.what());
        }
        return std::span<const std::uint8_t>(out);
      };
      if (page_type == PageType::dictionary_page) {
        if (!ph.dictionary) page_fail("parquet-corrupt-page", "a dictionary page lacks its header");
        if (ph.dictionary->num_values < 0)
          page_fail("parquet-corrupt-page", "negative dictionary size");
        const auto data = decompress_to(body, usize);
        read_dictionary(data, static_cast<std::size_t>(ph.dictionary->num_values));
      } else if (page_type == PageType::data_page) {
        if (!ph.data) page_fail("parquet-corrupt-page", "a data page lacks its header");
        if (ph.data->num_values < 0) page_fail("parquet-corrupt-page", "negative value count");
        if (leaf_.max_definition_level > 0 &&
            ph.data->definition_level_encoding != static_cast<int>(Encoding::rle)) {
          page_fail("parquet-unsupported-encoding",
                    fmt::format("definition levels encoded {} (only RLE is supported)",
                                encoding_name(ph.data->definition_level_encoding)));
        }
        const auto n = static_cast<std::size_t>(ph.data->num_values);
        const auto data = decompress_to(body, usize);
        data_page(data, data, true, n, ph.data->encoding);
      } else {
        if (!ph.data_v2) page_fail("parquet-corrupt-page", "a V2 data page lacks its header");
        const DataPageHeaderV2& h = *ph.data_v2;
        if (h.num_values < 0 || h.definition_levels_byte_length < 0 ||
            h.repetition_levels_byte_length < 0) {
          page_fail("parquet-corrupt-page", "negative sizes in a V2 page header");
        }
        const std::size_t lv = static_cast<std::size_t>(h.definition_levels_byte_length) +
                               static_cast<std::size_t>(h.repetition_levels_byte_length);
        if (lv > body.size() || lv > usize) {
          page_fail("parquet-corrupt-page", "the levels of a V2 page are longer than the page");
        }
        // A flat column's repetition levels are all 0, of bit width 0: a section some
        // writers emit anyway (runs without value bytes) says nothing, and is skipped.
        const auto n = static_cast<std::size_t>(h.num_values);
        const bool compressed = h.is_compressed && meta_.codec != 0;
        const auto levels = body.subspan(static_cast<std::size_t>(h.repetition_levels_byte_length),
                                         static_cast<std::size_t>(h.definition_levels_byte_length));
        std::span<const std::uint8_t> values = body.subspan(lv);
        if (compressed) values = decompress_to(values, usize - lv);
        data_page(values, levels, false, n, h.encoding);
      }
    } catch (const DecodeError& e) {
      page_fail("parquet-corrupt-page", e.what());
    }
    if (auto* s = std::get_if<StringVector>(&column_.values)) {
      string_bytes = s->byte_size();
      if (string_bytes > options_.max_chunk_bytes) {
        page_fail("parquet-too-large", "the strings of one column chunk exceed the reader's limit");
      }
    }
  }
  return std::move(column_);
}

}  // namespace

struct ParquetReader::Impl {
  ReaderOptions options;
  std::vector<std::string> files;
  std::vector<Part> parts;
  std::vector<Leaf> leaves;
  std::vector<ColumnDescriptor> schema;
  std::vector<KeyValueEntry> kv;
  std::vector<GroupRef> groups;
  // [group][column], each made on first use (chunk()): a scan asks for a few columns
  // of files that have hundreds.
  // (Pointers: a footer of 163 row groups x 219 columns would otherwise hold 7 MB of
  // empty entries, all touched at open.)
  mutable std::vector<std::vector<std::unique_ptr<const ChunkInfo>>> chunks;
  mutable std::mutex chunks_mutex;
  std::int64_t num_rows = 0;
  mutable std::vector<Workspace> workspaces;  // one per decoding thread

  // The decoder of one chunk for read_chunk and read_double_chunk, after their checks.
  ChunkDecoder decoder(std::size_t group, const Leaf& leaf, std::size_t worker,
                       const char* caller) const {
    if (group >= groups.size()) {
      throw std::out_of_range(fmt::format("ParquetReader::{}: no such row group", caller));
    }
    if (worker >= workspaces.size()) {
      throw std::logic_error(fmt::format("ParquetReader::{}: worker not reserved", caller));
    }
    const GroupRef& ref = groups[group];
    const Part& part = parts[ref.part];
    return ChunkDecoder(*part.source, part.footer->column_meta(ref.group, leaf.chunk_index), leaf,
                        part.footer->meta().row_groups[ref.group].num_rows, options,
                        workspaces[worker]);
  }

  void add_part(std::shared_ptr<const Source> src) {
    Part p{src, read_footer(*src)};
    const FileMetaData& meta = p.footer->meta();
    std::vector<Leaf> l = leaves_of(*p.footer, src->name());
    if (parts.empty()) {
      leaves = std::move(l);
      for (const Leaf& leaf : leaves) schema.push_back(leaf.descriptor);
      for (const KeyValue& e : meta.key_value_metadata) kv.push_back({e.key, e.value});
    } else {
      bool same = l.size() == leaves.size();
      for (std::size_t i = 0; same && i < l.size(); ++i) {
        same = l[i].descriptor == leaves[i].descriptor;
      }
      if (!same) {
        fail("parquet-schema-mismatch", src->name(), std::nullopt,
             fmt::format("this part's schema differs from that of '{}'", files.front()),
             "every part file of a dataset directory must have the same columns and types");
      }
    }
    for (std::size_t g = 0; g < meta.row_groups.size(); ++g) {
      for (const Leaf& leaf : leaves) {
        if (!p.footer->has_meta_data(g, leaf.chunk_index)) {
          fail("parquet-corrupt-metadata", src->name(), std::nullopt,
               fmt::format("column '{}' of row group {} has no metadata", leaf.descriptor.name, g));
        }
      }
      chunks.emplace_back(leaves.size());
      groups.push_back({parts.size(), g});
    }
    num_rows += meta.num_rows;
    files.push_back(src->name());
    parts.push_back(std::move(p));
  }
};

ParquetReader::ParquetReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ParquetReader::ParquetReader(ParquetReader&&) noexcept = default;
ParquetReader& ParquetReader::operator=(ParquetReader&&) noexcept = default;
ParquetReader::~ParquetReader() = default;

ParquetReader ParquetReader::open(const std::string& path, ReaderOptions options) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path, ec)) {
      const std::string n = e.path().filename().string();
      if (e.is_regular_file() && n.size() > 8 && n.ends_with(".parquet") && n[0] != '.' &&
          n[0] != '_') {
        names.push_back(e.path().string());
      }
    }
    std::sort(names.begin(), names.end());
    // With a manifest, exactly the parts it lists, in its order (manifest.hpp).
    const std::optional<Manifest> manifest = read_manifest(path);
    std::size_t first_part = 0;
    if (manifest) {
      names = check_parts(path, *manifest, names);
      if (options.parts) {
        const auto [first, last] = *options.parts;
        if (first > last || last > names.size()) {
          throw std::out_of_range("ParquetReader::open: parts past the manifest's");
        }
        names = std::vector<std::string>(names.begin() + static_cast<std::ptrdiff_t>(first),
                                         names.begin() + static_cast<std::ptrdiff_t>(last));
        first_part = first;
      }
    }
    if (names.empty()) {
      fail("parquet-empty-directory", path, std::nullopt,
           "the directory holds no '*.parquet' part files");
    }
    for (std::size_t k = 0; k < names.size(); ++k) {
      const std::int64_t before = impl->num_rows;
      impl->add_part(std::make_shared<FileSource>(names[k]));
      if (manifest) {
        const ManifestPart& part = manifest->parts[first_part + k];
        if (static_cast<std::uint64_t>(impl->num_rows - before) != part.end - part.begin) {
          fail("dataset-part-changed", names[k], std::nullopt,
               fmt::format("part '{}' holds {} rows, not the {} that the manifest lists", part.file,
                           impl->num_rows - before, part.end - part.begin),
               "the part was replaced after the manifest was written: generate the dataset again");
        }
      }
    }
  } else {
    impl->add_part(std::make_shared<FileSource>(path));
  }
  return ParquetReader(std::move(impl));
}

const std::vector<ColumnDescriptor>& ParquetReader::schema() const { return impl_->schema; }
std::optional<std::size_t> ParquetReader::column_index(std::string_view name) const {
  for (std::size_t i = 0; i < impl_->schema.size(); ++i) {
    if (impl_->schema[i].name == name) return i;
  }
  return std::nullopt;
}
const std::vector<KeyValueEntry>& ParquetReader::key_value_metadata() const { return impl_->kv; }
std::int64_t ParquetReader::num_rows() const { return impl_->num_rows; }
std::size_t ParquetReader::num_row_groups() const { return impl_->groups.size(); }
std::int64_t ParquetReader::row_group_rows(std::size_t g) const {
  const GroupRef& r = impl_->groups.at(g);
  return impl_->parts[r.part].footer->meta().row_groups[r.group].num_rows;
}
const ChunkInfo& ParquetReader::chunk(std::size_t g, std::size_t c) const {
  std::unique_ptr<const ChunkInfo>& info = impl_->chunks.at(g).at(c);
  const std::lock_guard lock(impl_->chunks_mutex);
  if (!info) {
    const GroupRef& ref = impl_->groups[g];
    const Leaf& leaf = impl_->leaves[c];
    info = std::make_unique<const ChunkInfo>(chunk_info(
        impl_->parts[ref.part].footer->column_meta(ref.group, leaf.chunk_index), leaf.descriptor));
  }
  return *info;
}
int ParquetReader::format_version() const { return impl_->parts.front().footer->meta().version; }
const std::optional<std::string>& ParquetReader::created_by() const {
  return impl_->parts.front().footer->meta().created_by;
}
const std::vector<std::string>& ParquetReader::files() const { return impl_->files; }

Table ParquetReader::read_row_group(std::size_t g, std::span<const std::size_t> columns) const {
  Table t;
  read_row_group(g, columns, t);
  return t;
}

void ParquetReader::read_row_group(std::size_t g, std::span<const std::size_t> columns,
                                   Table& out) const {
  std::vector<Table> one(1);
  std::swap(one[0], out);
  read_row_groups(g, 1, columns, one);
  std::swap(one[0], out);
}

void ParquetReader::read_row_groups(std::size_t first, std::size_t count,
                                    std::span<const std::size_t> columns,
                                    std::vector<Table>& out) const {
  const std::vector<std::vector<std::size_t>> each(
      count, std::vector<std::size_t>(columns.begin(), columns.end()));
  read_row_groups(first, each, out);
}

namespace {

void require_supported(const Leaf& leaf, const std::string& file) {
  if (leaf.descriptor.value_type == ValueType::unsupported) {
    fail("parquet-unsupported-column", file, std::nullopt,
         fmt::format("column '{}' holds {}, which this reader does not support",
                     leaf.descriptor.name, leaf.descriptor.unsupported_reason),
         "only flat BOOLEAN, INT32, INT64, FLOAT, DOUBLE and BYTE_ARRAY columns can be read");
  }
}

}  // namespace

void ParquetReader::reserve_workers(std::size_t n) const {
  if (impl_->workspaces.size() < n) impl_->workspaces.resize(n);
}

void ParquetReader::read_chunk(std::size_t group, std::size_t column, Column& out,
                               std::size_t worker) const {
  const Leaf& leaf = impl_->leaves.at(column);
  require_supported(leaf, impl_->files.front());
  ChunkDecoder dec = impl_->decoder(group, leaf, worker, "read_chunk");
  out = dec.decode(std::move(out));  // validity empty unless it holds a NULL
}

double* DoubleChunk::allocate(std::size_t rows) {
  double* const storage = buffer_.get(rows);
  rows_ = rows;
  return storage;
}

void ParquetReader::read_double_chunk(std::size_t group, std::size_t column, DoubleChunk& out,
                                      std::size_t worker) const {
  const Leaf& leaf = impl_->leaves.at(column);
  if (leaf.descriptor.value_type != ValueType::float64) {
    throw std::logic_error("ParquetReader::read_double_chunk: not a DOUBLE column");
  }
  ChunkDecoder dec = impl_->decoder(group, leaf, worker, "read_double_chunk");
  out.rows_ = 0;
  dec.decode_into([&out](std::size_t rows) { return out.allocate(rows); });
  Column validity;
  validity.validity = std::move(out.validity_);
  out.validity_ = std::move(dec.decode(std::move(validity)).validity);
}

void ParquetReader::read_row_groups(std::size_t first,
                                    std::span<const std::vector<std::size_t>> per_group,
                                    std::vector<Table>& out) const {
  const std::size_t count = per_group.size();
  if (first > impl_->groups.size() || count > impl_->groups.size() - first) {
    throw std::out_of_range("ParquetReader::read_row_groups: no such row group");
  }
  for (const auto& columns : per_group) {
    for (std::size_t c : columns) require_supported(impl_->leaves.at(c), impl_->files.front());
  }
  out.resize(count);
  // Work items are (row group, column) pairs, handed out in file order.
  std::vector<std::pair<std::size_t, std::size_t>> work_items;
  for (std::size_t k = 0; k < count; ++k) {
    const GroupRef& ref = impl_->groups[first + k];
    out[k].num_rows = static_cast<std::size_t>(
        impl_->parts[ref.part].footer->meta().row_groups[ref.group].num_rows);
    out[k].columns.resize(per_group[k].size());
    for (std::size_t c = 0; c < per_group[k].size(); ++c) work_items.emplace_back(k, c);
  }
  const std::size_t items = work_items.size();
  exec::Executor* executor = impl_->options.executor;
  const std::size_t threads = std::max<std::size_t>(
      1, std::min<std::size_t>(executor != nullptr ? executor->threads() : 1, items));
  reserve_workers(threads);
  std::vector<std::exception_ptr> errors(items);
  std::atomic<std::size_t> next{0};
  // Task t decodes with worker t's scratch; items are handed out in file order.
  const auto work = [&](std::size_t t) {
    for (std::size_t i = next++; i < items; i = next++) {
      try {
        const auto [k, c] = work_items[i];
        read_chunk(first + k, per_group[k][c], out[k].columns[c], t);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  if (threads == 1) {
    work(0);
  } else {
    executor->parallel_for(threads, work);
  }
  // The first failing chunk in file order decides the error, whatever the timing.
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

Table ParquetReader::read_row_group(std::size_t g) const {
  std::vector<std::size_t> cols;
  for (std::size_t i = 0; i < impl_->schema.size(); ++i) {
    if (impl_->schema[i].value_type != ValueType::unsupported) cols.push_back(i);
  }
  return read_row_group(g, cols);
}

std::vector<std::size_t> ParquetReader::resolve(std::span<const std::string> names) const {
  std::vector<std::size_t> out;
  for (const std::string& n : names) {
    if (auto i = column_index(n)) {
      out.push_back(*i);
      continue;
    }
    std::vector<std::string> all;
    for (const ColumnDescriptor& d : impl_->schema) all.push_back(d.name);
    Diagnostic d;
    d.code = "parquet-unknown-column";
    d.span.file = impl_->files.front();
    d.message = fmt::format("the dataset has no column '{}'", n);
    if (auto m = closest_match(n, all)) d.hint = fmt::format("did you mean '{}'?", *m);
    throw InputError(std::move(d));
  }
  return out;
}

Table read_parquet_bytes(std::span<const std::uint8_t> bytes, const std::string& name,
                         ReaderOptions options) {
  auto owned = std::make_unique<ParquetReader::Impl>();
  owned->options = options;
  owned->add_part(std::make_shared<MemorySource>(bytes, name));
  const ParquetReader reader(std::move(owned));
  const ParquetReader::Impl& impl = *reader.impl_;
  reader.reserve_workers(1);
  // Every supported column of every row group, DOUBLE columns as a scan reads them
  // (read_double_chunk), the others as read_row_group does.
  Table all;
  DoubleChunk doubles;
  for (std::size_t g = 0; g < impl.groups.size(); ++g) {
    const RowGroup& rg = impl.parts[0].footer->meta().row_groups[g];
    Table t;
    for (std::size_t c = 0; c < impl.leaves.size(); ++c) {
      const ColumnDescriptor& d = impl.leaves[c].descriptor;
      if (d.value_type == ValueType::unsupported) continue;
      Column& column = t.columns.emplace_back();
      if (d.value_type != ValueType::float64) {
        reader.read_chunk(g, c, column, 0);
        continue;
      }
      reader.read_double_chunk(g, c, doubles, 0);
      column.descriptor = d;
      column.values = std::vector<double>(doubles.values(), doubles.values() + doubles.size());
      column.validity = doubles.validity();
    }
    if (g == 0) {
      all = std::move(t);
    } else {
      for (std::size_t c = 0; c < t.columns.size(); ++c) append_rows(all.columns[c], t.columns[c]);
    }
    all.num_rows += static_cast<std::size_t>(rg.num_rows);
  }
  return all;
}

}  // namespace mountscreen::io::parquet
