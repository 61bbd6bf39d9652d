#include "keyrig/filter/foot_level.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::filter {
namespace {

using math::Quat;
using math::Vec3;

Quat about(const Vec3& axis, double deg) { return Quat(Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, axis)); }

// The heading is the twist about +Y: exact for yaw · pitch, none for a tilt alone.
TEST(FootLevel, HeadingIsTheTwistAboutUp) {
  const Quat yaw = about(Vec3::UnitY(), 30.0);
  EXPECT_LT(heading_of(yaw * about(Vec3::UnitX(), 20.0)).angularDistance(yaw), 1e-12);
  EXPECT_LT(heading_of(yaw * about(Vec3(1.0, 0.0, 1.0).normalized(), 35.0)).angularDistance(yaw), 1e-12);
  EXPECT_LT(heading_of(about(Vec3::UnitZ(), 50.0)).angularDistance(Quat::Identity()), 1e-12);
  EXPECT_LT(heading_of(about(Vec3::UnitX(), 180.0)).angularDistance(Quat::Identity()), 1e-12);  // degenerate
}

// On the demo humanoid: a shin pitched forward 35° and turned 25° inwards leaves its foot
// pitched with it; levelled, the foot has its rest world orientation turned by the 25° only, and
// its origin does not move. A leg not asked for is left alone.
TEST(FootLevel, FootKeepsItsRestOrientationTurnedByTheShinsHeading) {
  auto built = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(built.ok());
  const skeleton::Skeleton& skel = *built;
  const std::vector<LegChain> legs = humanoid_legs(skel, keypoints::match_humanoid(skel));
  ASSERT_EQ(legs.size(), 2u);
  skeleton::Pose pose = skeleton::rest_pose(skel);
  const Quat turn = about(Vec3::UnitY(), 25.0) * about(Vec3::UnitX(), 35.0);  // world, shin relative to rest
  for (const LegChain& l : legs) {
    // The shin's local rotation that turns its world rotation by `turn` (its parent at rest).
    const Quat parent = math::rotation_of(skel.rest_world()[static_cast<size_t>(skel.parent(l.lower))]);
    const Quat rest_world = math::rotation_of(skel.rest_world()[static_cast<size_t>(l.lower)]);
    pose.local[static_cast<size_t>(l.lower)].rotation = parent.conjugate() * turn * rest_world;
  }
  const std::vector<math::Mat4> before = skeleton::compute_world(skel, pose);
  FootLeveller(skel, legs, {true, false}).apply(pose);
  const std::vector<math::Mat4> after = skeleton::compute_world(skel, pose);
  const auto foot0 = static_cast<size_t>(legs[0].foot), foot1 = static_cast<size_t>(legs[1].foot);
  const Quat expected = about(Vec3::UnitY(), 25.0) * math::rotation_of(skel.rest_world()[foot0]);
  EXPECT_LT(math::rotation_of(after[foot0]).angularDistance(expected), 1e-9);
  // Before, the foot was pitched with the shin by the full turn.
  EXPECT_GT(math::rotation_of(before[foot0]).angularDistance(expected), 0.5);
  EXPECT_LT((math::translation_of(after[foot0]) - math::translation_of(before[foot0])).norm(), 1e-12);
  EXPECT_LT(math::rotation_of(after[foot1]).angularDistance(math::rotation_of(before[foot1])), 1e-12);
}

}  // namespace
}  // namespace keyrig::filter
