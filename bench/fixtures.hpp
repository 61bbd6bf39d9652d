// bench/fixtures.hpp — shared fixtures for keyrig's Google Benchmark programs.
//
// Frames and units: keyrig's (metres, +Y up). Everything is built once per process and cached,
// so that setup never lands inside a timed region.
#pragma once

#include <span>
#include <string>

#include "keyrig/demo/synthetic_rig.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/skeleton/skeleton.hpp"
#include "keyrig/skin/lbs.hpp"
#include "keyrig/solve/solve.hpp"

namespace keyrig::bench {

// Temporal filters a solve benchmark can run before the solver. Only None exists today; the
// filter module (being written separately) adds its variants HERE and in apply_filter
// (fixtures.cpp), and the benchmarks register one run per variant through kBenchFilters.
enum class BenchFilter { None };
inline constexpr BenchFilter kBenchFilters[] = {BenchFilter::None};
const char* to_string(BenchFilter f);

// A rig, a clip and the compiled plan, ready for solve_frame.
struct SolveFixture {
  std::string label;
  skeleton::Skeleton skeleton;
  keypoints::KeypointClip clip;
  solve::SolvePlan plan;
  solve::SolveParams params;
  double root_scale = 1.0;
};

// demo::make_synthetic_rig(joints, 1200 frames at 60 fps) with its identity-plus-twist map.
// Aborts with a message if the fixture cannot be built (a bug, not bad input).
const SolveFixture& synthetic_solve_fixture(int joints);
// The built-in demo humanoid (22 joints) with the built-in MediaPipe-33 map and a 60 s
// synthetic MediaPipe clip at 30 fps: the same job as `keyrig bench` on the demo landmarks.
const SolveFixture& mediapipe_humanoid_fixture();

// Per-frame filtering hook, run inside the timed loop before solve_frame: filters one frame's
// points and confidences in place. None does nothing (and the benchmark then skips the copy).
// The filter module's state (one per clip) goes into FilterState.
struct FilterState {
  BenchFilter kind = BenchFilter::None;
};
void filter_frame(FilterState& state, std::span<math::Vec3> points, std::span<float> confidence);

// A skinned mesh of `vertex_count` vertices over `skel`: positions near random joints, unit
// normals, exactly 4 influences per vertex with weights summing to 1. Deterministic.
skin::SkinnedMesh make_skinned_mesh(const skeleton::Skeleton& skel, size_t vertex_count);

}  // namespace keyrig::bench
