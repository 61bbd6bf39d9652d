// Linear blend skinning, positions + normals, exactly 4 influences per vertex, on a mesh far
// larger than the last-level cache (1,048,576 vertices: 48 bytes read and 24 written per vertex,
// 72 MiB moved per pass; L3 is 8 MiB on the CI machine), so the figure is memory-bound and is
// compared with the STREAM triad bandwidth (bench_stream.cpp). Skin matrices (100-joint rig) are
// computed before timing. A small in-cache mesh (16,384 vertices) shows the compute-bound cost.
// Reported: ns per vertex and bytes per second (counted like STREAM: bytes the kernel must read
// and write, no write-allocate traffic). Each size runs every blend kernel (skin::SkinKernel:
// 0 auto, 1 portable, 2 sse2, 3 avx2+fma; the label names the one that ran).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "fixtures.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::bench {
namespace {

constexpr double kBytesPerVertex = 12 + 12 + 8 + 16 + 12 + 12;  // pos, normal, joints, weights in; pos, normal out

// range(0): vertices; range(1): the skin::SkinKernel (0 = Auto, what skin_mesh runs by default).
void BM_SkinMesh(benchmark::State& state) {
  const SolveFixture& fx = synthetic_solve_fixture(100);
  const auto n = static_cast<size_t>(state.range(0));
  const auto kernel = static_cast<skin::SkinKernel>(state.range(1));
  if (!skin::skin_kernel_supported(kernel)) {
    state.SkipWithError("kernel not supported on this CPU");
    return;
  }
  state.SetLabel(kernel == skin::SkinKernel::Auto
                     ? std::string("auto = ") + skin::skin_kernel_name(skin::skin_kernel_auto())
                     : std::string(skin::skin_kernel_name(kernel)));
  static std::map<size_t, skin::SkinnedMesh> meshes;
  if (!meshes.count(n)) meshes.emplace(n, make_skinned_mesh(fx.skeleton, n));
  const skin::SkinnedMesh& mesh = meshes.at(n);
  // A posed frame of the rig's own clip.
  skeleton::Pose pose = skeleton::rest_pose(fx.skeleton);
  solve::SolveWorkspace ws(fx.skeleton);
  const auto np = static_cast<size_t>(fx.clip.point_count());
  solve::solve_frame(fx.skeleton, fx.plan, fx.params, fx.root_scale,
                     std::span<const math::Vec3>(fx.clip.positions.data() + 300 * np, np),
                     std::span<const float>(fx.clip.confidence.data() + 300 * np, np), ws, pose);
  std::vector<math::Mat4> world(static_cast<size_t>(fx.skeleton.joint_count()));
  skeleton::compute_world(fx.skeleton, pose.local, world);
  std::vector<math::Mat4f> skin_m(world.size());
  skin::skinning_matrices(fx.skeleton, world, skin_m);
  // Touched before timing, as the triad's arrays: page faults are not the kernel's cost.
  std::vector<math::Vec3f> out_p(n, math::Vec3f::Zero()), out_n(n, math::Vec3f::Zero());
  for (auto _ : state) {
    skin::skin_mesh(mesh, skin_m, out_p, out_n, kernel);
    benchmark::DoNotOptimize(out_p.data());
    benchmark::DoNotOptimize(out_n.data());
    benchmark::ClobberMemory();
  }
  const double verts = static_cast<double>(state.iterations()) * static_cast<double>(n);
  state.SetItemsProcessed(static_cast<int64_t>(verts));
  state.SetBytesProcessed(static_cast<int64_t>(verts * kBytesPerVertex));
  state.counters["ns_per_vertex"] =
      benchmark::Counter(verts * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["vertices"] = static_cast<double>(n);
}

BENCHMARK(BM_SkinMesh)
    ->ArgNames({"vertices", "kernel"})
    ->ArgsProduct({{1 << 20, 1 << 14},
                   {static_cast<int64_t>(skin::SkinKernel::Auto), static_cast<int64_t>(skin::SkinKernel::Portable),
                    static_cast<int64_t>(skin::SkinKernel::Sse2), static_cast<int64_t>(skin::SkinKernel::Avx2Fma)}});

}  // namespace
}  // namespace keyrig::bench
