// Per-frame solve (swing + twist + root) on rigs of ~20, ~50 and ~100 joints, with each temporal
// filter variant (fixtures.hpp: kBenchFilters; only "none" today), and on the demo humanoid with
// the built-in MediaPipe-33 map (the job Kalidokit's Pose.solve is compared with in bench/run.sh).
// Method: one iteration solves one frame, cycling through a 1200-frame (synthetic) or 1801-frame
// (MediaPipe) clip; plan and workspace are built before timing and stay in cache (warm), as in
// a streaming tracker or `keyrig pose`. Reported: time per frame and frames per second.
#include <benchmark/benchmark.h>

#include <vector>

#include "fixtures.hpp"

namespace keyrig::bench {
namespace {

void run_solve(benchmark::State& state, const SolveFixture& fx, BenchFilter filter) {
  const auto np = static_cast<size_t>(fx.clip.point_count());
  const auto nf = static_cast<size_t>(fx.clip.frame_count());
  solve::SolveWorkspace ws(fx.skeleton);
  skeleton::Pose pose = skeleton::rest_pose(fx.skeleton);
  FilterState fs{filter};
  std::vector<math::Vec3> points(np);
  std::vector<float> conf(np);
  size_t f = 0;
  solve::FrameReport totals;
  for (auto _ : state) {
    std::span<const math::Vec3> p(fx.clip.positions.data() + f * np, np);
    std::span<const float> c(fx.clip.confidence.data() + f * np, np);
    if (filter != BenchFilter::None) {
      std::copy(p.begin(), p.end(), points.begin());
      std::copy(c.begin(), c.end(), conf.begin());
      filter_frame(fs, points, conf);
      p = points;
      c = conf;
    }
    const solve::FrameReport r = solve::solve_frame(fx.skeleton, fx.plan, fx.params, fx.root_scale, p, c, ws, pose);
    totals += r;
    benchmark::DoNotOptimize(pose.local.data());
    benchmark::ClobberMemory();
    if (++f == nf) f = 0;
  }
  state.SetItemsProcessed(state.iterations());  // items = frames: "items_per_second" is fps
  state.counters["us_per_frame"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  const double frames = std::max<double>(1.0, static_cast<double>(state.iterations()));
  state.counters["joints"] = fx.skeleton.joint_count();
  state.counters["wahba_per_frame"] = totals.wahba / frames;
  state.counters["swing_per_frame"] = totals.swing / frames;
  state.SetLabel(fx.label + ", filter " + to_string(filter));
}

void BM_SolveFrame(benchmark::State& state) {
  run_solve(state, synthetic_solve_fixture(static_cast<int>(state.range(0))),
            kBenchFilters[static_cast<size_t>(state.range(1))]);
}

void BM_SolveFrame_MediaPipeHumanoid(benchmark::State& state) {
  run_solve(state, mediapipe_humanoid_fixture(), kBenchFilters[static_cast<size_t>(state.range(0))]);
}

constexpr long kFilterCount = static_cast<long>(std::size(kBenchFilters));

void filter_args(benchmark::internal::Benchmark* b) {
  for (long joints : {20, 50, 100})
    for (long f = 0; f < kFilterCount; ++f) b->Args({joints, f});
}

BENCHMARK(BM_SolveFrame)->ArgNames({"joints", "filter"})->Apply(filter_args);
BENCHMARK(BM_SolveFrame_MediaPipeHumanoid)->ArgName("filter")->DenseRange(0, kFilterCount - 1);

}  // namespace
}  // namespace keyrig::bench
