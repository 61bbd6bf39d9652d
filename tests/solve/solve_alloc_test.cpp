// Proves that solve_frame does not allocate once its workspace is set up: every global
// operator new and (with glibc, outside sanitizer builds) every malloc of this test binary is
// counted, and the count must not move across many frames on every solver path (Wahba, swing,
// fallback to the previous twist, held, root).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/demo/synthetic_rig.hpp"
#include "keyrig/filter/camera_depth.hpp"
#include "keyrig/filter/depth_gain.hpp"
#include "keyrig/filter/depth_noise.hpp"
#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/keypoints/point_tree.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/pipeline/rig_file.hpp"
#include "keyrig/solve/solve.hpp"
#include "support/data_dir.hpp"

// The replacements below pair operator new with malloc and operator delete with free, which is
// what they are; gcc's inliner cannot see that and warns about the pairing.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const auto al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return ::operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

// Eigen's dynamic-size storage uses malloc, not operator new: count it too where we can
// interpose it (glibc, no ASan/TSan, which bring their own malloc).
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define KEYRIG_COUNTS_MALLOC 1
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t s) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, s);
}
extern "C" void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
#else
#define KEYRIG_COUNTS_MALLOC 0
#endif

using namespace keyrig;

namespace {

long allocations() { return g_allocations.load(std::memory_order_relaxed); }

// Solves every frame of `clip` (after one set-up frame) and returns the allocations counted
// during the loop; `totals` receives the frames' reports.
long allocations_while_solving(const skeleton::Skeleton& skel, const solve::SolvePlan& plan,
                               const keypoints::KeypointClip& clip, solve::FrameReport& totals) {
  const solve::SolveParams params;
  const double root_scale = solve::estimate_root_scale(plan, clip, params);
  solve::SolveWorkspace ws(skel);
  skeleton::Pose pose = skeleton::rest_pose(skel);
  const auto np = static_cast<size_t>(clip.point_count());
  auto frame = [&](size_t f) {
    return solve::solve_frame(skel, plan, params, root_scale,
                              std::span<const math::Vec3>(clip.positions.data() + f * np, np),
                              std::span<const float>(clip.confidence.data() + f * np, np), ws, pose);
  };
  frame(0);
  const long before = allocations();
  for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f) {
    const solve::FrameReport r = frame(f);
    totals += r;
  }
  return allocations() - before;
}

}  // namespace

TEST(SolveAllocation, TheCounterSeesAllocations) {
  // Guard: a counter that counts nothing would pass every test below.
  const long before = allocations();
  auto* v = new std::vector<int>(1000, 1);
  EXPECT_GE(allocations() - before, 2);
  delete v;
#if KEYRIG_COUNTS_MALLOC
  const long m = allocations();
  void* p = std::malloc(64);
  EXPECT_EQ(allocations() - m, 1);
  std::free(p);
#endif
}

TEST(SolveAllocation, SolveFrameDoesNotAllocateOnTheSyntheticRigs) {
  for (int n : {20, 100}) {
    auto rig = demo::make_synthetic_rig(n, 200);
    ASSERT_TRUE(rig);
    auto plan = solve::compile_plan(rig->skeleton, rig->map, rig->clip.names);
    ASSERT_TRUE(plan);
    solve::FrameReport totals;
    EXPECT_EQ(allocations_while_solving(rig->skeleton, *plan, rig->clip, totals), 0) << n << " joints";
    EXPECT_GT(totals.wahba, 0);
  }
}

TEST(SolveAllocation, SolveFrameDoesNotAllocateOnTheHumanoidWithLowConfidencePoints) {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(skel);
  keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({});
  // Frames with every point missing (held), and frames with only a wrist missing (the demo
  // clip's own dropout: fallback or swing paths).
  const auto np = static_cast<size_t>(clip.point_count());
  for (size_t f = 10; f < 20; ++f)
    for (size_t k = 0; k < np; ++k) clip.confidence[f * np + k] = 0.0f;
  auto choice = pipeline::choose_map(*skel, clip);
  ASSERT_TRUE(choice) << choice.error().to_string();
  auto plan = solve::compile_plan(*skel, choice->map, clip.names, choice->body_axes ? &*choice->body_axes : nullptr);
  ASSERT_TRUE(plan) << plan.error().to_string();
  solve::FrameReport totals;
  EXPECT_EQ(allocations_while_solving(*skel, *plan, clip, totals), 0);
  EXPECT_GT(totals.wahba, 0);
  EXPECT_GT(totals.swing, 0);
  EXPECT_GT(totals.held, 0);
}

// The stream keypoint cleaning (outlier stages + the Kalman, One Euro or designed FIR smoother) does not
// allocate per frame either, on a clip with dropouts (held gaps) and confident frames.
TEST(SolveAllocation, StreamCleanupDoesNotAllocate) {
  keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({});
  const auto np = static_cast<size_t>(clip.point_count());
  for (size_t f = 10; f < 20; ++f) clip.confidence[f * np + 3] = 0.0f;
  for (filter::StreamSmoother smoother : {filter::StreamSmoother::Kalman, filter::StreamSmoother::OneEuro, filter::StreamSmoother::Fir}) {
    filter::CleanupParams params;
    params.stream_smoother = smoother;
    filter::StreamCleanup stream(clip.names, clip.times_s[1] - clip.times_s[0], params);
    std::vector<math::Vec3> points(np);
    std::vector<float> conf(np);
    const long before = allocations();
    for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f) {
      std::copy_n(clip.positions.begin() + static_cast<std::ptrdiff_t>(f * np), np, points.begin());
      std::copy_n(clip.confidence.begin() + static_cast<std::ptrdiff_t>(f * np), np, conf.begin());
      stream.process(clip.times_s[f], points, conf);
    }
    EXPECT_EQ(allocations() - before, 0) << static_cast<int>(smoother);
    EXPECT_GT(stream.report().held, 0);
  }
}

TEST(SolveAllocation, SolveFrameDoesNotAllocateWithAttachedFeet) {
  // The Quaternius robot's feet are IK targets (children of the armature root): solved as
  // attachments to the lower legs, aimed at the MediaPipe toe points.
  auto rig = pipeline::read_rig_file(test::require_data_file("models/gltf/robot_quaternius.glb"));
  ASSERT_TRUE(rig) << rig.error().to_string();
  const skeleton::Skeleton& skel = rig->skeleton;
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({});
  auto choice = pipeline::choose_map(skel, clip);
  ASSERT_TRUE(choice) << choice.error().to_string();
  auto plan = solve::compile_plan(skel, choice->map, clip.names, choice->body_axes ? &*choice->body_axes : nullptr);
  ASSERT_TRUE(plan) << plan.error().to_string();
  std::vector<std::pair<int, int>> attach;
  for (const keypoints::DetachedBone& d : keypoints::detached_leg_bones(skel, choice->match))
    attach.emplace_back(d.joint, d.follows);
  ASSERT_EQ(attach.size(), 2u);
  ASSERT_TRUE(solve::attach_joints(*plan, skel, attach));
  ASSERT_TRUE(plan->joints[static_cast<size_t>(skel.find("Foot.L"))].driven);
  solve::FrameReport totals;
  EXPECT_EQ(allocations_while_solving(skel, *plan, clip, totals), 0);
  EXPECT_GT(totals.swing, 0);
}

TEST(DepthAllocation, CameraDepthRepairDoesNotAllocatePerFrame) {
  // A Human3.6M-17 tree seen by the default camera from 3 m; every per-frame path: root on its
  // ray, children on their rays, a ray that misses (bone too short), a missing 2D point, an
  // unconfident 3D point, the previous frame's sign vote, a frame without a translation fit.
  const std::vector<int> parents = keypoints::layout_point_parents(keypoints::Layout::H36M17);
  const size_t n = parents.size();
  filter::BoneLengths lengths;
  lengths.bones = keypoints::point_tree_bones(parents);
  lengths.length_m.assign(lengths.bones.size(), 0.3);
  lengths.length_m[1] = 0.01;
  const filter::DepthModel model = filter::make_depth_model(parents, lengths);
  filter::PinholeCamera cam;
  cam.focal_px = 1000;
  cam.principal_px = math::Vec2(640, 360);
  const math::Vec3 t(0, 0, 3);
  std::vector<math::Vec3> truth(n), points(n), previous(n);
  std::vector<math::Vec2> pixels(n);
  std::vector<float> conf(n, 1.0f), pconf(n, 1.0f);
  conf[5] = 0.0f;
  pconf[7] = 0.0f;
  for (size_t i = 0; i < n; ++i) {
    const int p = parents[i];
    truth[i] = p < 0 ? math::Vec3(0, 1, 0)
                     : truth[static_cast<size_t>(p)] + math::Vec3(0.1 * std::sin(double(i)), -0.2, 0.1 * std::cos(double(i)));
    pixels[i] = cam.project(cam.camera_from_keyrig * truth[i] + t);
  }
  auto frame = [&](bool with_camera) {
    points = truth;
    for (math::Vec3& q : points) q.z() *= 0.4;
    math::Vec3 tf;
    const bool ok = with_camera && filter::fit_frame_translation(cam, points, conf, pixels, pconf, 0.5, tf);
    const filter::CameraRepairCounts c =
        filter::repair_depth_camera_frame(model, {}, cam, ok ? &tf : nullptr, {.gain = 2.5}, conf, pixels, pconf, points, previous);
    previous = points;  // same size: a copy without allocation
    return c;
  };
  frame(true);
  filter::CameraRepairCounts totals;
  const long before = allocations();
  for (int f = 0; f < 50; ++f) totals += frame(f % 10 != 0);
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_GT(totals.on_ray, 0);
  EXPECT_GT(totals.ray_missed, 0);
  EXPECT_GT(totals.no_pixel, 0);
  EXPECT_GT(totals.kept, 0);
  EXPECT_GT(totals.frames_without_camera, 0);
}

// The orthographic repair and the two estimates a stream feeds per frame (the stream's running
// quantiles allocate while they grow: not here).
TEST(DepthAllocation, OrthographicRepairAndTrackerEstimatesDoNotAllocatePerFrame) {
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({});
  const std::vector<int> parents = keypoints::layout_point_parents(keypoints::Layout::MediaPipe33);
  auto model = filter::calibrate_depth_model(clip, parents);
  ASSERT_TRUE(model.ok());
  filter::DepthGainEstimate gain;
  filter::DepthNoiseEstimate noise(parents);
  const auto np = static_cast<size_t>(clip.point_count());
  std::vector<math::Vec3> points(np), previous(np);
  std::vector<float> conf(np);
  const long before = allocations();
  for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f) {
    std::copy_n(clip.positions.begin() + static_cast<std::ptrdiff_t>(f * np), np, points.begin());
    std::copy_n(clip.confidence.begin() + static_cast<std::ptrdiff_t>(f * np), np, conf.begin());
    noise.add_frame(points, conf);
    gain.add_frame(*model, math::Vec3::UnitZ(), 0.5, points, conf);
    filter::repair_depth_frame(*model, {}, {.gain = gain.gain(), .noise_ratio = noise.ratio()}, conf, points,
                               f > 0 ? std::span<const math::Vec3>(previous) : std::span<const math::Vec3>{});
    std::copy(points.begin(), points.end(), previous.begin());
  }
  EXPECT_EQ(allocations() - before, 0);
}
