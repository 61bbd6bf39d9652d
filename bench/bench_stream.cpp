// STREAM-style triad, a[i] = b[i] + s·c[i], over three arrays of 2^24 doubles (128 MiB each,
// 16× the CI machine's 8 MiB L3), single thread: this machine's sustainable memory bandwidth for
// one core, the floor that skinning a large mesh (bench_skin.cpp) is compared with. Bytes are
// counted as STREAM counts them: 24 per element (two reads, one write; no write-allocate).
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

namespace {

void BM_StreamTriad(benchmark::State& state) {
  const auto n = static_cast<size_t>(state.range(0));
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);  // touched: pages are mapped before timing
  const double s = 3.0;
  for (auto _ : state) {
    double* __restrict pa = a.data();
    const double* __restrict pb = b.data();
    const double* __restrict pc = c.data();
    for (size_t i = 0; i < n; ++i) pa[i] = pb[i] + s * pc[i];
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(24 * n));
  state.counters["array_MiB"] = static_cast<double>(n * sizeof(double)) / (1024.0 * 1024.0);
}

BENCHMARK(BM_StreamTriad)->ArgName("elements")->Arg(1 << 24)->Unit(benchmark::kMillisecond);

}  // namespace
