// pose_clip's result does not depend on PoseOptions::threads (bit for bit), and the foot lock
// fed with the leg skeleton's poses gives what it gives on full poses (the former way).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/filter/foot_lock.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig {
namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

skeleton::Skeleton humanoid() {
  auto s = skeleton::build_skeleton(demo::build_humanoid_desc());
  EXPECT_TRUE(s);
  return *s;
}

// The demo motion (squat, wave, wrist dropout) over 200 s, i.e. 6,001 frames at 30 fps, so that
// the solve splits into ranges; a few teleports and a dropout for the cleaning to repair.
keypoints::KeypointClip demo_clip() {
  keypoints::KeypointClip c = demo::synthesize_mediapipe_clip({.duration_s = 200.0, .fps = 30.0});
  const auto np = static_cast<size_t>(c.point_count());
  for (size_t f = 1000; f < 6000; f += 997) c.positions[f * np + 15] += math::Vec3(0.8, 0.0, 0.0);
  for (size_t f = 3000; f < 3004; ++f) c.confidence[f * np + 27] = 0.0f;
  return c;
}

TEST(PoseParallel, DefaultStagesGiveTheSameResultOnAnyThreadCount) {
  const skeleton::Skeleton skel = humanoid();
  const keypoints::KeypointClip clip = demo_clip();
  pipeline::PoseOptions serial;
  serial.threads = 1;
  auto one = pipeline::pose_clip(skel, clip, {}, {}, {}, serial);
  ASSERT_TRUE(one) << one.error().to_string();
  // The defaults ran: offline cleaning, depth repair, foot lock.
  ASSERT_EQ(one->feet, pipeline::FeetMode::Lock);
  ASSERT_EQ(one->depth, pipeline::DepthMode::Auto);
  ASSERT_GT(one->cleanup.outliers.gated, 0);
  for (int threads : {2, 3, 0}) {
    pipeline::PoseOptions o;
    o.threads = threads;
    auto many = pipeline::pose_clip(skel, keypoints::KeypointClip(clip), {}, {}, {}, o);  // the rvalue overload
    ASSERT_TRUE(many) << many.error().to_string();
    const std::string what = "threads " + std::to_string(threads);
    EXPECT_EQ(one->solved.rotation_joints, many->solved.rotation_joints) << what;
    EXPECT_TRUE(same_bits(one->solved.rotations, many->solved.rotations)) << what;
    EXPECT_TRUE(same_bits(one->solved.root_translations, many->solved.root_translations)) << what;
    EXPECT_EQ(one->solved.root_scale, many->solved.root_scale) << what;
    EXPECT_EQ(one->contact, many->contact) << what;
    EXPECT_TRUE(same_bits(one->prepared.positions, many->prepared.positions)) << what;
    EXPECT_TRUE(same_bits(one->prepared.confidence, many->prepared.confidence)) << what;
    EXPECT_EQ(one->cleanup.summary(), many->cleanup.summary()) << what;
  }
}

TEST(PoseParallel, FootLockOnTheLegSkeletonEqualsTheLockOnFullPoses) {
  const skeleton::Skeleton skel = humanoid();
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.duration_s = 20.0, .fps = 30.0});
  pipeline::PoseOptions free_feet;
  free_feet.feet = pipeline::FeetMode::Free;
  auto unlocked = pipeline::pose_clip(skel, clip, {}, {}, {}, free_feet);
  ASSERT_TRUE(unlocked);
  auto locked = pipeline::pose_clip(skel, clip, {}, {}, {}, {});
  ASSERT_TRUE(locked);
  ASSERT_EQ(locked->feet, pipeline::FeetMode::Lock);
  // The former post-processing: a full pose per frame, locked, every channel read back.
  const solve::SolvedClip& s = unlocked->solved;
  std::vector<skeleton::Pose> poses(s.times_s.size());
  for (size_t f = 0; f < poses.size(); ++f) solve::pose_at(skel, s, static_cast<int>(f), poses[f]);
  const std::vector<filter::LegChain> legs = filter::humanoid_legs(skel, unlocked->map.match);
  ASSERT_EQ(legs.size(), 2u);
  auto report = filter::lock_feet(skel, legs, s.times_s, poses);
  ASSERT_TRUE(report);
  long contact = 0;
  for (const auto& leg : report->contact) contact += std::count(leg.begin(), leg.end(), true);
  ASSERT_GT(contact, 0);  // the lock did something
  EXPECT_EQ(report->contact, locked->contact);
  std::vector<int> joints = s.rotation_joints;
  for (const filter::LegChain& l : legs)
    for (int j : {l.upper, l.lower, l.foot})
      if (std::find(joints.begin(), joints.end(), j) == joints.end()) joints.push_back(j);
  std::sort(joints.begin(), joints.end());
  ASSERT_EQ(locked->solved.rotation_joints, joints);
  std::vector<math::Quat> expected;
  for (const skeleton::Pose& p : poses)
    for (int j : joints) expected.push_back(p.local[static_cast<size_t>(j)].rotation);
  EXPECT_TRUE(same_bits(expected, locked->solved.rotations));
  EXPECT_FALSE(same_bits(unlocked->solved.rotations, locked->solved.rotations));
}

TEST(PoseParallel, NegativeThreadCountIsRejected) {
  pipeline::PoseOptions o;
  o.threads = -2;
  const Status st = o.validate();
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace keyrig
