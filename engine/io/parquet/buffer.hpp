// Storage for the reader's large buffers: a column chunk's bytes, a decompressed page,
// a chunk's values. They are reused from chunk to chunk, so what they cost is their
// first use, and on a short run that is most of the reading time: a fresh 4 KiB page
// costs one fault, about 9 µs on a virtual machine (2.2 ms per MiB, docs/benchmarks.md).
//
// A block of kHugeThreshold bytes or more is therefore whole 2 MiB pages, aligned,
// with madvise(MADV_HUGEPAGE): where the kernel's transparent huge pages are in their
// "madvise" (Debian's default) or "always" mode, its first use costs one fault per
// 2 MiB. Elsewhere the advice is ignored and the block is ordinary pages. Smaller
// blocks come from malloc. This changes nothing for the rest of the process: no
// allocator setting, no other memory.
//
// The cost is memory: a huge block is rounded up to whole 2 MiB pages (a 983,040-byte
// chunk of 122,880 doubles takes 2 MiB of resident memory once used). Under
// AddressSanitizer the bytes past the requested size are poisoned, so that reading
// beyond a block is caught there as it is for malloc's.
#pragma once

#include <cstddef>
#include <memory>

namespace mountscreen::io::parquet::detail {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;
inline constexpr std::size_t kHugeThreshold = std::size_t{256} << 10;

// An uninitialised block of `bytes` bytes (0 is taken as 1), aligned as malloc's (to
// 2 MiB when bytes >= kHugeThreshold). std::bad_alloc when there is no memory.
class LargeBlock {
 public:
  LargeBlock() = default;
  explicit LargeBlock(std::size_t bytes);
  LargeBlock(LargeBlock&& other) noexcept { swap(other); }
  LargeBlock& operator=(LargeBlock&& other) noexcept {
    LargeBlock(std::move(other)).swap(*this);
    return *this;
  }
  LargeBlock(const LargeBlock&) = delete;
  LargeBlock& operator=(const LargeBlock&) = delete;
  ~LargeBlock();

  [[nodiscard]] void* data() const { return data_; }
  [[nodiscard]] std::size_t size() const { return size_; }  // the bytes asked for
  // True when the block lies in 2 MiB pages advised as huge (whether the kernel gave
  // huge pages is its own choice: /proc/self/smaps says).
  [[nodiscard]] bool huge_advised() const { return mapping_ != nullptr; }

  void swap(LargeBlock& other) noexcept {
    std::swap(data_, other.data_);
    std::swap(size_, other.size_);
    std::swap(mapping_, other.mapping_);
    std::swap(mapping_size_, other.mapping_size_);
  }

 private:
  void* data_ = nullptr;
  std::size_t size_ = 0;
  void* mapping_ = nullptr;  // the mmap behind a huge block (null: malloc's)
  std::size_t mapping_size_ = 0;
};

// Storage for values that are all overwritten after every growth, so growing neither
// copies nor zero-fills them.
template <class T>
class OverwrittenBuffer {
 public:
  OverwrittenBuffer() = default;
  explicit OverwrittenBuffer(std::size_t n) { get(n); }
  // Room for at least n values (n + slack when it grows); the old values are lost. On
  // a failed allocation the buffer is as it was.
  T* get(std::size_t n, std::size_t slack = 0) {
    if (n > capacity()) block_ = LargeBlock((n + slack) * sizeof(T));
    return data();
  }
  [[nodiscard]] T* data() const { return static_cast<T*>(block_.data()); }
  [[nodiscard]] std::size_t capacity() const { return block_.size() / sizeof(T); }

 private:
  LargeBlock block_;
};

}  // namespace mountscreen::io::parquet::detail
