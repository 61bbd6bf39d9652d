// The keyrig executable's global operator new: large blocks (a long clip's keypoints, solved
// rotations, poses, the GLB being written) are asked for in transparent huge pages.
//
// Linux's default (transparent_hugepage "madvise") backs memory with 4 KiB pages unless a range is
// advised with MADV_HUGEPAGE. The 216,000-frame `keyrig pose` job touches about 530 MB: with 4 KiB
// pages that is ~190,000 page faults (1.3 s of system time on 2 cores) and many TLB misses; with
// 2 MiB pages the same job ran 3.1 → 2.0 s wall, 2.7 → 1.9 s user (docs/perf.md, 2026-12-20).
// Blocks of kLargeBytes or more are allocated 2 MiB-aligned and advised; everything else is plain
// malloc. Both come from the malloc family, so operator delete is free() for either (the aligned
// and nothrow forms of libstdc++ route through these two or through aligned_alloc/free).
// Elsewhere (not Linux, or THP "never") the advice is a no-op. The library does not replace
// operator new: that is an application's choice.
#include <cstdlib>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace {

constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
constexpr std::size_t kLargeBytes = std::size_t{1} << 20;

void* allocate(std::size_t n) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (n >= kLargeBytes) {
    const std::size_t rounded = (n + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    if (void* p = std::aligned_alloc(kHugePageBytes, rounded)) {
      (void)madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure leaves 4 KiB pages
      return p;
    }
  }
#endif
  return std::malloc(n == 0 ? 1 : n);
}

}  // namespace

void* operator new(std::size_t n) {
  if (void* p = allocate(n)) return p;
  throw std::bad_alloc();
}

void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
