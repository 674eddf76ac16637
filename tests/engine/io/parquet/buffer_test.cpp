#include "engine/io/parquet/buffer.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#if defined(__SANITIZE_ADDRESS__)
#define BUFFER_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BUFFER_TEST_ASAN 1
#endif
#endif
#ifdef BUFFER_TEST_ASAN
#include <sanitizer/asan_interface.h>
#endif

namespace mountscreen::io::parquet::detail {
namespace {

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

// The VmFlags line of the mapping that holds `p`, from the kernel's /proc/self/smaps.
std::string vm_flags_of(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= address(p) && address(p) < hi;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return {};
}

bool kernel_has_thp() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  return static_cast<bool>(std::getline(f, mode));
}

TEST(LargeBlock, SmallBlocksComeFromMalloc) {
  const LargeBlock b(1000);
  ASSERT_NE(b.data(), nullptr);
  EXPECT_EQ(b.size(), 1000u);
  EXPECT_FALSE(b.huge_advised());
  std::memset(b.data(), 0xab, b.size());
}

TEST(LargeBlock, LargeBlocksAreWholeAlignedHugePagesAdvisedToTheKernel) {
  for (const std::size_t bytes : {kHugeThreshold, std::size_t{983040}, kHugePage, kHugePage + 1}) {
    const LargeBlock b(bytes);
    EXPECT_EQ(b.size(), bytes);
    EXPECT_TRUE(b.huge_advised());
    EXPECT_EQ(address(b.data()) % kHugePage, 0u) << bytes;
    auto* bytes_at = static_cast<unsigned char*>(b.data());
    std::memset(bytes_at, 0x5a, bytes);  // every byte asked for is writable
    EXPECT_EQ(bytes_at[bytes - 1], 0x5a);
    if (kernel_has_thp()) {
      // The kernel's own record of the advice: "hg" in the mapping's VmFlags.
      const std::string flags = vm_flags_of(b.data());
      EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;
    }
  }
}

TEST(LargeBlock, ZeroBytesIsOneByte) {
  const LargeBlock b(0);
  ASSERT_NE(b.data(), nullptr);
  EXPECT_EQ(b.size(), 1u);
}

TEST(LargeBlock, MovesHandTheMemoryOver) {
  LargeBlock a(kHugePage);
  void* const p = a.data();
  LargeBlock b(std::move(a));
  EXPECT_EQ(b.data(), p);
  EXPECT_EQ(a.data(), nullptr);  // NOLINT(bugprone-use-after-move): the moved-from state
  LargeBlock c(10);
  c = std::move(b);
  EXPECT_EQ(c.data(), p);
  EXPECT_EQ(c.size(), kHugePage);
}

TEST(LargeBlock, AnAbsurdSizeIsBadAlloc) { EXPECT_THROW(LargeBlock(SIZE_MAX - 1), std::bad_alloc); }

#ifdef BUFFER_TEST_ASAN
TEST(LargeBlock, UnderAddressSanitizerTheBytesPastTheBlockArePoisoned) {
  const LargeBlock b(kHugeThreshold + 3);
  const auto* p = static_cast<const char*>(b.data());
  EXPECT_FALSE(__asan_address_is_poisoned(p + b.size() - 1));
  EXPECT_TRUE(__asan_address_is_poisoned(p + b.size()));
  EXPECT_TRUE(__asan_address_is_poisoned(p + kHugePage - 1));  // the rounded-up tail
}
#endif

TEST(OverwrittenBuffer, GrowsOnlyPastItsCapacityAndKeepsTheSlack) {
  OverwrittenBuffer<double> buf;
  EXPECT_EQ(buf.capacity(), 0u);
  double* const first = buf.get(100, 28);
  EXPECT_EQ(buf.capacity(), 128u);
  EXPECT_EQ(buf.get(128), first);  // within the capacity: the same storage
  buf.get(200000);                 // 1.6 MB: a huge block
  EXPECT_EQ(buf.capacity(), 200000u);
  EXPECT_EQ(address(buf.data()) % kHugePage, 0u);
  for (std::size_t i = 0; i < 200000; ++i) buf.data()[i] = static_cast<double>(i);
  EXPECT_EQ(buf.data()[199999], 199999.0);
}

}  // namespace
}  // namespace mountscreen::io::parquet::detail
