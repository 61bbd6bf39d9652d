#include <gtest/gtest.h>

#include <random>

#include "keyrig/math/rotation.hpp"

using namespace keyrig::math;

namespace {

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 v(n(rng), n(rng), n(rng));
  return v.normalized();
}

}  // namespace

TEST(Swing, MapsFromOntoTo) {
  std::mt19937 rng(1234);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 a = random_unit(rng) * 3.0, b = random_unit(rng) * 0.2;
    const Quat q = swing_rotation(a, b);
    EXPECT_LT((q * a.normalized() - b.normalized()).norm(), 1e-9) << "seed 1234, i " << i;
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    // Minimal: the angle equals the angle between the directions.
    EXPECT_NEAR(angle_of(q), std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)), 1e-6);
  }
}

TEST(Swing, OppositeVectorsGiveHalfTurnNotNaN) {
  for (const Vec3& a : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, -1), Vec3(1, 2, 3).normalized()}) {
    const Quat q = swing_rotation(a, -a);
    ASSERT_TRUE(q.coeffs().allFinite());
    EXPECT_LT((q * a + a).norm(), 1e-9);
    EXPECT_NEAR(angle_of(q), kPi, 1e-9);
    // Nearly opposite: still accurate.
    const Vec3 b = (-a + Vec3(1e-7, -2e-7, 1e-7)).normalized();
    const Quat q2 = swing_rotation(a, b);
    ASSERT_TRUE(q2.coeffs().allFinite());
    EXPECT_LT((q2 * a - b).norm(), 1e-6);
    EXPECT_NEAR(q2.norm(), 1.0, 1e-15);
  }
}

TEST(Swing, IdenticalVectorsGiveIdentity) {
  const Vec3 a(0.3, -0.2, 0.9);
  EXPECT_NEAR(angle_of(swing_rotation(a, a * 2.0)), 0.0, 1e-12);
}

// The half-angle form keeps its relative accuracy for tiny angles, on vectors of any length.
TEST(Swing, TinyAnglesStayAccurate) {
  const Vec3 a = Vec3(0.3, -0.2, 0.9) * 40.0, axis = Vec3(1.0, 2.0, -0.5).cross(a).normalized();
  for (double angle : {1e-4, 1e-7, 1e-10}) {
    const Vec3 b = Quat(Eigen::AngleAxisd(angle, axis)) * a * 1e-3;
    const Quat q = swing_rotation(a, b);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_NEAR(2.0 * q.vec().norm(), angle, 1e-6 * angle) << angle;
    EXPECT_LT((q.vec().normalized() - axis).norm(), 1e-6) << angle;
  }
  // Lengths whose product would overflow or underflow a double: still a unit rotation onto `to`.
  for (const double scale : {1e160, 1e-160}) {
    const Vec3 big = Vec3(0.3, -0.2, 0.9) * scale, other = Vec3(-0.5, 0.1, 0.4);
    const Quat q = swing_rotation(big, other);
    ASSERT_TRUE(q.coeffs().allFinite()) << scale;
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT((q * big.stableNormalized() - other.normalized()).norm(), 1e-12) << scale;
  }
}

TEST(ClosedForm, RowByRowConstructionMapsAToB) {
  // R = cI + [v]x + k v vᵀ is correct only when written with rows as rows. Writing the same
  // nine numbers into a column-major constructor gives Rᵀ, the inverse rotation.
  const Vec3 a = Vec3(1, 0.2, -0.3).normalized();
  const Vec3 b = Vec3(-0.1, 1, 0.4).normalized();
  const Mat3 r = closed_form_rotation_between(a, b);
  EXPECT_LT((r * a - b).norm(), 1e-12);
  EXPECT_GT((r.transpose() * a - b).norm(), 0.1);  // the transposition trap
  EXPECT_LT((r - swing_rotation(a, b).toRotationMatrix()).norm(), 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
}

TEST(Wahba, RecoversKnownRotationWithNonSymmetricAxes) {
  std::mt19937 rng(99);
  const Quat truth(Eigen::AngleAxisd(1.1, Vec3(0.2, -0.7, 0.4).normalized()));
  std::vector<Vec3> from, to;
  std::vector<double> w;
  for (int i = 0; i < 5; ++i) {
    const Vec3 a = random_unit(rng) * (i + 1.0);
    from.push_back(a);
    to.push_back(truth * a * 0.5);  // lengths do not matter
    w.push_back(1.0 + i);
  }
  const WahbaSolution s = solve_wahba(from, to, w);
  ASSERT_TRUE(s.well_posed);
  EXPECT_NEAR(std::abs(s.rotation.dot(truth)), 1.0, 1e-12);
}

TEST(Wahba, TwoReferencesFixTwist) {
  const Quat truth(Eigen::AngleAxisd(2.5, Vec3(1, 1, 0).normalized()));
  const std::vector<Vec3> from{Vec3(0, 1, 0), Vec3(1, 0, 0)};
  const std::vector<Vec3> to{truth * from[0], truth * from[1]};
  const std::vector<double> w{1.0, 0.1};
  const WahbaSolution s = solve_wahba(from, to, w);
  ASSERT_TRUE(s.well_posed);
  EXPECT_NEAR(std::abs(s.rotation.dot(truth)), 1.0, 1e-12);
}

TEST(Wahba, WeightsFavourTheHeavierReference) {
  // Inconsistent references: the result aligns the heavy one better.
  const std::vector<Vec3> from{Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const std::vector<Vec3> to{Vec3(1, 0, 0), Vec3(0.3, 1, 0).normalized()};
  const WahbaSolution s = solve_wahba(from, to, std::vector<double>{10.0, 1.0});
  ASSERT_TRUE(s.well_posed);
  const double err_heavy = (s.rotation * from[0] - to[0]).norm();
  const double err_light = (s.rotation * from[1] - to[1]).norm();
  EXPECT_LT(err_heavy, err_light);
}

TEST(Wahba, CollinearReferencesAreNotWellPosed) {
  const std::vector<Vec3> from{Vec3(0, 1, 0), Vec3(0, -2, 0)};
  const std::vector<Vec3> to{Vec3(1, 0, 0), Vec3(-1, 0, 0)};
  EXPECT_FALSE(solve_wahba(from, to, std::vector<double>{1, 1}).well_posed);
  const std::vector<Vec3> one{Vec3(0, 1, 0)};
  EXPECT_FALSE(solve_wahba(one, one, std::vector<double>{1}).well_posed);
  // Zero weights do not count.
  const std::vector<Vec3> f2{Vec3(0, 1, 0), Vec3(1, 0, 0)};
  EXPECT_FALSE(solve_wahba(f2, f2, std::vector<double>{1, 0}).well_posed);
  EXPECT_TRUE(solve_wahba(f2, f2, std::vector<double>{1, 1}).well_posed);
}

TEST(Wahba, NeverReturnsAReflection) {
  // Mirror-image targets (x flipped): the best *proper* rotation. With weights (3, 1, 2) the
  // optimum of trace(Rᵀ B), B = diag(−3, 1, 2), over rotations is the half turn about Z
  // (score 4; identity scores 0, the half turn about Y 2).
  const std::vector<Vec3> from{Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  const std::vector<Vec3> to{Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  const WahbaSolution s = solve_wahba(from, to, std::vector<double>{3, 1, 2});
  ASSERT_TRUE(s.well_posed);
  const Mat3 r = s.rotation.toRotationMatrix();
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_LT((r - Vec3(-1, -1, 1).asDiagonal().toDenseMatrix()).norm(), 1e-9);
}
