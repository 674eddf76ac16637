// Puts malloc's heap on transparent huge pages, before main(), in the programs that
// link this object: the `screen` CLI only (the engine libraries leave their users'
// allocator alone, and the benchmarks measure the engine as a library runs).
//
// Why: on the virtual machines this project runs on, the first write to a fresh
// 4 KiB page costs about 24 µs (a hypervisor round trip per page fault), so a screen
// that fills 30 MB of new buffers spent ~180 ms in the kernel; on 2 MiB pages the same
// memory costs about 1 µs per 4 KiB (bench: docs/benchmarks.md). glibc only does this
// by itself when the process is started with GLIBC_TUNABLES=glibc.malloc.hugetlb=1,
// which a program cannot set for itself without re-executing.
//
// How: one arena (worker threads allocate rarely; a thread arena would be a fresh,
// unadvised mapping), a heap grown once by kHeapBytes of address space (not memory:
// pages are only backed when touched) and advised MADV_HUGEPAGE, never trimmed, and
// blocks up to glibc's largest mmap threshold (32 MiB) served from it. Where the
// kernel refuses huge pages the heap is ordinary memory: correct, only slower.
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>

namespace {

// Sanitizer builds keep their own allocator (its interceptors manage the heap).
#if !defined(__SANITIZE_ADDRESS__)
constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
constexpr std::size_t kHeapBytes = std::size_t{1} << 30;
constexpr std::size_t kMmapThreshold = std::size_t{32} << 20;  // glibc's maximum

void* volatile spacer = nullptr;  // see huge_page_heap()

std::uintptr_t round_up(std::uintptr_t n, std::uintptr_t to) { return (n + to - 1) / to * to; }

__attribute__((constructor)) void huge_page_heap() {
  ::mallopt(M_ARENA_MAX, 1);
  ::mallopt(M_MMAP_THRESHOLD, static_cast<int>(kMmapThreshold));
  ::mallopt(M_TRIM_THRESHOLD, static_cast<int>(2 * kHeapBytes - 1));
  ::mallopt(M_TOP_PAD, static_cast<int>(kHeapBytes));
  // A block from the top of the heap makes malloc extend it by the top pad now
  // (volatile: the compiler may not elide the malloc/free pair).
  const auto lo = reinterpret_cast<std::uintptr_t>(::sbrk(0));
  void* volatile grow = std::malloc(std::size_t{256} << 10);  // more than the initial heap
  const auto hi = reinterpret_cast<std::uintptr_t>(::sbrk(0));
  std::free(grow);
  if (hi <= lo + 2 * kHugePageBytes) return;  // the heap did not grow: leave it be
  ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
  // Only whole, aligned 2 MiB ranges become huge pages: a spacer up to the first
  // boundary (never freed, touched only at its header) moves the allocations that
  // follow onto them. It starts where the free top of the heap starts, which is below
  // `lo` when start-up code already allocated: a probe larger than any free block
  // finds it (and, freed, merges back into the top).
  void* volatile probe = std::malloc(std::size_t{64} << 10);
  const auto top = reinterpret_cast<std::uintptr_t>(probe);
  std::free(probe);
  const std::uintptr_t boundary = round_up(top + 4096, kHugePageBytes);
  // volatile, as above: an unused malloc may be elided (GCC did, so the spacer never
  // existed and the first 1.4 MB of allocations paid a 4 KiB fault each).
  spacer = std::malloc(boundary - top - 64);
}
#endif

}  // namespace
