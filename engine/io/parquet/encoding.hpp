// Parquet value and level encodings, written from parquet-format's Encodings.md.
// All multi-byte values are little endian. Decoders read only inside the span they
// are given and throw DecodeError (with the position inside that span) when the data
// run out or are inconsistent; they never size an allocation from a count they have
// not checked against the data.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/io/table.hpp"

namespace mountscreen::io::parquet {

class DecodeError : public std::runtime_error {
 public:
  DecodeError(const std::string& what, std::size_t position)
      : std::runtime_error(what), position_(position) {}
  [[nodiscard]] std::size_t position() const { return position_; }

 private:
  std::size_t position_;
};

// Bits needed to store `max_value` (0 for 0).
int bit_width_of(std::uint64_t max_value);

// The RLE / bit-packing hybrid (levels, dictionary indices, RLE booleans):
//   run := varint header; header & 1 ? (header >> 1) groups of 8 bit-packed values
//                                    : (header >> 1) repeats of one value stored in
//                                      ceil(bit_width / 8) bytes.
class RleDecoder {
 public:
  RleDecoder(std::span<const std::uint8_t> data, int bit_width);
  // Decodes exactly `n` values; throws DecodeError when the data end first.
  void decode(std::uint32_t* out, std::size_t n);
  // The next at most `max` values, a run at a time: a repeated run is returned as
  // its count with `*repeated` set and its value in `*value`, without writing `out`
  // (definition levels of a chunk without NULLs are one such run: nothing is
  // materialised); a bit-packed run writes its values to `out`. Returns 0 only when
  // `max` is 0; throws DecodeError when the data end first.
  std::size_t next_values(std::uint32_t* out, std::size_t max, bool* repeated,
                          std::uint32_t* value);
  [[nodiscard]] std::size_t position() const { return pos_; }

 private:
  void next_run();
  std::span<const std::uint8_t> data_;
  int bit_width_;
  std::size_t pos_ = 0;
  bool rle_ = false;
  std::uint64_t remaining_ = 0;  // values left in the current run
  std::uint32_t value_ = 0;      // RLE value
  std::size_t bit_pos_ = 0;      // bit-packed: bit offset of the next value in data_
};

// Appends the hybrid encoding of `values` (no length prefix) to `out`.
void rle_encode(std::span<const std::uint32_t> values, int bit_width, std::string& out);

// PLAIN fixed-width values; returns bytes consumed.
template <class T>
std::size_t decode_plain(std::span<const std::uint8_t> in, T* out, std::size_t n);
// PLAIN booleans: bit-packed, least significant bit first.
std::size_t decode_plain_bool(std::span<const std::uint8_t> in, std::uint8_t* out, std::size_t n);
// PLAIN BYTE_ARRAY: 4-byte length then bytes, per value.
std::size_t decode_plain_strings(std::span<const std::uint8_t> in, std::size_t n,
                                 StringVector& out);

// DELTA_BINARY_PACKED for INT32 / INT64 (wrapping arithmetic, as the spec requires).
template <class T>
std::size_t decode_delta_binary_packed(std::span<const std::uint8_t> in, T* out, std::size_t n);
std::size_t decode_delta_length_strings(std::span<const std::uint8_t> in, std::size_t n,
                                        StringVector& out);
// DELTA_BYTE_ARRAY; throws once the decoded strings exceed `max_bytes` in total.
std::size_t decode_delta_strings(std::span<const std::uint8_t> in, std::size_t n, StringVector& out,
                                 std::uint64_t max_bytes = std::uint64_t{1} << 32);
// BYTE_STREAM_SPLIT: byte k of value i is at in[k * n + i].
template <class T>
void decode_byte_stream_split(std::span<const std::uint8_t> in, T* out, std::size_t n);

}  // namespace mountscreen::io::parquet
