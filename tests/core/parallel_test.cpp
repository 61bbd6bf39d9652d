// parallel_for covers its index range exactly once, whatever the thread count.
#include "keyrig/core/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace keyrig {
namespace {

TEST(Parallel, ResolveThreadsKeepsPositiveRequestsAndMapsZeroToTheHardware) {
  EXPECT_EQ(resolve_threads(1), 1);
  EXPECT_EQ(resolve_threads(3), 3);
  EXPECT_EQ(resolve_threads(0), static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  EXPECT_GE(resolve_threads(0), 1);
}

TEST(Parallel, ForCoversEveryIndexExactlyOnceInNonEmptyRanges) {
  for (size_t n : {0u, 1u, 2u, 3u, 7u, 1000u}) {
    for (int threads : {1, 2, 3, 8}) {
      std::vector<std::atomic<int>> hits(n);
      std::atomic<int> calls{0}, empty{0};
      parallel_for(n, threads, [&](size_t b, size_t e) {
        ++calls;
        if (b >= e && n > 0) ++empty;
        for (size_t i = b; i < e; ++i) ++hits[i];
      });
      for (size_t i = 0; i < n; ++i) EXPECT_EQ(hits[i].load(), 1) << "n " << n << ", threads " << threads << ", i " << i;
      EXPECT_EQ(empty.load(), 0) << "n " << n << ", threads " << threads;
      const size_t expected_calls = n < 2 ? 1 : std::min(n, static_cast<size_t>(threads));
      EXPECT_EQ(static_cast<size_t>(calls.load()), expected_calls) << "n " << n << ", threads " << threads;
    }
  }
}

TEST(Parallel, ForRunsRangesOnSeparateThreads) {
  std::vector<std::thread::id> ids(2);
  parallel_for(2, 2, [&](size_t b, size_t) { ids[b] = std::this_thread::get_id(); });
  EXPECT_EQ(ids[0], std::this_thread::get_id());  // the first range runs on the caller
  EXPECT_NE(ids[1], ids[0]);
}

}  // namespace
}  // namespace keyrig
