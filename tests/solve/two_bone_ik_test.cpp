#include "keyrig/solve/two_bone_ik.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace keyrig::solve {
namespace {

using math::Vec3;

TEST(TwoBoneIk, ReachesReachableTargetsKeepingLengthsAndBendSide) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    SCOPED_TRACE("seed 1234, trial " + std::to_string(trial));
    const Vec3 a(u(rng), 1.0 + u(rng), u(rng));
    const Vec3 b = a + (0.45 + 0.05 * u(rng)) * Vec3(0.2 * u(rng), -1.0, 0.3 * u(rng)).normalized();
    const Vec3 c = b + (0.40 + 0.05 * u(rng)) * Vec3(0.3 * u(rng), -1.0, -0.4 + 0.2 * u(rng)).normalized();
    const double l1 = (b - a).norm(), l2 = (c - b).norm();
    const Vec3 n0 = (b - a).cross(c - b).normalized();
    // A target within reach, within about 30° of the current direction a → c.
    const Vec3 dir = ((c - a).normalized() + 0.3 * Vec3(u(rng), u(rng), u(rng))).normalized();
    const double reach = std::abs(l1 - l2) + 0.05 + (l1 + l2 - std::abs(l1 - l2) - 0.1) * 0.5 * (1.0 + u(rng));
    const Vec3 target = a + reach * dir;
    const TwoBoneIk ik = solve_two_bone_ik(a, b, c, target, Vec3::UnitX());
    ASSERT_TRUE(ik.reached);
    // R·a = b style: the deltas, applied to the chain, produce the reported joints.
    const Vec3 b1 = a + ik.upper_delta * (b - a);
    const Vec3 c1 = b1 + ik.lower_delta * (ik.upper_delta * (c - b));
    EXPECT_LT((b1 - ik.b_new).norm(), 1e-9);
    EXPECT_LT((c1 - ik.c_new).norm(), 1e-9);
    EXPECT_LT((c1 - target).norm(), 1e-9);
    EXPECT_NEAR((b1 - a).norm(), l1, 1e-9);
    EXPECT_NEAR((c1 - b1).norm(), l2, 1e-9);
    // The knee bends to the same side: the new bend normal agrees with the old one.
    EXPECT_GT((b1 - a).cross(c1 - b1).normalized().dot(n0), 0.5);
  }
}

TEST(TwoBoneIk, UnreachableTargetStraightensTowardsIt) {
  const Vec3 a(0, 1, 0), b(0.05, 0.55, 0.1), c(0.02, 0.1, 0.0);
  const Vec3 target(0.3, -0.5, 0.4);
  const TwoBoneIk ik = solve_two_bone_ik(a, b, c, target, Vec3::UnitX());
  EXPECT_FALSE(ik.reached);
  const double l = (b - a).norm() + (c - b).norm();
  EXPECT_NEAR((ik.c_new - a).norm(), l, 1e-6);
  EXPECT_GT((ik.c_new - a).normalized().dot((target - a).normalized()), 1.0 - 1e-9);
}

TEST(TwoBoneIk, StraightChainBendsOnTheHintPlane) {
  const Vec3 a(0, 1, 0), b(0, 0.5, 0), c(0, 0, 0);
  const Vec3 target(0, 0.2, 0);  // closer: the knee must bend
  const TwoBoneIk ik = solve_two_bone_ik(a, b, c, target, Vec3::UnitX());
  EXPECT_TRUE(ik.reached);
  EXPECT_NEAR(ik.b_new.x(), 0.0, 1e-9);  // bent within the plane normal to the hint (the YZ plane)
  EXPECT_GT(std::abs(ik.b_new.z()), 0.1);
}

// A nearly straight chain's own plane is noise: its knee 1° off the hip–ankle line to one side,
// then to the other, would swing the bent knee about that line from one frame to the next. With
// the hint taking over below sin θ = 0.34 both frames bend the knee to the hint's side, at the
// same place; above it the chain's own plane is kept (the default, hint_below_sin = 0, too).
TEST(TwoBoneIk, ANearlyStraightChainBendsOnTheHintsSide) {
  const Vec3 a(0, 1, 0), target(0, 0.25, 0.1);  // closer: the knee must bend
  const Vec3 hint = Vec3::UnitX();                // bend plane YZ, knee towards +Z (w = u × n)
  Vec3 knees[2];
  for (int side = 0; side < 2; ++side) {
    const double off = (side == 0 ? 1.0 : -1.0) * 0.5 * std::sin(1.0 * 3.14159265358979 / 180.0);
    const Vec3 b(0, 0.5, off), c(0, 0, 0);  // knee 1° forward, then 1° back
    const TwoBoneIk ik = solve_two_bone_ik(a, b, c, target, hint, 0.34);
    ASSERT_TRUE(ik.reached);
    EXPECT_LT((ik.c_new - target).norm(), 1e-9);
    knees[side] = ik.b_new;
    const TwoBoneIk own = solve_two_bone_ik(a, b, c, target, hint);  // the chain's own plane
    std::printf("[ik] knee %s: with the hint (%.3f %.3f %.3f), its own plane (%.3f %.3f %.3f)\n",
                side == 0 ? "forward" : "back", ik.b_new.x(), ik.b_new.y(), ik.b_new.z(), own.b_new.x(),
                own.b_new.y(), own.b_new.z());
    if (side == 1) {
      EXPECT_GT((own.b_new - knees[0]).norm(), 0.2);  // without the hint the knee flips
    }
  }
  EXPECT_LT((knees[0] - knees[1]).norm(), 1e-9);
  EXPECT_GT(knees[0].z(), 0.2);  // in front, as the hint says
  // Clearly bent (about 58°), the chain keeps its own plane (XY, normal ∓Z) and side whatever the
  // hint says: here the normal of a knee bent to −X.
  const Vec3 b(0.25, 0.55, 0.0), c(0, 0.1, 0);
  for (const Vec3& other : {Vec3(0, 0, 1), Vec3(0, 0, -1)}) {
    const TwoBoneIk bent = solve_two_bone_ik(a, b, c, Vec3(0, 0.3, 0), other, 0.34);
    EXPECT_LT(std::abs(bent.b_new.z()), 1e-9);
    EXPECT_GT(bent.b_new.x(), 0.1);
  }
  // Folded past 90° (sin falls again: 160° gives 0.34), the chain's own plane is kept too.
  const Vec3 fb(0, 0.5, 0), fc = fb + 0.5 * Vec3(0, std::cos(20.0 * 3.14159265358979 / 180.0),
                                                  std::sin(20.0 * 3.14159265358979 / 180.0));  // back up, 20° forward
  const TwoBoneIk folded = solve_two_bone_ik(a, fb + Vec3(0, 0, 0), fc, Vec3(0, 0.8, 0.1), Vec3(-1, 0, 0), 0.34);
  const TwoBoneIk own = solve_two_bone_ik(a, fb, fc, Vec3(0, 0.8, 0.1), Vec3(-1, 0, 0));
  EXPECT_LT((folded.b_new - own.b_new).norm(), 1e-12);
}

}  // namespace
}  // namespace keyrig::solve
