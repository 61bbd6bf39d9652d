#include "keyrig/core/parallel.hpp"

#include <algorithm>
#include <system_error>
#include <thread>
#include <vector>

namespace keyrig {

int resolve_threads(int requested) {
  if (requested > 0) return requested;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void parallel_for(size_t n, int threads, const std::function<void(size_t, size_t)>& fn) {
  const size_t parts = std::min(n, static_cast<size_t>(resolve_threads(threads)));
  if (parts <= 1) {
    fn(0, n);
    return;
  }
  std::vector<std::thread> workers;
  workers.reserve(parts - 1);
  // Range k is [k·n/parts, (k+1)·n/parts): sizes differ by at most one. A thread the system
  // refuses to start leaves its range (and the later ones) to the caller: no exception escapes.
  size_t started = 1;
  for (; started < parts; ++started) {
    try {
      workers.emplace_back(fn, started * n / parts, (started + 1) * n / parts);
    } catch (const std::system_error&) {
      break;
    }
  }
  fn(0, n / parts);
  for (size_t k = started; k < parts; ++k) fn(k * n / parts, (k + 1) * n / parts);
  for (std::thread& w : workers) w.join();
}

}  // namespace keyrig
