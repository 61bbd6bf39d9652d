// The keyrig executable's global operator new: large blocks (a long clip's keypoints, solved
// rotations, poses, the GLB being written) are asked for in transparent huge pages.
//
// Linux's default (transparent_hugepage "madvise") backs memory with 4 KiB pages unless a range is
// advised with MADV_HUGEPAGE. The 216,000-frame `keyrig pose` job touches about 530 MB: with 4 KiB
// pages that is ~190,000 page faults (1.3 s of system time on 2 cores) and many TLB misses; with
// 2 MiB pages the same job ran 3.2–3.4 → 1.6–2.2 s wall, 2.8 → 2.0 s user (docs/perf.md, 2026-12-20).
// Blocks of kLargeBytes or more are allocated 2 MiB-aligned and advised; everything else is plain
// malloc. Both come from the malloc family, so operator delete is free() for either (the aligned
// and nothrow forms of libstdc++ route through these two or through aligned_alloc/free).
// Elsewhere (not Linux, or THP "never") the advice is a no-op. The library does not replace
// operator new: that is an application's choice. Not under AddressSanitizer, whose own operator
// new checks new/delete pairs.
#include <cstdint>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define KEYRIG_REPLACE_NEW 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define KEYRIG_REPLACE_NEW 0
#endif
#endif
#ifndef KEYRIG_REPLACE_NEW
#define KEYRIG_REPLACE_NEW 1
#endif

#if KEYRIG_REPLACE_NEW

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace {

constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
constexpr std::size_t kLargeBytes = std::size_t{1} << 20;

void* allocate(std::size_t n) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (n >= kLargeBytes && n <= SIZE_MAX - kHugePageBytes) {  // the rounding below cannot wrap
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

// As the standard's: on failure, the new-handler (if any) is called and the allocation retried.
void* operator new(std::size_t n) {
  for (;;) {
    if (void* p = allocate(n)) return p;
    const std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

#endif  // KEYRIG_REPLACE_NEW
