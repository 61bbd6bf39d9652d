// keyrig/core/parallel.hpp — splitting independent work over a few threads (std::thread).
//
// The whole-clip stages (solve_clip, zero-phase smoothing, rotation smoothing, bone-length
// calibration) use this to spread independent channels or frame ranges over the cores. Each
// worker computes exactly what the serial loop would for its items, with the same arithmetic in
// the same order, so results do not depend on the thread count (tests compare them bit for bit).
// No geometry here: no frames or units.
#pragma once

#include <cstddef>
#include <functional>

namespace keyrig {

// The number of threads to use for a `threads` option: `requested` when > 0, else one per
// hardware thread (std::thread::hardware_concurrency, at least 1).
int resolve_threads(int requested);

// Calls fn(begin, end) on up to `threads` (resolved as above) contiguous, non-empty ranges
// that together cover [0, n) exactly once, each on its own thread (the first on the caller's),
// and returns when all have returned. Runs fn(0, n) on the caller's thread alone when one
// thread is asked for or n < 2. `fn` must not throw. Allocates the worker threads; when the
// system refuses to start one, its ranges run on the caller's thread (nothing is thrown).
void parallel_for(size_t n, int threads, const std::function<void(size_t begin, size_t end)>& fn);

}  // namespace keyrig
