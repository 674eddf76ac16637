// Thrift compact protocol, the encoding of every Parquet footer and page header.
// Written from the Thrift compact protocol specification:
//  - integers are ZigZag varints (LEB128, 7 bits a byte, least significant first);
//  - a field header is one byte, delta of the field id (high nibble, 1..15) and the
//    type (low nibble), or a zero delta followed by the id as a ZigZag varint i16;
//  - booleans in struct fields are carried by the type nibble (1 true, 2 false);
//  - doubles are 8 bytes little endian; binary is a varint length then the bytes;
//  - a list header is one byte, size (high nibble, 15 = a varint follows) and the
//    element type (low nibble).
// The reader never reads past its span and never allocates: strings are views into
// the input. Corrupt input raises InputError `parquet-corrupt-thrift` with the byte
// offset in the file.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mountscreen::io::parquet {

enum class CType : std::uint8_t {
  stop = 0,
  bool_true = 1,
  bool_false = 2,
  i8 = 3,
  i16 = 4,
  i32 = 5,
  i64 = 6,
  dbl = 7,
  binary = 8,
  list = 9,
  set = 10,
  map = 11,
  structure = 12,
};

struct FieldHeader {
  std::int16_t id = 0;
  CType type = CType::stop;
};

struct ListHeader {
  CType element = CType::stop;
  std::uint32_t size = 0;
};

class CompactReader {
 public:
  // `data` is not owned and must outlive the reader. `file` and `base_offset` (the
  // file offset of data[0]) only label errors. `what` names the structure read
  // ("file footer", "page header") in messages.
  CompactReader(std::span<const std::uint8_t> data, std::string file, std::uint64_t base_offset,
                std::string what);

  void struct_begin();
  void struct_end();
  // Reads the next field header of the current struct; false at its STOP.
  bool next_field(FieldHeader& h);

  bool read_bool(const FieldHeader& h);  // a struct field's boolean (from its type)
  std::int8_t read_i8();
  std::int16_t read_i16();
  std::int32_t read_i32();
  std::int64_t read_i64();
  double read_double();
  std::string_view read_binary();
  ListHeader read_list_header();
  // Skips a value, checking its structure all the way down (wire types, lengths,
  // bounds, nesting). Well-formed values take a quick path over the raw bytes (see
  // thrift.cpp); anything else the general one, which raises the errors.
  void skip(CType type);
  // Skips a struct's fields, the reader at the first of them, as skip does, and tells
  // whether one has id `id`: for a caller that only needs to know that it is there.
  bool skip_struct_noting(std::int16_t id);

  // Throws `parquet-corrupt-thrift` unless `h.type` is `want` (booleans: either).
  void expect(const FieldHeader& h, CType want);
  [[noreturn]] void fail(const std::string& message) const;

  [[nodiscard]] std::size_t position() const { return pos_; }
  // Bytes not yet read: a bound on how many elements a list can still hold (each takes
  // at least one), so a damaged size never sizes an allocation.
  [[nodiscard]] std::size_t remaining() const { return data_.size() - pos_; }
  // The bytes [from, position()) already read.
  [[nodiscard]] std::string_view consumed_since(std::size_t from) const {
    return {reinterpret_cast<const char*>(data_.data() + from), pos_ - from};
  }

 private:
  std::uint64_t read_varint();
  std::uint8_t read_byte();
  void skip_depth(CType type, int depth);
  // The quick skip (thrift.cpp) of a value at `depth`, if it vouches for the value;
  // false, with nothing read, if not.
  [[nodiscard]] bool quick_allowed(int depth) const;
  bool quick_skip(CType type, int depth);

  std::span<const std::uint8_t> data_;
  std::size_t pos_ = 0;
  std::string file_;
  std::uint64_t base_;
  std::string what_;
  std::vector<std::int16_t> last_ids_;
  std::int16_t last_id_ = 0;
};

class CompactWriter {
 public:
  void struct_begin();
  void struct_end();  // writes STOP
  void field(std::int16_t id, CType type);
  void field_bool(std::int16_t id, bool v);
  void field_i32(std::int16_t id, std::int32_t v);
  void field_i64(std::int16_t id, std::int64_t v);
  void field_binary(std::int16_t id, std::string_view v);
  void list_header(CType element, std::uint32_t size);
  // Appends bytes that are already compact-protocol encoded (a whole struct).
  void write_raw(std::string_view bytes) { out_.append(bytes); }
  void write_i8(std::int8_t v) { out_.push_back(static_cast<char>(v)); }  // one raw byte
  void write_i32(std::int32_t v);
  void write_i64(std::int64_t v);
  void write_binary(std::string_view v);

  [[nodiscard]] const std::string& bytes() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  void varint(std::uint64_t v);
  std::string out_;
  std::vector<std::int16_t> last_ids_;
  std::int16_t last_id_ = 0;
};

}  // namespace mountscreen::io::parquet
