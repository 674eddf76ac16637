#include "engine/io/parquet/encoding.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstring>

namespace mountscreen::io::parquet {

static_assert(std::endian::native == std::endian::little, "the codec assumes a little-endian host");

int bit_width_of(std::uint64_t v) { return v == 0 ? 0 : 64 - std::countl_zero(v); }

namespace {

std::uint64_t read_uleb(std::span<const std::uint8_t> in, std::size_t& pos) {
  std::uint64_t v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    if (pos >= in.size()) throw DecodeError("encoded data end inside a varint", pos);
    const std::uint8_t b = in[pos++];
    v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
    if ((b & 0x80) == 0) return v;
  }
  throw DecodeError("varint longer than 10 bytes", pos);
}

std::int64_t read_zigzag(std::span<const std::uint8_t> in, std::size_t& pos) {
  const std::uint64_t v = read_uleb(in, pos);
  return static_cast<std::int64_t>(v >> 1) ^ -static_cast<std::int64_t>(v & 1);
}

// Reads `width` (<= 64) bits at bit offset `bit` of `p`, which has at least
// ceil((bit + width) / 8) bytes.
std::uint64_t read_bits(const std::uint8_t* p, std::size_t bit, int width, std::size_t size) {
  if (width == 0) return 0;
  std::size_t byte = bit >> 3;
  const int shift = static_cast<int>(bit & 7);
  if (byte + 8 <= size) {
    std::uint64_t w;
    std::memcpy(&w, p + byte, 8);
    std::uint64_t v = w >> shift;
    if (shift + width > 64) v |= static_cast<std::uint64_t>(p[byte + 8]) << (64 - shift);
    return width == 64 ? v : v & ((std::uint64_t{1} << width) - 1);
  }
  std::uint64_t v = 0;
  int got = 0;
  int s = shift;
  while (got < width) {
    const std::uint64_t b = byte < size ? p[byte] : 0;
    v |= (b >> s) << got;
    got += 8 - s;
    s = 0;
    ++byte;
  }
  return width == 64 ? v : v & ((std::uint64_t{1} << width) - 1);
}

}  // namespace

RleDecoder::RleDecoder(std::span<const std::uint8_t> data, int bit_width)
    : data_(data), bit_width_(bit_width) {
  if (bit_width < 0 || bit_width > 32)
    throw DecodeError(fmt::format("bit width {} > 32", bit_width), 0);
}

void RleDecoder::next_run() {
  const std::uint64_t header = read_uleb(data_, pos_);
  if (header & 1) {
    const std::uint64_t groups = header >> 1;
    const std::uint64_t bytes = groups * static_cast<std::uint64_t>(bit_width_);
    if (groups == 0) throw DecodeError("empty bit-packed run", pos_);
    // The last run may be cut short of its full groups; values past the data are
    // only an error if they are asked for (checked in decode()).
    rle_ = false;
    remaining_ = groups * 8;
    bit_pos_ = pos_ * 8;
    pos_ += static_cast<std::size_t>(std::min<std::uint64_t>(bytes, data_.size() - pos_));
  } else {
    rle_ = true;
    remaining_ = header >> 1;
    if (remaining_ == 0) throw DecodeError("empty RLE run", pos_);
    const int nbytes = (bit_width_ + 7) / 8;
    if (data_.size() - pos_ < static_cast<std::size_t>(nbytes)) {
      throw DecodeError("encoded data end inside an RLE run", pos_);
    }
    std::uint32_t v = 0;
    for (int i = 0; i < nbytes; ++i) v |= static_cast<std::uint32_t>(data_[pos_ + i]) << (8 * i);
    pos_ += static_cast<std::size_t>(nbytes);
    value_ = v;
  }
}

void RleDecoder::decode(std::uint32_t* out, std::size_t n) {
  while (n > 0) {
    if (remaining_ == 0) {
      if (pos_ >= data_.size()) throw DecodeError("encoded levels or indices end early", pos_);
      next_run();
    }
    const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(remaining_, n));
    if (rle_) {
      std::fill(out, out + k, value_);
    } else {
      const std::size_t end_bit = bit_pos_ + k * static_cast<std::size_t>(bit_width_);
      if ((end_bit + 7) / 8 > data_.size()) {
        throw DecodeError("bit-packed run ends past the data", data_.size());
      }
      for (std::size_t i = 0; i < k; ++i) {
        out[i] =
            static_cast<std::uint32_t>(read_bits(data_.data(), bit_pos_, bit_width_, data_.size()));
        bit_pos_ += static_cast<std::size_t>(bit_width_);
      }
    }
    out += k;
    n -= k;
    remaining_ -= k;
  }
}

std::size_t RleDecoder::next_values(std::uint32_t* out, std::size_t max, bool* repeated,
                                    std::uint32_t* value) {
  if (max == 0) return 0;
  if (remaining_ == 0) {
    if (pos_ >= data_.size()) throw DecodeError("encoded levels or indices end early", pos_);
    next_run();
  }
  const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(remaining_, max));
  *repeated = rle_;
  if (rle_) {
    *value = value_;
    remaining_ -= k;
    return k;
  }
  decode(out, k);
  return k;
}

void rle_encode(std::span<const std::uint32_t> v, int bit_width, std::string& out) {
  const auto uleb = [&](std::uint64_t x) {
    while (x >= 0x80) {
      out.push_back(static_cast<char>((x & 0x7f) | 0x80));
      x >>= 7;
    }
    out.push_back(static_cast<char>(x));
  };
  const int nbytes = (bit_width + 7) / 8;
  const std::size_t n = v.size();
  const auto run_at = [&](std::size_t i) {
    std::size_t j = i + 1;
    while (j < n && v[j] == v[i]) ++j;
    return j - i;
  };
  std::size_t i = 0;
  while (i < n) {
    const std::size_t run = run_at(i);
    if (run >= 8) {
      uleb(static_cast<std::uint64_t>(run) << 1);
      for (int b = 0; b < nbytes; ++b) out.push_back(static_cast<char>(v[i] >> (8 * b)));
      i += run;
      continue;
    }
    // Bit-packed groups of 8 until a long run starts at a group boundary.
    const std::size_t start = i;
    while (i < n && i - start < 63 * 8) {
      if ((i - start) % 8 == 0 && i > start && run_at(i) >= 8) break;
      ++i;
    }
    const std::size_t groups = (i - start + 7) / 8;
    uleb((static_cast<std::uint64_t>(groups) << 1) | 1);
    const std::size_t first = out.size();
    out.resize(first + groups * static_cast<std::size_t>(bit_width), '\0');
    auto* p = reinterpret_cast<std::uint8_t*>(out.data() + first);
    std::size_t bit = 0;
    for (std::size_t k = start; k < i; ++k) {
      for (int b = 0; b < bit_width; ++b, ++bit) {
        if ((v[k] >> b) & 1)
          p[bit >> 3] = static_cast<std::uint8_t>(p[bit >> 3] | (1u << (bit & 7)));
      }
    }
  }
}

template <class T>
std::size_t decode_plain(std::span<const std::uint8_t> in, T* out, std::size_t n) {
  if (n > in.size() / sizeof(T)) {
    throw DecodeError(
        fmt::format("{} values need {} bytes, the page has {}", n, n * sizeof(T), in.size()),
        in.size());
  }
  if (n) std::memcpy(out, in.data(), n * sizeof(T));
  return n * sizeof(T);
}

std::size_t decode_plain_bool(std::span<const std::uint8_t> in, std::uint8_t* out, std::size_t n) {
  const std::size_t bytes = (n + 7) / 8;
  if (bytes > in.size()) throw DecodeError("boolean values run past the page", in.size());
  for (std::size_t i = 0; i < n; ++i) out[i] = (in[i >> 3] >> (i & 7)) & 1;
  return bytes;
}

std::size_t decode_plain_strings(std::span<const std::uint8_t> in, std::size_t n,
                                 StringVector& out) {
  std::size_t pos = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (in.size() - pos < 4) throw DecodeError("string length runs past the page", pos);
    std::uint32_t len;
    std::memcpy(&len, in.data() + pos, 4);
    pos += 4;
    if (len > in.size() - pos) {
      throw DecodeError(fmt::format("string of {} bytes runs past the page", len), pos);
    }
    out.push_back(std::string_view(reinterpret_cast<const char*>(in.data() + pos), len));
    pos += len;
  }
  return pos;
}

template <class T>
std::size_t decode_delta_binary_packed(std::span<const std::uint8_t> in, T* out, std::size_t n) {
  using U = std::make_unsigned_t<T>;
  std::size_t pos = 0;
  const std::uint64_t block = read_uleb(in, pos);
  const std::uint64_t miniblocks = read_uleb(in, pos);
  const std::uint64_t total = read_uleb(in, pos);
  std::uint64_t prev = static_cast<std::uint64_t>(read_zigzag(in, pos));
  if (block == 0 || block % 128 != 0 || miniblocks == 0 || block % miniblocks != 0 ||
      (block / miniblocks) % 32 != 0 || block > (1u << 20)) {
    throw DecodeError(
        fmt::format("bad DELTA_BINARY_PACKED block {} / {} miniblocks", block, miniblocks), pos);
  }
  // Exactly the page's values: more would let a few bytes of zero-width miniblocks
  // spin through billions of values nobody asked for.
  if (total != n) {
    throw DecodeError(fmt::format("DELTA_BINARY_PACKED holds {} values, {} expected", total, n),
                      pos);
  }
  const std::uint64_t per_mini = block / miniblocks;
  std::size_t got = 0;
  if (total > 0 && n > 0) out[got++] = static_cast<T>(static_cast<U>(prev));
  // Values past `n` that the header announces are still consumed, to find the end.
  std::uint64_t left = total > 0 ? total - 1 : 0;
  while (left > 0) {
    const std::uint64_t min_delta = static_cast<std::uint64_t>(read_zigzag(in, pos));
    if (in.size() - pos < miniblocks) throw DecodeError("miniblock widths run past the page", pos);
    const std::size_t widths_at = pos;
    pos += miniblocks;
    for (std::uint64_t m = 0; m < miniblocks && left > 0; ++m) {
      const int w = in[widths_at + m];
      if (w > 64) throw DecodeError(fmt::format("miniblock bit width {}", w), widths_at + m);
      const std::uint64_t count = std::min(per_mini, left);
      const std::size_t full = static_cast<std::size_t>(per_mini * w / 8);
      const std::size_t need = static_cast<std::size_t>((count * w + 7) / 8);
      if (in.size() - pos < need) throw DecodeError("miniblock runs past the page", pos);
      const std::size_t avail = std::min(full, in.size() - pos);
      for (std::uint64_t k = 0; k < count; ++k) {
        const std::uint64_t d = read_bits(in.data() + pos, k * w, w, avail);
        prev += min_delta + d;
        if (got < n) out[got++] = static_cast<T>(static_cast<U>(prev));
      }
      pos += avail;
      left -= count;
    }
  }
  return pos;
}

std::size_t decode_delta_length_strings(std::span<const std::uint8_t> in, std::size_t n,
                                        StringVector& out) {
  std::vector<std::int32_t> lengths(n);
  std::size_t pos = decode_delta_binary_packed<std::int32_t>(in, lengths.data(), n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t len = lengths[i];
    if (len < 0 || static_cast<std::size_t>(len) > in.size() - pos) {
      throw DecodeError(fmt::format("string of {} bytes runs past the page", len), pos);
    }
    out.push_back(std::string_view(reinterpret_cast<const char*>(in.data() + pos), len));
    pos += static_cast<std::size_t>(len);
  }
  return pos;
}

std::size_t decode_delta_strings(std::span<const std::uint8_t> in, std::size_t n, StringVector& out,
                                 std::uint64_t max_bytes) {
  std::vector<std::int32_t> prefix(n);
  const std::size_t pos = decode_delta_binary_packed<std::int32_t>(in, prefix.data(), n);
  StringVector suffixes;
  const std::size_t used = decode_delta_length_strings(in.subspan(pos), n, suffixes);
  std::string prev, cur;
  std::uint64_t produced = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (prefix[i] < 0 || static_cast<std::size_t>(prefix[i]) > prev.size()) {
      throw DecodeError(fmt::format("prefix length {} longer than the previous string", prefix[i]),
                        pos);
    }
    cur.assign(prev, 0, static_cast<std::size_t>(prefix[i]));
    cur.append(suffixes[i]);
    // Shared prefixes let tiny input spell huge strings: bound what is produced.
    produced += cur.size();
    if (produced > max_bytes) {
      throw DecodeError(fmt::format("DELTA_BYTE_ARRAY strings exceed {} bytes", max_bytes), pos);
    }
    out.push_back(cur);
    prev.swap(cur);
  }
  return pos + used;
}

template <class T>
void decode_byte_stream_split(std::span<const std::uint8_t> in, T* out, std::size_t n) {
  constexpr std::size_t w = sizeof(T);
  if (n > in.size() / w) throw DecodeError("BYTE_STREAM_SPLIT values run past the page", in.size());
  auto* o = reinterpret_cast<std::uint8_t*>(out);
  for (std::size_t k = 0; k < w; ++k) {
    const std::uint8_t* s = in.data() + k * n;
    for (std::size_t i = 0; i < n; ++i) o[i * w + k] = s[i];
  }
}

template std::size_t decode_plain<std::int32_t>(std::span<const std::uint8_t>, std::int32_t*,
                                                std::size_t);
template std::size_t decode_plain<std::int64_t>(std::span<const std::uint8_t>, std::int64_t*,
                                                std::size_t);
template std::size_t decode_plain<float>(std::span<const std::uint8_t>, float*, std::size_t);
template std::size_t decode_plain<double>(std::span<const std::uint8_t>, double*, std::size_t);
template std::size_t decode_delta_binary_packed<std::int32_t>(std::span<const std::uint8_t>,
                                                              std::int32_t*, std::size_t);
template std::size_t decode_delta_binary_packed<std::int64_t>(std::span<const std::uint8_t>,
                                                              std::int64_t*, std::size_t);
template void decode_byte_stream_split<std::int32_t>(std::span<const std::uint8_t>, std::int32_t*,
                                                     std::size_t);
template void decode_byte_stream_split<std::int64_t>(std::span<const std::uint8_t>, std::int64_t*,
                                                     std::size_t);
template void decode_byte_stream_split<float>(std::span<const std::uint8_t>, float*, std::size_t);
template void decode_byte_stream_split<double>(std::span<const std::uint8_t>, double*, std::size_t);

}  // namespace mountscreen::io::parquet
