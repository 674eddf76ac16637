#include "engine/io/parquet/encoding.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace mountscreen::io::parquet {
namespace {

std::span<const std::uint8_t> u8(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(Rle, KnownBytesFromTheSpec) {
  // Encodings.md's bit-packing example: 0..7 with bit width 3 packs to 88 C6 FA.
  const std::string packed("\x03\x88\xc6\xfa", 4);  // header 3 = one group, bit-packed
  std::vector<std::uint32_t> out(8);
  RleDecoder(u8(packed), 3).decode(out.data(), 8);
  EXPECT_EQ(out, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  // An RLE run: header 100<<1, value 5 in one byte.
  const std::string run("\xc8\x01\x05", 3);
  std::vector<std::uint32_t> r(100);
  RleDecoder(u8(run), 3).decode(r.data(), 100);
  EXPECT_EQ(r, std::vector<std::uint32_t>(100, 5));
  std::vector<std::uint32_t> more(101);
  EXPECT_THROW(RleDecoder(u8(run), 3).decode(more.data(), 101), DecodeError);
}

TEST(Rle, EncoderRoundTripsMixedRuns) {
  std::mt19937 rng(3);
  for (const int width : {1, 2, 5, 13, 32}) {
    std::vector<std::uint32_t> v;
    const std::uint64_t mask = width == 32 ? 0xffffffffu : (1u << width) - 1;
    for (int block = 0; block < 50; ++block) {
      const std::uint32_t x = static_cast<std::uint32_t>(rng() & mask);
      const int len = static_cast<int>(rng() % 20);
      for (int i = 0; i < len; ++i)
        v.push_back(rng() % 3 ? x : static_cast<std::uint32_t>(rng() & mask));
    }
    std::string enc;
    rle_encode(v, width, enc);
    std::vector<std::uint32_t> back(v.size());
    RleDecoder(u8(enc), width).decode(back.data(), back.size());
    EXPECT_EQ(back, v) << "width " << width;
  }
  EXPECT_EQ(bit_width_of(0), 0);
  EXPECT_EQ(bit_width_of(1), 1);
  EXPECT_EQ(bit_width_of(255), 8);
  EXPECT_EQ(bit_width_of(256), 9);
}

TEST(Rle, NextValuesReportsRepeatedRunsWithoutWritingThem) {
  // A run of 100 fives, then the spec's bit-packed 0..7 (width 3), then 3 sevens.
  const std::string enc(
      "\xc8\x01\x05"
      "\x03\x88\xc6\xfa"
      "\x06\x07",
      9);
  RleDecoder d(u8(enc), 3);
  std::vector<std::uint32_t> out(64, 99);
  bool repeated = false;
  std::uint32_t value = 0;
  // Bounded by max: the 100-run comes back as 60 + 40, and `out` is untouched.
  EXPECT_EQ(d.next_values(out.data(), 60, &repeated, &value), 60u);
  EXPECT_TRUE(repeated);
  EXPECT_EQ(value, 5u);
  EXPECT_EQ(d.next_values(out.data(), 64, &repeated, &value), 40u);
  EXPECT_TRUE(repeated);
  EXPECT_EQ(out, std::vector<std::uint32_t>(64, 99));
  EXPECT_EQ(d.next_values(out.data(), 64, &repeated, &value), 8u);
  EXPECT_FALSE(repeated);
  EXPECT_EQ(std::vector<std::uint32_t>(out.begin(), out.begin() + 8),
            (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(d.next_values(out.data(), 0, &repeated, &value), 0u);
  EXPECT_EQ(d.next_values(out.data(), 64, &repeated, &value), 3u);
  EXPECT_TRUE(repeated);
  EXPECT_EQ(value, 7u);
  EXPECT_THROW(d.next_values(out.data(), 1, &repeated, &value), DecodeError);
}

TEST(Rle, NextValuesAgreesWithDecodeOnRandomRuns) {
  std::mt19937 rng(11);
  for (const int width : {1, 3, 9}) {
    std::vector<std::uint32_t> v;
    for (int block = 0; block < 200; ++block) {
      const auto x = static_cast<std::uint32_t>(rng() & ((1u << width) - 1));
      const int len = static_cast<int>(rng() % 40);
      for (int i = 0; i < len; ++i)
        v.push_back(rng() % 4 ? x : static_cast<std::uint32_t>(rng() & 1));
    }
    std::string enc;
    rle_encode(v, width, enc);
    RleDecoder d(u8(enc), width);
    std::vector<std::uint32_t> back, buf(7);
    while (back.size() < v.size()) {
      bool repeated = false;
      std::uint32_t value = 0;
      const std::size_t k = d.next_values(
          buf.data(), std::min<std::size_t>(7, v.size() - back.size()), &repeated, &value);
      ASSERT_GT(k, 0u);
      for (std::size_t i = 0; i < k; ++i) back.push_back(repeated ? value : buf[i]);
    }
    EXPECT_EQ(back, v) << "width " << width;
  }
}

TEST(DeltaBinaryPacked, KnownAnswerFromTheSpec) {
  // Encodings.md example 1: 1 2 3 4 5 — header (block 128, 4 miniblocks, 5 values,
  // first 1), min delta 1, widths 0 0 0 0, no miniblock bytes.
  const std::string enc("\x80\x01\x04\x05\x02\x02\x00\x00\x00\x00", 10);
  std::int32_t out[5];
  EXPECT_EQ(decode_delta_binary_packed<std::int32_t>(u8(enc), out, 5), enc.size());
  EXPECT_EQ(std::vector<std::int32_t>(out, out + 5), (std::vector<std::int32_t>{1, 2, 3, 4, 5}));
  // Example 2: 7 5 3 1 2 3 4 5: deltas -2 -2 -2 1 1 1 1, min delta -2, relative
  // 0 0 0 3 3 3 3 in 2 bits: bytes 0xC0 0xFF (then padding to 32 values = 8 bytes).
  std::string enc2("\x80\x01\x04\x08\x0e\x03\x02\x00\x00\x00", 10);
  enc2 += std::string("\xc0\x3f", 2) + std::string(6, '\0');
  std::int64_t o2[8];
  decode_delta_binary_packed<std::int64_t>(u8(enc2), o2, 8);
  EXPECT_EQ(std::vector<std::int64_t>(o2, o2 + 8),
            (std::vector<std::int64_t>{7, 5, 3, 1, 2, 3, 4, 5}));
  EXPECT_THROW(decode_delta_binary_packed<std::int64_t>(u8(enc2.substr(0, 11)), o2, 8),
               DecodeError);
}

TEST(Plain, BoundsAreChecked) {
  const std::string four("\x01\x00\x00\x00", 4);
  std::int32_t v[2];
  EXPECT_EQ(decode_plain<std::int32_t>(u8(four), v, 1), 4u);
  EXPECT_EQ(v[0], 1);
  EXPECT_THROW(decode_plain<std::int32_t>(u8(four), v, 2), DecodeError);
  StringVector s;
  const std::string str("\x02\x00\x00\x00hi\x09\x00\x00\x00x", 11);
  EXPECT_THROW(decode_plain_strings(u8(str), 2, s), DecodeError);
  std::uint8_t b[10];
  EXPECT_EQ(decode_plain_bool(u8(std::string("\x05\x01", 2)), b, 9), 2u);
  EXPECT_EQ(std::vector<std::uint8_t>(b, b + 9),
            (std::vector<std::uint8_t>{1, 0, 1, 0, 0, 0, 0, 0, 1}));
}

TEST(ByteStreamSplit, InterleavesBytes) {
  const float in[3] = {1.0f, -2.5f, std::numeric_limits<float>::max()};
  std::string enc(12, '\0');
  const auto* p = reinterpret_cast<const std::uint8_t*>(in);
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 3; ++i)
      enc[static_cast<std::size_t>(k * 3 + i)] = static_cast<char>(p[i * 4 + k]);
  float out[3];
  decode_byte_stream_split<float>(u8(enc), out, 3);
  EXPECT_EQ(std::vector<float>(out, out + 3), std::vector<float>(in, in + 3));
}

TEST(DeltaStrings, PrefixesAndSuffixes) {
  // DELTA_BYTE_ARRAY of "ab", "abc", "b": prefixes 0 2 0, suffixes "ab" "c" "b".
  // Encoded with the spec's DELTA_BINARY_PACKED layout (block 128, 4 miniblocks).
  auto dbp = [](std::vector<std::int32_t> v) {
    // Only for tiny inputs: first value, then one block with width 8 per miniblock.
    std::string s("\x80\x01\x04", 3);
    s.push_back(static_cast<char>(v.size()));
    const auto zz = [](std::int64_t x) { return static_cast<char>((x << 1) ^ (x >> 63)); };
    s.push_back(zz(v[0]));
    if (v.size() > 1) {
      std::int32_t mind = v[1] - v[0];
      for (std::size_t i = 1; i < v.size(); ++i) mind = std::min(mind, v[i] - v[i - 1]);
      s.push_back(zz(mind));
      s += std::string("\x08\x00\x00\x00", 4);
      std::string mb(32, '\0');
      for (std::size_t i = 1; i < v.size(); ++i)
        mb[i - 1] = static_cast<char>(v[i] - v[i - 1] - mind);
      s += mb;
    }
    return s;
  };
  const std::string enc = dbp({0, 2, 0}) + dbp({2, 1, 1}) + "abcb";
  StringVector out;
  EXPECT_EQ(decode_delta_strings(u8(enc), 3, out), enc.size());
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0], "ab");
  EXPECT_EQ(out[1], "abc");
  EXPECT_EQ(out[2], "b");
  const std::string bad = dbp({0, 5, 0}) + dbp({2, 1, 1}) + "abcb";  // prefix 5 > 2
  StringVector o2;
  EXPECT_THROW(decode_delta_strings(u8(bad), 3, o2), DecodeError);
}

}  // namespace
}  // namespace mountscreen::io::parquet
