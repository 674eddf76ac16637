#include "engine/io/parquet/buffer.hpp"

#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define MOUNTSCREEN_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MOUNTSCREEN_ASAN 1
#endif
#endif
#ifdef MOUNTSCREEN_ASAN
#include <sanitizer/asan_interface.h>
#endif

namespace mountscreen::io::parquet::detail {

namespace {

// The rounded-up tail of a huge block, and its address space around it.
void poison(const void* at, std::size_t n) {
#ifdef MOUNTSCREEN_ASAN
  ASAN_POISON_MEMORY_REGION(at, n);
#else
  (void)at;
  (void)n;
#endif
}
void unpoison(const void* at, std::size_t n) {
#ifdef MOUNTSCREEN_ASAN
  ASAN_UNPOISON_MEMORY_REGION(at, n);
#else
  (void)at;
  (void)n;
#endif
}

}  // namespace

LargeBlock::LargeBlock(std::size_t bytes) {
  if (bytes == 0) bytes = 1;
  if (bytes < kHugeThreshold) {
    data_ = std::malloc(bytes);
    if (data_ == nullptr) throw std::bad_alloc();
    size_ = bytes;
    return;
  }
  if (bytes > SIZE_MAX - 2 * kHugePage) throw std::bad_alloc();
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  // One huge page more than the block, so that an aligned run of them lies inside;
  // the unused ends are address space only (never touched, never resident).
  mapping_size_ = rounded + kHugePage;
  void* const m =
      ::mmap(nullptr, mapping_size_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (m == MAP_FAILED) throw std::bad_alloc();
  mapping_ = m;
  const auto at = reinterpret_cast<std::uintptr_t>(m);
  data_ = reinterpret_cast<void*>((at + kHugePage - 1) / kHugePage * kHugePage);
  size_ = bytes;
  // Advice only: a kernel without transparent huge pages refuses it, and the block is
  // then ordinary pages.
  (void)::madvise(data_, rounded, MADV_HUGEPAGE);
  poison(m, mapping_size_);
  unpoison(data_, bytes);
}

LargeBlock::~LargeBlock() {
  if (mapping_ != nullptr) {
    unpoison(mapping_, mapping_size_);  // the addresses may be mapped again
    ::munmap(mapping_, mapping_size_);
  } else {
    std::free(data_);
  }
}

}  // namespace mountscreen::io::parquet::detail
