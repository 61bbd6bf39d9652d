#include "keyrig/filter/joint_limits.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::filter {
namespace {

using keypoints::HumanBone;
using math::Vec3;

constexpr double kDeg = std::numbers::pi / 180.0;

struct Rig {
  skeleton::Skeleton skel;
  keypoints::HumanoidMatch match;
  math::Mat3 axes;
};
Rig demo_rig() {
  auto s = skeleton::build_skeleton(demo::build_humanoid_desc());
  EXPECT_TRUE(s.ok());
  Rig r{std::move(*s), {}, math::Mat3::Identity()};
  r.match = keypoints::match_humanoid(r.skel);
  r.axes = *keypoints::humanoid_body_axes(r.skel, r.match);
  return r;
}

// The knee's local rotation that swings the shin by `angle` about the body's left axis (world):
// positive = the ankle goes backwards (a normal knee bend), negative = forwards (hyper-extension).
math::Quat knee_bend(const Rig& r, int knee, double angle) {
  const int thigh = r.skel.parent(knee);
  const math::Mat3 thigh_world = r.skel.rest_world()[static_cast<size_t>(thigh)].block<3, 3>(0, 0);
  // Rotating about +left (world +X for the demo, facing +Z) by +angle moves a downward shin to −Z (back).
  const Vec3 axis_in_thigh = (thigh_world.transpose() * r.axes.col(0)).normalized();
  return (math::Quat(Eigen::AngleAxisd(angle, axis_in_thigh)) * r.skel.rest_local(knee).rotation).normalized();
}

// Angle of the shin behind (+) or in front of (−) the thigh's line, in the body's sagittal plane.
double flexion_deg(const Rig& r, const skeleton::Pose& pose, int knee) {
  const std::vector<Vec3> p = skeleton::joint_positions(r.skel, pose);
  const int hip = r.skel.parent(knee), ankle = r.match[HumanBone::LeftFoot];
  const Vec3 thigh = p[static_cast<size_t>(knee)] - p[static_cast<size_t>(hip)];
  const Vec3 shin = p[static_cast<size_t>(ankle)] - p[static_cast<size_t>(knee)];
  const double s = thigh.cross(shin).dot(r.axes.col(0));  // + when the shin swings back (about +left)
  return std::atan2(s, thigh.dot(shin)) / kDeg;
}

TEST(JointLimits, KneesNeverBendBackwards) {
  const Rig r = demo_rig();
  const JointLimits limits = humanoid_joint_limits(r.skel, r.match, r.axes);
  const int knee = r.match[HumanBone::LeftLowerLeg];
  ASSERT_GE(knee, 0);
  skeleton::Pose pose = skeleton::rest_pose(r.skel);
  pose.local[static_cast<size_t>(knee)].rotation = knee_bend(r, knee, -40.0 * kDeg);  // bent the wrong way
  EXPECT_NEAR(flexion_deg(r, pose, knee), -40.0, 1e-6);
  apply_joint_limits(limits, pose);
  const double after = flexion_deg(r, pose, knee);
  EXPECT_GE(after, -5.0 - 1e-6);  // pushed to the soft edge, 5° of hyper-extension at most
  EXPECT_LT(after, -4.0);         // approached softly, not reflected forward
  // Slight hyper-extension (tracker noise on a straight leg) passes unchanged.
  const math::Quat slight = knee_bend(r, knee, -2.0 * kDeg);
  pose.local[static_cast<size_t>(knee)].rotation = slight;
  apply_joint_limits(limits, pose);
  EXPECT_LT(pose.local[static_cast<size_t>(knee)].rotation.angularDistance(slight), 1e-9);
}

// keyrig pose's default set: the two knees and the two elbows, with the same limits as in the
// full set.
TEST(JointLimits, TheHingeSetHoldsKneesAndElbowsOnly) {
  const Rig r = demo_rig();
  const JointLimits all = humanoid_joint_limits(r.skel, r.match, r.axes);
  const JointLimits hinges = humanoid_joint_limits(r.skel, r.match, r.axes, HumanoidLimitSet::Hinges);
  ASSERT_EQ(hinges.limits.size(), 4u);
  EXPECT_GT(all.limits.size(), 10u);
  for (const JointLimit& k : hinges.limits) {
    EXPECT_TRUE(k.joint == r.match[HumanBone::LeftLowerLeg] || k.joint == r.match[HumanBone::RightLowerLeg] ||
                k.joint == r.match[HumanBone::LeftLowerArm] || k.joint == r.match[HumanBone::RightLowerArm])
        << k.joint;
    const auto same = std::find_if(all.limits.begin(), all.limits.end(), [&](const JointLimit& l) { return l.joint == k.joint; });
    ASSERT_NE(same, all.limits.end());
    EXPECT_LT((same->cone_axis - k.cone_axis).norm(), 1e-15);
    EXPECT_EQ(same->cone_half_angle_rad, k.cone_half_angle_rad);
  }
}

TEST(JointLimits, NormalBendsAndStraightLegsPassUnchanged) {
  const Rig r = demo_rig();
  const JointLimits limits = humanoid_joint_limits(r.skel, r.match, r.axes);
  const int knee = r.match[HumanBone::LeftLowerLeg];
  for (double deg : {0.0, 30.0, 90.0, 130.0}) {
    skeleton::Pose pose = skeleton::rest_pose(r.skel);
    const math::Quat q = knee_bend(r, knee, deg * kDeg);
    pose.local[static_cast<size_t>(knee)].rotation = q;
    apply_joint_limits(limits, pose);
    EXPECT_LT(pose.local[static_cast<size_t>(knee)].rotation.angularDistance(q), 1e-9) << deg;
  }
  // Beyond full flexion (150°): limited.
  skeleton::Pose pose = skeleton::rest_pose(r.skel);
  pose.local[static_cast<size_t>(knee)].rotation = knee_bend(r, knee, 175.0 * kDeg);
  apply_joint_limits(limits, pose);
  EXPECT_LT(flexion_deg(r, pose, knee), 150.0 + 1e-6);
  EXPECT_GT(flexion_deg(r, pose, knee), 140.0);
}

TEST(JointLimits, ElbowsBendForwardOnly) {
  const Rig r = demo_rig();
  const JointLimits limits = humanoid_joint_limits(r.skel, r.match, r.axes);
  const int elbow = r.match[HumanBone::LeftLowerArm];
  const int upper = r.skel.parent(elbow);
  const math::Mat3 upper_world = r.skel.rest_world()[static_cast<size_t>(upper)].block<3, 3>(0, 0);
  // T-pose left arm along +X: bending forward moves the hand to +Z, i.e. a rotation about −Y.
  const Vec3 axis = (upper_world.transpose() * Vec3(0, -1, 0)).normalized();
  auto bent = [&](double deg) {
    skeleton::Pose pose = skeleton::rest_pose(r.skel);
    pose.local[static_cast<size_t>(elbow)].rotation =
        math::Quat(Eigen::AngleAxisd(deg * kDeg, axis)) * r.skel.rest_local(elbow).rotation;
    return pose;
  };
  const int hand = r.match[HumanBone::LeftHand];
  skeleton::Pose forward = bent(80.0), backward = bent(-50.0);
  const math::Quat fq = forward.local[static_cast<size_t>(elbow)].rotation;
  apply_joint_limits(limits, forward);
  apply_joint_limits(limits, backward);
  EXPECT_LT(forward.local[static_cast<size_t>(elbow)].rotation.angularDistance(fq), 1e-9);
  const std::vector<Vec3> p = skeleton::joint_positions(r.skel, backward);
  const Vec3 forearm = p[static_cast<size_t>(hand)] - p[static_cast<size_t>(elbow)];
  EXPECT_GT(forearm.normalized().z(), -std::sin(4.0 * kDeg) - 1e-6);  // at most 4° behind the arm line
}

TEST(JointLimits, TwistIsClampedSoftly) {
  const Rig r = demo_rig();
  const JointLimits limits = humanoid_joint_limits(r.skel, r.match, r.axes);
  const int knee = r.match[HumanBone::LeftLowerLeg];
  const JointLimit* lim = nullptr;
  for (const JointLimit& l : limits.limits)
    if (l.joint == knee) lim = &l;
  ASSERT_NE(lim, nullptr);
  const Vec3 r_axis = lim->rest_rotation * lim->bone_axis_local;
  for (double deg : {10.0, 90.0, -70.0}) {
    skeleton::Pose pose = skeleton::rest_pose(r.skel);
    pose.local[static_cast<size_t>(knee)].rotation =
        math::Quat(Eigen::AngleAxisd(deg * kDeg, r_axis)) * lim->rest_rotation;
    EXPECT_NEAR(limit_angles(*lim, pose.local[static_cast<size_t>(knee)].rotation).twist_rad, deg * kDeg, 1e-9);
    apply_joint_limits(limits, pose);
    const double t = limit_angles(*lim, pose.local[static_cast<size_t>(knee)].rotation).twist_rad / kDeg;
    if (std::abs(deg) < 25.0) {
      EXPECT_NEAR(t, deg, 1e-6);
    } else {
      EXPECT_NEAR(std::abs(t), 30.0, 3.0) << deg;  // the knee's ±30° range, approached softly
    }
    EXPECT_LE(std::abs(t), 30.0 + 1e-9);
  }
}

TEST(JointLimits, PresetsCoverTheFoundBonesButNotTheRoot) {
  const Rig r = demo_rig();
  const JointLimits limits = humanoid_joint_limits(r.skel, r.match, r.axes);
  EXPECT_GE(limits.limits.size(), 18u);
  for (const JointLimit& l : limits.limits) EXPECT_NE(l.joint, r.match[HumanBone::Hips]);
}

}  // namespace
}  // namespace keyrig::filter
