#include "engine/io/parquet/codec.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <random>

namespace mountscreen::io::parquet {
namespace {

std::string sample() {
  std::string s;
  std::mt19937 rng(1);
  for (int i = 0; i < 20000; ++i) s += static_cast<char>('a' + rng() % 4);
  return s;
}

std::span<const std::uint8_t> u8(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(Codec, WrittenCodecsRoundTrip) {
  const std::string in = sample();
  for (const Codec c : {Codec::uncompressed, Codec::snappy, Codec::zstd}) {
    std::string packed;
    compress(c, u8(in), packed, 3);
    std::vector<std::uint8_t> out(in.size());
    decompress(static_cast<int>(c), u8(packed), out);
    EXPECT_EQ(std::string(out.begin(), out.end()), in) << codec_name(static_cast<int>(c));
    EXPECT_LE(in.size(), max_expansion(static_cast<int>(c), packed.size()));
  }
}

TEST(Codec, GzipFromZlib) {
  // An independent compressor (zlib's gzip framing) for the GZIP reader.
  const std::string in = sample();
  z_stream z{};
  ASSERT_EQ(deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::string out(deflateBound(&z, in.size()) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  ASSERT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
  out.resize(z.total_out);
  deflateEnd(&z);
  std::vector<std::uint8_t> back(in.size());
  decompress(static_cast<int>(Codec::gzip), u8(out), back);
  EXPECT_EQ(std::string(back.begin(), back.end()), in);
  // Asking for one byte more than the stream holds is an error, not a silent pad.
  std::vector<std::uint8_t> bigger(in.size() + 1);
  EXPECT_THROW(decompress(static_cast<int>(Codec::gzip), u8(out), bigger), CodecError);
}

TEST(Codec, WrongSizesAndGarbageFail) {
  const std::string in = sample();
  std::string packed;
  compress(Codec::zstd, u8(in), packed, 1);
  std::vector<std::uint8_t> small(in.size() - 1);
  EXPECT_THROW(decompress(static_cast<int>(Codec::zstd), u8(packed), small), CodecError);
  const std::string junk = "definitely not compressed";
  std::vector<std::uint8_t> out(100);
  for (const Codec c :
       {Codec::snappy, Codec::gzip, Codec::zstd, Codec::lz4_raw, Codec::lz4, Codec::brotli}) {
    EXPECT_THROW(decompress(static_cast<int>(c), u8(junk), out), CodecError)
        << codec_name(static_cast<int>(c));
  }
  EXPECT_THROW(decompress(static_cast<int>(Codec::lzo), u8(junk), out), CodecError);
  EXPECT_FALSE(codec_supported(static_cast<int>(Codec::lzo)));
  EXPECT_EQ(max_expansion(static_cast<int>(Codec::uncompressed), 10), 10u);
}

TEST(Codec, ZstdInPlace) {
  // Half compressible, half random: both literal and raw blocks, several frames' worth
  // of 128 KiB blocks.
  std::string in = sample();
  std::mt19937_64 rng(7);
  while (in.size() < 700000) in += static_cast<char>(in.size() % 3 == 0 ? rng() : 'x');
  std::string packed;
  compress(Codec::zstd, u8(in), packed, 3);
  const std::size_t room = in_place_margin(static_cast<int>(Codec::zstd), in.size());
  ASSERT_GT(room, std::size_t{128} << 10);
  EXPECT_EQ(in_place_margin(static_cast<int>(Codec::snappy), in.size()), 0u);
  Decompressor d;
  // The compressed bytes at the end of a buffer with the bound's room: the output
  // lands at its start, over them.
  std::vector<std::uint8_t> buf(in.size() + room);
  std::memcpy(buf.data() + buf.size() - packed.size(), packed.data(), packed.size());
  const std::span<const std::uint8_t> at_end(buf.data() + buf.size() - packed.size(),
                                             packed.size());
  ASSERT_TRUE(d.run_in_place(static_cast<int>(Codec::zstd), at_end, buf.data(), in.size()));
  EXPECT_EQ(std::string(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(in.size())), in);
  // Too little room (the compressed bytes end right after the output): refused,
  // nothing written.
  std::vector<std::uint8_t> tight(std::max(in.size(), packed.size()) + 16);
  std::memcpy(tight.data() + tight.size() - packed.size(), packed.data(), packed.size());
  const std::vector<std::uint8_t> before = tight;
  const std::span<const std::uint8_t> tight_end(tight.data() + tight.size() - packed.size(),
                                                packed.size());
  EXPECT_FALSE(d.run_in_place(static_cast<int>(Codec::zstd), tight_end, tight.data(), in.size()));
  EXPECT_EQ(tight, before);
  // Other codecs never decompress in place.
  std::string snappy;
  compress(Codec::snappy, u8(in), snappy, 0);
  std::vector<std::uint8_t> sbuf(in.size() + room + snappy.size());
  std::memcpy(sbuf.data() + sbuf.size() - snappy.size(), snappy.data(), snappy.size());
  EXPECT_FALSE(d.run_in_place(
      static_cast<int>(Codec::snappy),
      std::span<const std::uint8_t>(sbuf.data() + sbuf.size() - snappy.size(), snappy.size()),
      sbuf.data(), in.size()));
  // Corrupt frames in place: an error, as out of place.
  std::string bad = packed;
  bad[bad.size() / 2] = static_cast<char>(bad[bad.size() / 2] ^ 0x55);
  bad[bad.size() / 3] = static_cast<char>(bad[bad.size() / 3] ^ 0x55);
  std::vector<std::uint8_t> bbuf(in.size() + room);
  std::memcpy(bbuf.data() + bbuf.size() - bad.size(), bad.data(), bad.size());
  const std::span<const std::uint8_t> bad_end(bbuf.data() + bbuf.size() - bad.size(), bad.size());
  std::vector<std::uint8_t> out(in.size());
  bool out_of_place_fails = false;
  try {
    d.run(static_cast<int>(Codec::zstd), u8(bad), out);
  } catch (const CodecError&) {
    out_of_place_fails = true;
  }
  // In place gives what out of place gives: the same error, or the same bytes (a
  // flipped byte inside a raw block only changes the output); or it refuses (frames
  // whose block headers do not add up).
  bool refused = false, failed = false;
  try {
    refused = !d.run_in_place(static_cast<int>(Codec::zstd), bad_end, bbuf.data(), in.size());
  } catch (const CodecError&) {
    failed = true;
  }
  if (out_of_place_fails) {
    EXPECT_TRUE(refused || failed);
  } else if (!refused) {
    EXPECT_FALSE(failed);
    EXPECT_TRUE(std::equal(out.begin(), out.end(), bbuf.begin()));
  }
}

}  // namespace
}  // namespace mountscreen::io::parquet
