#include "engine/io/parquet/thrift.hpp"

#include <fmt/format.h>

#include <array>
#include <bit>
#include <cstring>

#include "engine/diag/diagnostic.hpp"

namespace mountscreen::io::parquet {

namespace {
constexpr int kMaxDepth = 32;  // Parquet's deepest struct nesting is about 6

std::int64_t unzigzag(std::uint64_t v) {
  return static_cast<std::int64_t>(v >> 1) ^ -static_cast<std::int64_t>(v & 1);
}
std::uint64_t zigzag(std::int64_t v) {
  return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63);
}

// ---- the quick skip ----
// Skipping is most of opening a wide file: read_file_metadata_deferred skips ~2,000
// column chunks of ~18 fields each, and the general path below (a call, a depth check
// and a bounds-checked read per byte) cost ~100 instructions a field. The quick skip
// walks a value over raw bytes instead and vouches for it only if the general path
// would accept exactly those bytes: every field header short, every varint ended
// within 10 bytes, every length and list size (here: of up to 5 varint bytes) within
// the data, nesting at most `levels` deep, and the value not within the last kRoom
// bytes of the data. Otherwise it returns false and the general path skips the value
// from its first byte, so what is accepted and every error raised are its own.

// What the quick skip does with a value, by wire type.
enum class Quick : std::uint8_t { stop, none, byte, varint, dbl, binary, list, structure, general };
constexpr Quick kOfType[16] = {Quick::stop,      Quick::none,    Quick::none,    Quick::byte,
                               Quick::varint,    Quick::varint,  Quick::varint,  Quick::dbl,
                               Quick::binary,    Quick::list,    Quick::list,    Quick::general,
                               Quick::structure, Quick::general, Quick::general, Quick::general};
// By field header byte: type 0 is a STOP whatever the high nibble (as next_field reads
// it); a zero delta means the id follows as a varint, left to the general path.
constexpr std::array<Quick, 256> kOfHeader = [] {
  std::array<Quick, 256> t{};
  for (std::size_t b = 0; b < t.size(); ++b) {
    t[b] = (b & 0x0f) == 0 ? Quick::stop : (b >> 4) == 0 ? Quick::general : kOfType[b & 0x0f];
  }
  return t;
}();
// Bytes a step may read unchecked: a field header, then a varint of up to 10 bytes or a
// length of up to 5.
constexpr std::ptrdiff_t kRoom = 16;
// How many structs and lists the quick skip opens one inside another, the value's own
// included (ColumnChunk > ColumnMetaData > a list of PageEncodingStats > its structs
// is 4). The general path refuses 32.
constexpr int kQuickLevels = 6;

static_assert(std::endian::native == std::endian::little, "varints are scanned 8 bytes at a time");

// A varint at q (kRoom bytes there): read_varint takes up to 10 bytes.
[[gnu::always_inline]] inline bool quick_varint(const std::uint8_t*& q) {
  std::uint64_t w;
  std::memcpy(&w, q, 8);
  const std::uint64_t ends = ~w & 0x8080808080808080U;  // bytes without a continuation bit
  if (ends != 0) {
    q += std::countr_zero(ends) / 8 + 1;
    return true;
  }
  for (int k = 8; k < 10; ++k) {
    if ((q[k] & 0x80) == 0) {
      q += k + 1;
      return true;
    }
  }
  return false;
}

// A length of at most 5 varint bytes (kRoom bytes at q).
[[gnu::always_inline]] inline bool quick_length(const std::uint8_t*& q, std::uint64_t& n) {
  n = 0;
  for (int k = 0; k < 5; ++k) {
    n |= static_cast<std::uint64_t>(q[k] & 0x7f) << (7 * k);
    if ((q[k] & 0x80) == 0) {
      q += k + 1;
      return true;
    }
  }
  return false;
}

bool fits(std::uint64_t n, const std::uint8_t* q, const std::uint8_t* end) {
  return n <= static_cast<std::uint64_t>(end - q);
}

// A number or a string (kRoom bytes at q). (This and quick_list are always inlined:
// GCC 12 otherwise makes a call of each field, which costs as much as the field.)
[[gnu::always_inline]] inline bool quick_scalar(Quick k, const std::uint8_t*& q,
                                                const std::uint8_t* end) {
  switch (k) {
    case Quick::byte:
      ++q;
      return true;
    case Quick::varint:
      return quick_varint(q);
    case Quick::dbl:
      q += 8;
      return true;
    case Quick::binary: {
      std::uint64_t n = 0;
      if (!quick_length(q, n) || !fits(n, q, end)) return false;
      q += n;
      return true;
    }
    default:
      return false;
  }
}

struct IgnoreIds {
  void operator()(std::int16_t /*id*/) const {}
};

template <class OnField>
bool quick_struct(const std::uint8_t*& q, const std::uint8_t* end, int levels, OnField&& on_field);

// A list or set of scalars or structs (kRoom bytes at q); a list of lists is the
// general path's. `levels`: the structs and lists that may open, this one included.
[[gnu::always_inline]] inline bool quick_list(const std::uint8_t*& q, const std::uint8_t* end,
                                              int levels) {
  if (levels <= 0) return false;
  const std::uint8_t h = *q++;
  const Quick e = kOfType[h & 0x0f];
  std::uint64_t n = h >> 4;
  if (n == 15 && !quick_length(q, n)) return false;
  if (!fits(n, q, end)) return false;  // read_list_header's check
  if (e == Quick::none) {              // booleans: a byte each in a list
    q += n;
    return true;
  }
  for (std::uint64_t j = 0; j < n; ++j) {
    if (end - q < kRoom) return false;
    const bool ok = e == Quick::structure ? quick_struct(q, end, levels - 1, IgnoreIds{})
                                          : quick_scalar(e, q, end);
    if (!ok) return false;
  }
  return true;
}

// A struct's fields through its STOP, q at the first; `on_field(id)` is told each id.
// `levels` as in quick_list.
template <class OnField>
bool quick_struct(const std::uint8_t*& q, const std::uint8_t* end, int levels, OnField&& on_field) {
  if (levels <= 0) return false;
  const std::uint8_t* r = q;  // a local: through the reference it was stored every field
  std::int16_t id = 0;
  while (end - r >= kRoom) {
    const std::uint8_t b = *r++;
    const Quick k = kOfHeader[b];
    // The kinds most frequent in a ColumnChunk first: numbers, strings, booleans.
    bool ok = true;
    if (k == Quick::varint) {
      ok = quick_varint(r);
    } else if (k == Quick::binary) {
      ok = quick_scalar(k, r, end);
    } else if (k == Quick::none) {
      // a boolean: the header is the value
    } else if (k == Quick::stop) {
      q = r;
      return true;
    } else if (k == Quick::list) {
      ok = quick_list(r, end, levels - 1);
    } else if (k == Quick::structure) {
      ok = quick_struct(r, end, levels - 1, IgnoreIds{});
    } else {
      ok = quick_scalar(k, r, end);  // false for a long header
    }
    if (!ok) return false;
    id = static_cast<std::int16_t>(id + (b >> 4));
    on_field(id);
  }
  return false;
}

// Any value but a boolean field's (which has no bytes), q at its first byte.
bool quick_value(CType t, const std::uint8_t*& q, const std::uint8_t* end) {
  if (end - q < kRoom) return false;
  const Quick k = kOfType[static_cast<std::uint8_t>(t) & 0x0f];
  switch (k) {
    case Quick::list:
      return quick_list(q, end, kQuickLevels);
    case Quick::structure:
      return quick_struct(q, end, kQuickLevels, IgnoreIds{});
    default:
      return quick_scalar(k, q, end);
  }
}

}  // namespace

CompactReader::CompactReader(std::span<const std::uint8_t> data, std::string file,
                             std::uint64_t base_offset, std::string what)
    : data_(data), file_(std::move(file)), base_(base_offset), what_(std::move(what)) {}

void CompactReader::fail(const std::string& message) const {
  Diagnostic d;
  d.code = "parquet-corrupt-thrift";
  d.span.file = file_;
  d.span.byte_offset = base_ + pos_;
  d.message = fmt::format("corrupt {}: {}", what_, message);
  d.hint = "the file is damaged or was not written by a Parquet writer";
  throw InputError(std::move(d));
}

std::uint8_t CompactReader::read_byte() {
  if (pos_ >= data_.size()) fail("unexpected end of data");
  return data_[pos_++];
}

std::uint64_t CompactReader::read_varint() {
  std::uint64_t v = 0;
  for (int shift = 0; shift < 70; shift += 7) {
    const std::uint8_t b = read_byte();
    v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
    if ((b & 0x80) == 0) return v;
  }
  fail("varint longer than 10 bytes");
}

void CompactReader::struct_begin() {
  if (last_ids_.size() >= kMaxDepth) fail("structures nested too deeply");
  last_ids_.push_back(last_id_);
  last_id_ = 0;
}

void CompactReader::struct_end() {
  last_id_ = last_ids_.empty() ? 0 : last_ids_.back();
  if (!last_ids_.empty()) last_ids_.pop_back();
}

bool CompactReader::next_field(FieldHeader& h) {
  const std::uint8_t b = read_byte();
  const auto type = static_cast<CType>(b & 0x0f);
  if (type == CType::stop) {
    h.type = CType::stop;
    return false;
  }
  if ((b & 0x0f) > 12) fail(fmt::format("unknown field type {}", b & 0x0f));
  const int delta = b >> 4;
  if (delta != 0) {
    h.id = static_cast<std::int16_t>(last_id_ + delta);
  } else {
    h.id = read_i16();
  }
  h.type = type;
  last_id_ = h.id;
  return true;
}

bool CompactReader::read_bool(const FieldHeader& h) { return h.type == CType::bool_true; }
std::int8_t CompactReader::read_i8() { return static_cast<std::int8_t>(read_byte()); }
std::int16_t CompactReader::read_i16() {
  const std::int64_t v = unzigzag(read_varint());
  if (v < INT16_MIN || v > INT16_MAX) fail("i16 out of range");
  return static_cast<std::int16_t>(v);
}
std::int32_t CompactReader::read_i32() {
  const std::int64_t v = unzigzag(read_varint());
  if (v < INT32_MIN || v > INT32_MAX) fail("i32 out of range");
  return static_cast<std::int32_t>(v);
}
std::int64_t CompactReader::read_i64() { return unzigzag(read_varint()); }
double CompactReader::read_double() {
  if (data_.size() - pos_ < 8) fail("unexpected end of data");
  double d;
  std::memcpy(&d, data_.data() + pos_, 8);
  pos_ += 8;
  return d;
}
std::string_view CompactReader::read_binary() {
  const std::uint64_t n = read_varint();
  if (n > data_.size() - pos_) fail(fmt::format("string of {} bytes runs past the end", n));
  std::string_view s(reinterpret_cast<const char*>(data_.data() + pos_), n);
  pos_ += n;
  return s;
}

ListHeader CompactReader::read_list_header() {
  const std::uint8_t b = read_byte();
  ListHeader h;
  h.element = static_cast<CType>(b & 0x0f);
  std::uint64_t n = b >> 4;
  if (n == 15) n = read_varint();
  // Every element takes at least one byte, so a longer list cannot fit.
  if (n > data_.size() - pos_) fail(fmt::format("list of {} elements runs past the end", n));
  h.size = static_cast<std::uint32_t>(n);
  return h;
}

void CompactReader::expect(const FieldHeader& h, CType want) {
  const bool is_bool = h.type == CType::bool_true || h.type == CType::bool_false;
  if (want == CType::bool_true || want == CType::bool_false) {
    if (is_bool) return;
  } else if (h.type == want) {
    return;
  }
  fail(fmt::format("field {} has wire type {}, expected {}", h.id, static_cast<int>(h.type),
                   static_cast<int>(want)));
}

bool CompactReader::quick_allowed(int depth) const {
  // A value the quick skip takes opens at most kQuickLevels structs and lists, so its
  // innermost values lie kQuickLevels below `depth`: where the general path could
  // refuse that nesting (skip_depth, struct_begin), it is the one to skip.
  return depth + kQuickLevels < kMaxDepth && last_ids_.size() + kQuickLevels < kMaxDepth;
}

bool CompactReader::quick_skip(CType type, int depth) {
  if (!quick_allowed(depth)) return false;
  const std::uint8_t* q = data_.data() + pos_;
  if (!quick_value(type, q, data_.data() + data_.size())) return false;
  pos_ = static_cast<std::size_t>(q - data_.data());
  return true;
}

void CompactReader::skip(CType type) {
  if (!quick_skip(type, 0)) skip_depth(type, 0);
}

bool CompactReader::skip_struct_noting(std::int16_t id) {
  if (quick_allowed(0)) {
    bool seen = false;
    const std::uint8_t* q = data_.data() + pos_;
    if (quick_struct(q, data_.data() + data_.size(), kQuickLevels,
                     [&](std::int16_t field) { seen = seen || field == id; })) {
      pos_ = static_cast<std::size_t>(q - data_.data());
      return seen;
    }
  }
  bool seen = false;
  struct_begin();
  FieldHeader h;
  while (next_field(h)) {
    seen = seen || h.id == id;
    skip(h.type);
  }
  struct_end();
  return seen;
}

void CompactReader::skip_depth(CType type, int depth) {
  if (depth > kMaxDepth) fail("structures nested too deeply");
  switch (type) {
    case CType::bool_true:
    case CType::bool_false:
      return;
    case CType::i8:
      read_byte();
      return;
    case CType::i16:
    case CType::i32:
    case CType::i64:
      read_varint();
      return;
    case CType::dbl:
      read_double();
      return;
    case CType::binary:
      read_binary();
      return;
    case CType::list:
    case CType::set: {
      const ListHeader h = read_list_header();
      for (std::uint32_t i = 0; i < h.size; ++i) {
        // In lists a boolean is one byte.
        if (h.element == CType::bool_true || h.element == CType::bool_false) {
          read_byte();
        } else if (!quick_skip(h.element, depth + 1)) {
          skip_depth(h.element, depth + 1);
        }
      }
      return;
    }
    case CType::map: {
      const std::uint64_t n = read_varint();
      if (n == 0) return;
      if (n > data_.size() - pos_) fail("map runs past the end");
      const std::uint8_t kv = read_byte();
      for (std::uint64_t i = 0; i < n; ++i) {
        skip_depth(static_cast<CType>(kv >> 4), depth + 1);
        skip_depth(static_cast<CType>(kv & 0x0f), depth + 1);
      }
      return;
    }
    case CType::structure: {
      struct_begin();
      FieldHeader h;
      while (next_field(h)) {
        if (!quick_skip(h.type, depth + 1)) skip_depth(h.type, depth + 1);
      }
      struct_end();
      return;
    }
    case CType::stop:
      break;
  }
  fail(fmt::format("cannot skip a value of wire type {}", static_cast<int>(type)));
}

// ---- writer ----

void CompactWriter::varint(std::uint64_t v) {
  while (v >= 0x80) {
    out_.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out_.push_back(static_cast<char>(v));
}

void CompactWriter::struct_begin() {
  last_ids_.push_back(last_id_);
  last_id_ = 0;
}
void CompactWriter::struct_end() {
  out_.push_back(0);
  last_id_ = last_ids_.back();
  last_ids_.pop_back();
}
void CompactWriter::field(std::int16_t id, CType type) {
  const int delta = id - last_id_;
  if (delta > 0 && delta <= 15) {
    out_.push_back(static_cast<char>((delta << 4) | static_cast<int>(type)));
  } else {
    out_.push_back(static_cast<char>(type));
    varint(zigzag(id));
  }
  last_id_ = id;
}
void CompactWriter::field_bool(std::int16_t id, bool v) {
  field(id, v ? CType::bool_true : CType::bool_false);
}
void CompactWriter::field_i32(std::int16_t id, std::int32_t v) {
  field(id, CType::i32);
  write_i32(v);
}
void CompactWriter::field_i64(std::int16_t id, std::int64_t v) {
  field(id, CType::i64);
  write_i64(v);
}
void CompactWriter::field_binary(std::int16_t id, std::string_view v) {
  field(id, CType::binary);
  write_binary(v);
}
void CompactWriter::list_header(CType element, std::uint32_t size) {
  if (size < 15) {
    out_.push_back(static_cast<char>((size << 4) | static_cast<unsigned>(element)));
  } else {
    out_.push_back(static_cast<char>(0xf0 | static_cast<unsigned>(element)));
    varint(size);
  }
}
void CompactWriter::write_i32(std::int32_t v) { varint(zigzag(v)); }
void CompactWriter::write_i64(std::int64_t v) { varint(zigzag(v)); }
void CompactWriter::write_binary(std::string_view v) {
  varint(v.size());
  out_.append(v);
}

}  // namespace mountscreen::io::parquet
