// `keyrig bench KEYPOINTS [--model MODEL] [--filter none|stream]`: times the per-frame solve over a
// clip (after a warm-up pass) and prints µs per frame and frames per second. Reading, map choice
// and plan compilation happen before timing; nothing is written.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <vector>

#include "cli.hpp"
#include "keyrig/filter/cleanup.hpp"
#include "keyrig/filter/rotation_filter.hpp"
#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/keypoints/frame_rate.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"

namespace keyrig::cli {

namespace {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Result<skeleton::Skeleton> load_rig(const BenchArgs& a) {
  if (a.pose.model.empty()) return skeleton::build_skeleton(demo::build_humanoid_desc());
  if (io::file_extension(a.pose.model) == ".bvh") {
    // As `keyrig pose` reads a BVH rig.
    auto b = read_bvh_model(a.pose.model, a.pose.model_units, a.pose.model_up);
    if (!b) return b.error();
    return std::move(b->skeleton);
  }
  auto m = io::load_gltf(a.pose.model);
  if (!m) return m.error();
  return std::move(m->skeleton);
}

// The per-frame filtering timed with the solve (kBenchFilterNames in cli.hpp): "none" passes the
// frame through; "stream" is what live use runs per frame — filter::StreamCleanup on the keypoints
// before the solve and filter::RotationFilter on the driven joints after it (`keyrig pose
// --filter stream`). Offline filtering looks ahead over the whole clip, so it has no per-frame cost
// to time.
struct FrameFilter {
  FrameFilter(const std::string& mode, const skeleton::Skeleton& rig, const keypoints::KeypointClip& clip,
              const std::vector<int>& driven, double min_confidence)
      : stream(mode == "stream"),
        cleanup(clip.names, keypoints::nominal_frame_time_s(clip), cleanup_params(min_confidence)),
        rotations(rig, driven),
        joints(driven),
        scratch(driven.size()) {}
  static filter::CleanupParams cleanup_params(double min_confidence) {
    filter::CleanupParams p;  // as pose_clip sets them: points the solver ignores are missing
    p.outliers.min_confidence = min_confidence;
    p.zero_phase.min_confidence = min_confidence;
    return p;
  }
  bool active() const { return stream; }
  void reset() {
    cleanup.reset();
    rotations.reset();
  }
  void before(double t_s, std::span<math::Vec3> points, std::span<float> confidence) {
    cleanup.process(t_s, points, confidence);
  }
  void after(double t_s, skeleton::Pose& pose) {
    for (size_t k = 0; k < joints.size(); ++k) scratch[k] = pose.local[static_cast<size_t>(joints[k])].rotation;
    rotations.filter(t_s, scratch);
    for (size_t k = 0; k < joints.size(); ++k) pose.local[static_cast<size_t>(joints[k])].rotation = scratch[k];
  }
  bool stream;
  filter::StreamCleanup cleanup;
  filter::RotationFilter rotations;
  std::vector<int> joints;
  std::vector<math::Quat> scratch;
};

}  // namespace

int run_bench(const BenchArgs& a) {
  solve::SolveParams params;
  params.min_confidence = a.pose.confidence;
  if (auto s = params.validate(); !s) return report(make_error(s.error().code, s.error().message, "--confidence"));
  if (!(a.min_time_s >= 0.0))
    return report(make_error(ErrorCode::InvalidArgument, "must be >= 0 seconds", "--min-time"));
  auto rig = load_rig(a);
  if (!rig) return report(rig.error());
  auto clip = read_pose_clip(a.pose, *rig);
  if (!clip) return report(clip.error());
  if (clip->frame_count() == 0)
    return report(make_error(ErrorCode::Format, "the clip has no frames", clip->source));
  // The plan keyrig pose would solve with (map, marker clusters, IK-target feet attached).
  auto planned = pipeline::plan_pose(*rig, *clip, a.pose.map, params.min_confidence, {});
  if (!planned) return report(planned.error());
  const solve::SolvePlan* plan = &planned->plan;
  const double root_scale = solve::estimate_root_scale(*plan, *clip, params);

  const auto np = static_cast<size_t>(clip->point_count());
  const auto nf = static_cast<size_t>(clip->frame_count());
  solve::SolveWorkspace ws(*rig);
  skeleton::Pose pose = skeleton::rest_pose(*rig);
  FrameFilter filter(a.filter, *rig, *clip, plan->driven_joints, params.min_confidence);
  std::vector<math::Vec3> points(np);
  std::vector<float> conf(np);
  solve::FrameReport totals;
  auto pass = [&] {
    ws.reset(*rig);
    filter.reset();
    for (size_t f = 0; f < nf; ++f) {
      const double t_s = clip->times_s[f];
      std::span<const math::Vec3> p(clip->positions.data() + f * np, np);
      std::span<const float> c(clip->confidence.data() + f * np, np);
      if (filter.active()) {
        std::copy(p.begin(), p.end(), points.begin());
        std::copy(c.begin(), c.end(), conf.begin());
        filter.before(t_s, points, conf);
        p = points;
        c = conf;
      }
      const solve::FrameReport r = solve::solve_frame(*rig, *plan, params, root_scale, p, c, ws, pose);
      if (filter.active()) filter.after(t_s, pose);
      totals += r;
    }
  };
  pass();  // warm-up: caches, branch predictors, page faults of the clip
  totals = {};
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const double cpu_start = thread_cpu_seconds();
  int passes = 0;
  double elapsed = 0.0;
  do {
    pass();
    ++passes;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < a.min_time_s);
  const double cpu = thread_cpu_seconds() - cpu_start;
  const double frames = static_cast<double>(passes) * static_cast<double>(nf);
  const double us_per_frame = elapsed * 1e6 / frames;
  std::printf("keyrig bench: %s onto %s with the %s, filter %s\n", a.pose.keypoints.c_str(),
              a.pose.model.empty() ? "the built-in demo humanoid" : a.pose.model.c_str(),
              planned->map.description.c_str(), a.filter.c_str());
  std::printf("keyrig bench: %d joints, %zu driven; per frame %.1f full orientation, %.1f swing, %.1f fallback, "
              "%.1f held\n",
              rig->joint_count(), plan->driven_joints.size(), totals.wahba / frames, totals.swing / frames,
              totals.fallback / frames, totals.held / frames);
  std::printf("keyrig bench: %zu frames x %d passes after 1 warm-up pass, %.3f s\n", nf, passes, elapsed);
  std::printf("keyrig bench: solve %.3f µs/frame, %.0f frames/s\n", us_per_frame,
              us_per_frame > 0.0 ? 1e6 / us_per_frame : 0.0);
  // On a shared machine the thread's CPU time is the steadier figure (wall time includes waiting
  // for a core).
  std::printf("keyrig bench: CPU time %.3f µs/frame\n", cpu * 1e6 / frames);
  return kExitOk;
}

}  // namespace keyrig::cli
