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

}  // namespace
}  // namespace mountscreen::io::parquet
