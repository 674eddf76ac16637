#include "engine/io/parquet/codec.hpp"

#include <brotli/decode.h>
#include <fmt/format.h>
#include <lz4.h>
#include <snappy.h>
#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <limits>

namespace mountscreen::io::parquet {

bool codec_supported(int codec) {
  switch (static_cast<Codec>(codec)) {
    case Codec::uncompressed:
    case Codec::snappy:
    case Codec::gzip:
    case Codec::brotli:
    case Codec::lz4:
    case Codec::zstd:
    case Codec::lz4_raw:
      return true;
    case Codec::lzo:
      break;
  }
  return false;
}

std::uint64_t max_expansion(int codec, std::uint64_t n) {
  // Ratios from the formats: a Snappy copy of 64 bytes costs 3 bytes; an LZ4 sequence
  // adds 255 bytes per length byte; DEFLATE at most ~1032:1. Zstd and Brotli can
  // encode long runs in very few bytes, so they get a generous ratio.
  switch (static_cast<Codec>(codec)) {
    case Codec::uncompressed:
      return n;
    case Codec::snappy:
      return n * 22 + 64;
    case Codec::gzip:
      return n * 1040 + 1024;
    case Codec::lz4:
    case Codec::lz4_raw:
      return n * 256 + 1024;
    case Codec::zstd:
    case Codec::brotli:
      return n * 65536 + 1024 * 1024;
    case Codec::lzo:
      break;
  }
  return n;
}

namespace {

const char* chars(std::span<const std::uint8_t> s) {
  return reinterpret_cast<const char*>(s.data());
}
char* chars(std::span<std::uint8_t> s) { return reinterpret_cast<char*>(s.data()); }

void expect_size(std::size_t got, std::size_t want, const char* codec) {
  if (got != want) {
    throw CodecError(
        fmt::format("{} data decompressed to {} bytes, the page header says {}", codec, got, want));
  }
}

void inflate_gzip(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) throw CodecError("zlib could not start");
  std::size_t produced = 0;
  std::size_t consumed = 0;
  int rc = Z_OK;
  // A gzip stream may hold several members; inflate each in turn.
  while (consumed < in.size()) {
    z.next_in = const_cast<Bytef*>(in.data() + consumed);
    z.avail_in = static_cast<uInt>(std::min<std::size_t>(in.size() - consumed, UINT32_MAX));
    z.next_out = out.data() + produced;
    z.avail_out = static_cast<uInt>(std::min<std::size_t>(out.size() - produced, UINT32_MAX));
    const uInt before_in = z.avail_in, before_out = z.avail_out;
    rc = inflate(&z, Z_FINISH);
    consumed += before_in - z.avail_in;
    produced += before_out - z.avail_out;
    if (rc == Z_STREAM_END) {
      if (consumed < in.size() && produced < out.size()) {
        inflateReset(&z);
        continue;
      }
      break;
    }
    if (rc != Z_OK && rc != Z_BUF_ERROR) break;
    if (rc == Z_BUF_ERROR || (before_in == z.avail_in && before_out == z.avail_out)) break;
  }
  inflateEnd(&z);
  if (rc != Z_STREAM_END) throw CodecError("GZIP data are corrupt or truncated");
  expect_size(produced, out.size(), "GZIP");
}

void lz4_raw(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  if (in.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()) ||
      out.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw CodecError("LZ4 block too large");
  }
  const int n = LZ4_decompress_safe(chars(in), chars(out), static_cast<int>(in.size()),
                                    static_cast<int>(out.size()));
  if (n < 0) throw CodecError("LZ4 data are corrupt");
  expect_size(static_cast<std::size_t>(n), out.size(), "LZ4");
}

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

// The deprecated LZ4 codec: usually Hadoop's framing (big-endian uncompressed and
// compressed sizes before each block), sometimes a bare block.
void lz4_hadoop(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  std::size_t ip = 0, op = 0;
  bool framed = in.size() >= 8;
  while (framed && ip + 8 <= in.size()) {
    const std::uint32_t usize = be32(in.data() + ip);
    const std::uint32_t csize = be32(in.data() + ip + 4);
    if (csize > in.size() - ip - 8 || usize > out.size() - op) {
      framed = false;
      break;
    }
    try {
      lz4_raw(in.subspan(ip + 8, csize), out.subspan(op, usize));
    } catch (const CodecError&) {
      framed = false;
      break;
    }
    ip += 8 + csize;
    op += usize;
  }
  if (framed && ip == in.size() && op == out.size()) return;
  lz4_raw(in, out);
}

// Zero compressed bytes are an empty page body, whatever the codec: writers store a
// page section that has nothing in it as nothing (a v2 page of NULLs only), not as
// the codec's encoding of nothing, which most decompressors refuse to take.
bool empty_input(std::span<const std::uint8_t> in, std::span<std::uint8_t> out, int codec) {
  if (!in.empty()) return false;
  if (!out.empty()) {
    throw CodecError(fmt::format("no {} data for the {} bytes the page header says",
                                 codec_name(codec), out.size()));
  }
  return true;
}

}  // namespace

void decompress(int codec, std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  if (codec_supported(codec) && empty_input(in, out, codec)) return;
  switch (static_cast<Codec>(codec)) {
    case Codec::uncompressed:
      expect_size(in.size(), out.size(), "uncompressed");
      if (!in.empty()) std::memcpy(out.data(), in.data(), in.size());
      return;
    case Codec::snappy: {
      std::size_t n = 0;
      if (!snappy::GetUncompressedLength(chars(in), in.size(), &n)) {
        throw CodecError("SNAPPY data are corrupt");
      }
      expect_size(n, out.size(), "SNAPPY");
      if (!snappy::RawUncompress(chars(in), in.size(), chars(out))) {
        throw CodecError("SNAPPY data are corrupt");
      }
      return;
    }
    case Codec::gzip:
      inflate_gzip(in, out);
      return;
    case Codec::zstd: {
      const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
      if (ZSTD_isError(n)) {
        throw CodecError(fmt::format("ZSTD data are corrupt ({})", ZSTD_getErrorName(n)));
      }
      expect_size(n, out.size(), "ZSTD");
      return;
    }
    case Codec::lz4_raw:
      lz4_raw(in, out);
      return;
    case Codec::lz4:
      lz4_hadoop(in, out);
      return;
    case Codec::brotli: {
      std::size_t n = out.size();
      if (BrotliDecoderDecompress(in.size(), in.data(), &n, out.data()) !=
          BROTLI_DECODER_RESULT_SUCCESS) {
        throw CodecError("BROTLI data are corrupt");
      }
      expect_size(n, out.size(), "BROTLI");
      return;
    }
    case Codec::lzo:
      break;
  }
  throw CodecError(fmt::format("compression codec {} is not supported", codec_name(codec)));
}

Decompressor::~Decompressor() {
  if (zstd_) ZSTD_freeDCtx(static_cast<ZSTD_DCtx*>(zstd_));
}

void Decompressor::run(int codec, std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  if (static_cast<Codec>(codec) != Codec::zstd || in.empty()) {  // (decompress: empty input)
    decompress(codec, in, out);
    return;
  }
  if (!zstd_) zstd_ = ZSTD_createDCtx();
  if (!zstd_) throw CodecError("out of memory for a ZSTD context");
  const std::size_t n = ZSTD_decompressDCtx(static_cast<ZSTD_DCtx*>(zstd_), out.data(), out.size(),
                                            in.data(), in.size());
  if (ZSTD_isError(n)) {
    throw CodecError(fmt::format("ZSTD data are corrupt ({})", ZSTD_getErrorName(n)));
  }
  expect_size(n, out.size(), "ZSTD");
}

Compressor::~Compressor() {
  if (zstd_) ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
}

void Compressor::run(Codec codec, std::span<const std::uint8_t> in, std::string& out, int level) {
  switch (codec) {
    case Codec::uncompressed:
      out.assign(chars(in), in.size());
      return;
    case Codec::snappy: {
      out.resize(snappy::MaxCompressedLength(in.size()));
      std::size_t n = 0;
      snappy::RawCompress(chars(in), in.size(), out.data(), &n);
      out.resize(n);
      return;
    }
    case Codec::zstd: {
      if (!zstd_) zstd_ = ZSTD_createCCtx();
      if (!zstd_) throw CodecError("out of memory for a ZSTD context");
      out.resize(ZSTD_compressBound(in.size()));
      const std::size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), out.data(),
                                              out.size(), in.data(), in.size(), level);
      if (ZSTD_isError(n)) throw CodecError(ZSTD_getErrorName(n));
      out.resize(n);
      return;
    }
    default:
      break;
  }
  throw CodecError(fmt::format("writing {} is not supported", codec_name(static_cast<int>(codec))));
}

void compress(Codec codec, std::span<const std::uint8_t> in, std::string& out, int level) {
  Compressor().run(codec, in, out, level);
}

}  // namespace mountscreen::io::parquet
