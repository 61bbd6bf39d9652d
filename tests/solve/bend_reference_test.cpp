// The bend-plane references of the humanoid maps orient the thigh's twist so that the rig's knee
// hinge lines up with the subject's: a Forward/Backward sign slip would flip it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/filter/joint_limits.hpp"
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

// A limb bent the wrong way (knee forwards, elbow backwards) must not twist its upper bone by
// 180° to make the bend look normal in the bone's frame: the bend reference is sign-checked
// against the rig's hinge carried by the bone's swing in the posed body, so the upper bone keeps
// its twist and the bend shows (and joint limits can stop it).
TEST(BendReference, AWrongWayBendDoesNotFlipTheUpperBonesTwist) {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(skel);
  const auto match = keypoints::match_humanoid(*skel);
  const auto axes = keypoints::humanoid_body_axes(*skel, match);
  ASSERT_TRUE(axes);
  const auto map = keypoints::humanoid_map(*skel, match, keypoints::Layout::MediaPipe33);
  auto clip = demo::synthesize_mediapipe_clip({});
  const int lh = clip.find("left_hip"), rh = clip.find("right_hip");
  struct Limb {
    const char *a, *b, *c;
    double sign;  // rotation about (bone × body back) that swings the end the wrong way
    HumanBone upper;
  };
  // Knee: the shin swung 40° towards the front; elbow: the forearm 40° towards the back.
  const Limb limbs[] = {{"left_hip", "left_knee", "left_ankle", -1.0, HumanBone::LeftUpperLeg},
                        {"left_shoulder", "left_elbow", "left_wrist", 1.0, HumanBone::LeftUpperArm}};
  for (int f = 0; f < clip.frame_count(); ++f) {
    const Vec3 left = (clip.position(f, lh) - clip.position(f, rh)).normalized();
    const Vec3 back = -left.cross(Vec3::UnitY()).normalized();
    for (const Limb& l : limbs) {
      const int a = clip.find(l.a), b = clip.find(l.b), c = clip.find(l.c);
      const Vec3 bone = (clip.position(f, b) - clip.position(f, a)).normalized();
      Vec3 axis = bone.cross(back);
      if (axis.norm() < 0.3) axis = left;  // bone nearly along the back axis: bend about left
      const double len = (clip.position(f, c) - clip.position(f, b)).norm();
      clip.positions[static_cast<size_t>(f * clip.point_count() + c)] =
          clip.position(f, b) +
          len * (math::Quat(Eigen::AngleAxisd(l.sign * 40.0 * std::numbers::pi / 180.0, axis.normalized())) * bone);
    }
  }
  auto plan = solve::compile_plan(*skel, map, clip.names, &*axes);
  ASSERT_TRUE(plan) << plan.error().to_string();
  auto solved = solve::solve_clip(*skel, *plan, clip, {});
  ASSERT_TRUE(solved);
  const filter::JointLimits presets = filter::humanoid_joint_limits(*skel, match, *axes);
  skeleton::Pose pose;
  for (const Limb& l : limbs) {
    const filter::JointLimit* lim = nullptr;
    for (const auto& x : presets.limits)
      if (x.joint == match[l.upper]) lim = &x;
    ASSERT_NE(lim, nullptr);
    double worst = 0.0;
    for (int f = 0; f < clip.frame_count(); ++f) {
      solve::pose_at(*skel, *solved, f, pose);
      worst = std::max(worst, std::abs(filter::limit_angles(*lim, pose.local[static_cast<size_t>(lim->joint)].rotation).twist_rad));
    }
    EXPECT_LT(worst * 180.0 / std::numbers::pi, 60.0) << l.a << ": the upper bone twisted to undo the bend";
  }
}
