// eval/direction_error: the angle between a posed rig's reference directions and the keypoints'.
#include "keyrig/eval/direction_error.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/math/conventions.hpp"

using namespace keyrig;
using math::Vec3;

namespace {

// A vertical chain root (0, 0, 0) → a (0, 1, 0) → b (0, 2, 0), with a non-identity rest rotation
// on `a` so that rest_dir_local differs from the world direction.
skeleton::Skeleton chain() {
  skeleton::SkeletonDesc d;
  d.joints.resize(3);
  d.joints[0].name = "root";
  d.joints[1].name = "a";
  d.joints[1].parent = 0;
  d.joints[1].rest_local.translation = Vec3(0, 1, 0);
  d.joints[1].rest_local.rotation = math::Quat(Eigen::AngleAxisd(0.7, Vec3::UnitX()));
  d.joints[2].name = "b";
  d.joints[2].parent = 1;
  d.joints[2].rest_local.translation = d.joints[1].rest_local.rotation.conjugate() * Vec3(0, 1, 0);
  auto s = skeleton::build_skeleton(d);
  EXPECT_TRUE(s);
  return *s;
}

// One frame: the rest positions, with b swung about a by `angle_rad` around +Z.
keypoints::KeypointClip clip_with_b_swung(double angle_rad, float b_confidence = 1.0f) {
  keypoints::KeypointClip c;
  c.names = {"root", "a", "b"};
  c.times_s = {0.0};
  c.positions = {Vec3(0, 0, 0), Vec3(0, 1, 0),
                 Vec3(0, 1, 0) + Vec3(-std::sin(angle_rad), std::cos(angle_rad), 0)};
  c.confidence = {1.0f, 1.0f, b_confidence};
  return c;
}

}  // namespace

TEST(DirectionError, RestPoseAgainstSwungPointGivesTheSwingAngle) {
  const skeleton::Skeleton skel = chain();
  const keypoints::KeypointClip clip = clip_with_b_swung(math::rad_from_deg(30.0));
  auto plan = solve::compile_plan(skel, keypoints::identity_map(skel, clip.names), clip.names);
  ASSERT_TRUE(plan) << plan.error().to_string();
  const std::vector<skeleton::Pose> poses{skeleton::rest_pose(skel)};
  const eval::DirectionErrors e = eval::direction_errors(skel, *plan, clip, poses);
  ASSERT_EQ(e.refs.size(), 2u);
  ASSERT_EQ(e.frame_count, 1);
  for (size_t k = 0; k < e.refs.size(); ++k) {
    if (e.labels[k] == "root -> a") {
      EXPECT_NEAR(e.at(0, static_cast<int>(k)), 0.0, 1e-9);
    } else if (e.labels[k] == "a -> b") {
      EXPECT_NEAR(e.at(0, static_cast<int>(k)), 30.0, 1e-9);
    } else {
      ADD_FAILURE() << "unexpected reference " << e.labels[k];
    }
  }
}

TEST(DirectionError, PosingTheRigLikeTheKeypointsGivesZero) {
  const skeleton::Skeleton skel = chain();
  const keypoints::KeypointClip clip = clip_with_b_swung(math::rad_from_deg(-50.0));
  auto plan = solve::compile_plan(skel, keypoints::identity_map(skel, clip.names), clip.names);
  ASSERT_TRUE(plan);
  // Rotate `a` by the same swing in the world: local = R_z(-50°) · rest (a's parent is unrotated).
  skeleton::Pose pose = skeleton::rest_pose(skel);
  pose.local[1].rotation = math::Quat(Eigen::AngleAxisd(math::rad_from_deg(-50.0), Vec3::UnitZ())) *
                           pose.local[1].rotation;
  const std::vector<skeleton::Pose> poses{pose};
  const eval::DirectionErrors e = eval::direction_errors(skel, *plan, clip, poses);
  for (size_t k = 0; k < e.refs.size(); ++k)
    EXPECT_NEAR(e.at(0, static_cast<int>(k)), 0.0, 1e-6) << e.labels[k];
  // The opposite swing doubles the error: the sign matters.
  pose.local[1].rotation = math::Quat(Eigen::AngleAxisd(math::rad_from_deg(100.0), Vec3::UnitZ())) *
                           pose.local[1].rotation;
  const std::vector<skeleton::Pose> flipped{pose};
  const eval::DirectionErrors f = eval::direction_errors(skel, *plan, clip, flipped);
  for (size_t k = 0; k < f.refs.size(); ++k)
    if (f.labels[k] == "a -> b") {
      EXPECT_NEAR(f.at(0, static_cast<int>(k)), 100.0, 1e-6);
    }
}

TEST(DirectionError, UnconfidentPointsAreNotMeasured) {
  const skeleton::Skeleton skel = chain();
  const keypoints::KeypointClip clip = clip_with_b_swung(0.3, 0.2f);
  auto plan = solve::compile_plan(skel, keypoints::identity_map(skel, clip.names), clip.names);
  ASSERT_TRUE(plan);
  const std::vector<skeleton::Pose> poses{skeleton::rest_pose(skel)};
  const eval::DirectionErrors e = eval::direction_errors(skel, *plan, clip, poses, 0.5);
  for (size_t k = 0; k < e.refs.size(); ++k) {
    if (e.labels[k] == "a -> b") {
      EXPECT_TRUE(std::isnan(e.at(0, static_cast<int>(k))));
    } else {
      EXPECT_NEAR(e.at(0, static_cast<int>(k)), 0.0, 1e-9);
    }
  }
}

TEST(DirectionError, SummaryIgnoresNaNAndInterpolatesPercentiles) {
  const double nan = std::nan("");
  const std::vector<double> v{4.0, nan, 1.0, 3.0, 2.0};
  const eval::Summary s = eval::summarize(v);
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.p95, 3.85);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  const eval::Summary none = eval::summarize(std::vector<double>{nan});
  EXPECT_EQ(none.count, 0);
  EXPECT_TRUE(std::isnan(none.median));
}
