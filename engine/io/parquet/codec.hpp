// Page compression codecs, on top of Debian's libsnappy, zlib, libzstd, liblz4 and
// libbrotli. Every decompressor writes into a caller-sized buffer and fails (throws
// CodecError) rather than write past it, or when the data do not decompress to
// exactly the size the page header declared. Zero input bytes are an empty output
// for every codec (never handed to a library, most of which refuse them), and an
// error if more than nothing is expected.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

#include "engine/io/parquet/metadata.hpp"

namespace mountscreen::io::parquet {

class CodecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// True for the codecs this reader decompresses.
bool codec_supported(int codec);

// The largest uncompressed size that `compressed_size` bytes of `codec` can honestly
// expand to (the format's own limit, e.g. ~21x for Snappy); a page header claiming
// more is corrupt and rejected before anything is allocated.
std::uint64_t max_expansion(int codec, std::uint64_t compressed_size);

// Decompression state kept between pages (zstd's context is ~100 KiB; making one
// per page showed up as page faults). One per thread; not thread-safe.
class Decompressor {
 public:
  Decompressor() = default;
  ~Decompressor();
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;
  Decompressor(Decompressor&& o) noexcept : zstd_(o.zstd_) { o.zstd_ = nullptr; }
  Decompressor& operator=(Decompressor&&) = delete;
  // Decompresses `in` into exactly `out.size()` bytes.
  void run(int codec, std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

 private:
  void* zstd_ = nullptr;  // ZSTD_DCtx
};

// Decompresses `in` into exactly `out.size()` bytes (with a temporary context).
void decompress(int codec, std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

// Compression state kept between pages, as for Decompressor: a one-shot zstd call
// allocates and clears a fresh context per page. One per thread; not thread-safe.
class Compressor {
 public:
  Compressor() = default;
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
  Compressor(Compressor&& o) noexcept : zstd_(o.zstd_) { o.zstd_ = nullptr; }
  Compressor& operator=(Compressor&&) = delete;
  // Compresses `in` (codec: uncompressed, snappy or zstd), replacing `out`.
  void run(Codec codec, std::span<const std::uint8_t> in, std::string& out, int level);

 private:
  void* zstd_ = nullptr;  // ZSTD_CCtx
};

// Compresses `in` (codec: uncompressed, snappy or zstd), replacing `out` (with a
// temporary context).
void compress(Codec codec, std::span<const std::uint8_t> in, std::string& out, int level);

}  // namespace mountscreen::io::parquet
