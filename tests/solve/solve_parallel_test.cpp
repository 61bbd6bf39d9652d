// solve_clip on several threads gives the single-threaded result bit for bit, including when a
// nominal split point falls inside frames whose solve depends on the previous frames (held and
// fallback joints, small elbow bends signed by the previous twist), and on a clip that never
// allows a split.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <numbers>
#include <thread>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/solve/solve.hpp"

namespace keyrig {
namespace {

struct HumanoidRig {
  skeleton::Skeleton skel;
  solve::SolvePlan plan;
};

HumanoidRig humanoid_setup(const keypoints::KeypointClip& clip) {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  EXPECT_TRUE(skel);
  auto choice = pipeline::choose_map(*skel, clip);
  EXPECT_TRUE(choice);
  auto plan = solve::compile_plan(*skel, choice->map, clip.names, choice->body_axes ? &*choice->body_axes : nullptr);
  EXPECT_TRUE(plan);
  return {*skel, *plan};
}

// Bitwise comparison: "equal within rounding" is not the claim.
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_identical(const solve::SolvedClip& a, const solve::SolvedClip& b, const char* what) {
  EXPECT_TRUE(same_bits(a.rotations, b.rotations)) << what;
  EXPECT_TRUE(same_bits(a.root_translations, b.root_translations)) << what;
  EXPECT_EQ(a.root_scale, b.root_scale) << what;
  EXPECT_EQ(a.totals.wahba, b.totals.wahba) << what;
  EXPECT_EQ(a.totals.swing, b.totals.swing) << what;
  EXPECT_EQ(a.totals.fallback, b.totals.fallback) << what;
  EXPECT_EQ(a.totals.held, b.totals.held) << what;
  EXPECT_EQ(a.totals.continued, b.totals.continued) << what;
}

// The demo motion over 400 s at 30 fps (12,001 frames): its right wrist is below the confidence
// threshold for 0.375 ≤ t/duration < 0.45, i.e. frames 4500–5399, which holds or falls back on
// the right arm. With 5 threads the nominal split at frame 4800 lies inside that window.
// The demo's relaxed arms bend their elbows 5–20°, and a bend that small takes its sign from the
// previous frame's twist (RigVector::free_twist_from_deg), so no range could start there: both
// elbows are bent at least 30° here (wrists moved, the bend plane kept), so that every frame can
// start a range unless a test makes it depend on the previous ones.
keypoints::KeypointClip long_demo_clip() {
  keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.duration_s = 400.0, .fps = 30.0});
  const auto np = static_cast<size_t>(clip.point_count());
  const double min_bend = 30.0 * std::numbers::pi / 180.0;
  for (const char* side : {"left_", "right_"}) {
    const std::string s = side;
    const int sh = clip.find(s + "shoulder"), el = clip.find(s + "elbow"), wr = clip.find(s + "wrist");
    for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f) {
      math::Vec3* p = clip.positions.data() + f * np;
      const math::Vec3 u = (p[el] - p[sh]).normalized(), v = p[wr] - p[el];
      if (std::acos(std::clamp(u.dot(v.normalized()), -1.0, 1.0)) >= min_bend) continue;
      math::Vec3 side_dir = v - v.dot(u) * u;
      if (side_dir.norm() < 1e-6) side_dir = u.cross(math::Vec3::UnitX());
      p[wr] = p[el] + v.norm() * (std::cos(min_bend) * u + std::sin(min_bend) * side_dir.normalized());
    }
  }
  return clip;
}

TEST(SolveParallel, ThreadCountsGiveTheSerialResultBitForBit) {
  keypoints::KeypointClip clip = long_demo_clip();
  // Whole frames missing (every joint held) around the 2-thread split (frame 6000) as well.
  const auto np = static_cast<size_t>(clip.point_count());
  for (size_t f = 5990; f < 6010; ++f)
    for (size_t k = 0; k < np; ++k) clip.confidence[f * np + k] = 0.0f;
  const HumanoidRig s = humanoid_setup(clip);
  solve::SolveParams serial;
  auto one = solve::solve_clip(s.skel, s.plan, clip, serial);
  ASSERT_TRUE(one) << one.error().to_string();
  ASSERT_GT(one->totals.held + one->totals.fallback, 0);  // the clip exercises the stateful paths
  for (int threads : {2, 3, 5, 7, 0}) {
    solve::SolveParams p;
    p.threads = threads;
    auto many = solve::solve_clip(s.skel, s.plan, clip, p);
    ASSERT_TRUE(many) << many.error().to_string();
    expect_identical(*one, *many, ("threads " + std::to_string(threads)).c_str());
  }
}

TEST(SolveParallel, ClipWhereEveryFrameDependsOnThePreviousOneIsStillExact) {
  keypoints::KeypointClip clip = long_demo_clip();
  // The right wrist missing throughout: the right forearm is held or falls back in every frame,
  // so no frame can start a range and the solve runs on one thread.
  const int wrist = clip.find("right_wrist");
  ASSERT_GE(wrist, 0);
  for (int f = 0; f < clip.frame_count(); ++f)
    clip.confidence[static_cast<size_t>(f) * static_cast<size_t>(clip.point_count()) + static_cast<size_t>(wrist)] = 0.0f;
  const HumanoidRig s = humanoid_setup(clip);
  auto one = solve::solve_clip(s.skel, s.plan, clip, {});
  ASSERT_TRUE(one);
  ASSERT_GE(one->totals.held + one->totals.fallback, clip.frame_count());
  solve::SolveParams p;
  p.threads = 4;
  auto many = solve::solve_clip(s.skel, s.plan, clip, p);
  ASSERT_TRUE(many);
  expect_identical(*one, *many, "threads 4");
}

// The left arm held sideways with its forearm bent up and 30° back (120° round from the hinge its
// swing from the T-pose rest gives, the "goalpost" of bend_reference_test.cpp): bent 90° on frames
// 5000–5899, which sets the upper arm's twist, then only 10° on frames 5900–6100 around the
// 2-thread split (frame 6000). A 10° bend takes its sign from the previous frame's twist, so a
// range must not start there: solved fresh, the same frame would read the rest's hinge and bend
// the elbow backwards.
TEST(SolveParallel, ASmallElbowBendSignedByThePreviousTwistIsNoSplitPoint) {
  keypoints::KeypointClip clip = long_demo_clip();
  const int lh = clip.find("left_hip"), rh = clip.find("right_hip"), sh = clip.find("left_shoulder"),
            el = clip.find("left_elbow"), wr = clip.find("left_wrist");
  const auto np = static_cast<size_t>(clip.point_count());
  const double deg = std::numbers::pi / 180.0;
  for (int f = 5000; f <= 6100; ++f) {
    const auto at = [&](int p) -> math::Vec3& { return clip.positions[static_cast<size_t>(f) * np + static_cast<size_t>(p)]; };
    const math::Vec3 left = (at(lh) - at(rh)).normalized();
    const math::Vec3 back = -left.cross(math::Vec3::UnitY()).normalized();
    const math::Vec3 up = back.cross(left).normalized();
    const double lu = (at(el) - at(sh)).norm(), lf = (at(wr) - at(el)).norm();
    const double flex = (f < 5900 ? 90.0 : 10.0) * deg;
    const math::Vec3 bend = std::cos(30.0 * deg) * up + std::sin(30.0 * deg) * back;
    at(el) = at(sh) + lu * left;
    at(wr) = at(el) + lf * (std::cos(flex) * left + std::sin(flex) * bend);
  }
  const HumanoidRig s = humanoid_setup(clip);
  auto one = solve::solve_clip(s.skel, s.plan, clip, {});
  ASSERT_TRUE(one) << one.error().to_string();
  EXPECT_EQ(one->totals.continued, 201);  // the left elbow on frames 5900–6100, nothing else
  solve::SolveParams p;
  p.threads = 2;
  auto many = solve::solve_clip(s.skel, s.plan, clip, p);
  ASSERT_TRUE(many);
  expect_identical(*one, *many, "threads 2");
}

TEST(SolveParallel, ProgressIsReportedOnTheCallingThreadAndEndsAtTheTotal) {
  const keypoints::KeypointClip clip = long_demo_clip();
  const HumanoidRig s = humanoid_setup(clip);
  solve::SolveParams p;
  p.threads = 3;
  const auto caller = std::this_thread::get_id();
  int last_done = 0, calls = 0;
  bool other_thread = false, decreasing = false;
  auto r = solve::solve_clip(s.skel, s.plan, clip, p, [&](int done, int total) {
    other_thread |= std::this_thread::get_id() != caller;
    decreasing |= done < last_done;
    EXPECT_EQ(total, clip.frame_count());
    last_done = done;
    ++calls;
  });
  ASSERT_TRUE(r);
  EXPECT_FALSE(other_thread);
  EXPECT_FALSE(decreasing);
  EXPECT_GT(calls, 1);
  EXPECT_EQ(last_done, clip.frame_count());
}

TEST(SolveParallel, NegativeThreadCountIsRejected) {
  solve::SolveParams p;
  p.threads = -1;
  const Status st = p.validate();
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace keyrig
