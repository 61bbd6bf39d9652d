// The bend-plane references of the humanoid maps orient the thigh's twist so that the rig's knee
// hinge lines up with the subject's: a Forward/Backward sign slip would flip it.
#include <gtest/gtest.h>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/math/rotation.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/solve/solve.hpp"

using namespace keyrig;
using keypoints::HumanBone;
using math::Vec3;

TEST(BendReference, ThighTwistFollowsTheSubjectsKneeHinge) {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(skel);
  const auto match = keypoints::match_humanoid(*skel);
  ASSERT_TRUE(match.is_humanoid());
  const auto axes = keypoints::humanoid_body_axes(*skel, match);
  ASSERT_TRUE(axes);
  const auto map = keypoints::humanoid_map(*skel, match, keypoints::Layout::MediaPipe33);
  const auto clip = demo::synthesize_mediapipe_clip({});  // includes a squat: knees bend forward
  auto plan = solve::compile_plan(*skel, map, clip.names, &*axes);
  ASSERT_TRUE(plan) << plan.error().to_string();
  auto solved = solve::solve_clip(*skel, *plan, clip, {});
  ASSERT_TRUE(solved);
  const int hip = clip.find("left_hip"), knee = clip.find("left_knee"), ankle = clip.find("left_ankle");
  const int thigh = match[HumanBone::LeftUpperLeg];
  // The rig's hinge axis at rest: cross(thigh direction, backward) = the body's left.
  const Vec3 rest_dir = math::translation_of(skel->rest_world()[static_cast<size_t>(match[HumanBone::LeftLowerLeg])]) -
                        math::translation_of(skel->rest_world()[static_cast<size_t>(thigh)]);
  const Vec3 rest_hinge = rest_dir.normalized().cross(Vec3(-axes->col(2))).normalized();
  const math::Quat rest_rot = math::rotation_of(skel->rest_world()[static_cast<size_t>(thigh)]);
  int checked = 0;
  skeleton::Pose pose;
  for (int f = 0; f < clip.frame_count(); ++f) {
    const Vec3 u = clip.position(f, knee) - clip.position(f, hip);
    const Vec3 v = clip.position(f, ankle) - clip.position(f, knee);
    const Vec3 bend = u.cross(v);
    if (bend.norm() / (u.norm() * v.norm()) < 0.2) continue;  // nearly straight: no hinge to follow
    solve::pose_at(*skel, *solved, f, pose);
    const auto world = skeleton::compute_world(*skel, pose);
    const math::Quat rot = math::rotation_of(world[static_cast<size_t>(thigh)]);
    const Vec3 hinge = rot * (rest_rot.conjugate() * rest_hinge);
    EXPECT_GT(hinge.dot(bend.normalized()), 0.95) << "frame " << f;
    ++checked;
  }
  EXPECT_GT(checked, 5) << "the clip should bend the knee clearly in several frames";
}
