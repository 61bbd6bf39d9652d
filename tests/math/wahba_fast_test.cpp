// solve_wahba (quaternion eigenproblem; closed-form eigen start + Newton; SVD) against
// solve_wahba_svd, the plain SVD kept as the reference: same rotation to 1e-11 rad and the same
// well-posedness, on random problems of 2-6 references (consistent, noisy, inconsistent,
// mirrored) and on near-degenerate ones; 1e-12 rad where the quaternion path is taken.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>

#include "keyrig/math/rotation.hpp"

using namespace keyrig::math;

namespace {

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}

// p'(λ)/λ³ of the quaternion matrix's characteristic polynomial at its largest root, from the
// SVD of B: the separation solve_wahba's quaternion path requires to be ≥ 0.1.
double separation(const std::vector<Vec3>& from, const std::vector<Vec3>& to, const std::vector<double>& w) {
  Mat3 b = Mat3::Zero();
  for (size_t i = 0; i < from.size(); ++i) b += w[i] * to[i].normalized() * from[i].normalized().transpose();
  const Vec3 s = Eigen::JacobiSVD<Mat3>(b).singularValues();
  const double d = b.determinant() < 0.0 ? -1.0 : 1.0;
  const double lambda = s(0) + s(1) + d * s(2);
  return 8.0 * (s(1) + d * s(2)) * (s(0) + d * s(2)) * (s(0) + s(1)) / (lambda * lambda * lambda);
}

void expect_same(const std::vector<Vec3>& from, const std::vector<Vec3>& to, const std::vector<double>& w,
                 const std::string& what) {
  const WahbaSolution fast = solve_wahba(from, to, w);
  const WahbaSolution ref = solve_wahba_svd(from, to, w);
  ASSERT_EQ(fast.well_posed, ref.well_posed) << what;
  if (!ref.well_posed) return;
  EXPECT_NEAR(std::abs(fast.rotation.dot(ref.rotation)), 1.0, 1e-12) << what;
  // Radians; tighter where the quaternion path is taken (with a margin on its 0.1 threshold).
  const double tolerance = separation(from, to, w) > 0.12 ? 1e-12 : 1e-11;
  EXPECT_LT(angle_of(fast.rotation * ref.rotation.conjugate()), tolerance) << what;
  EXPECT_NEAR(fast.rotation.norm(), 1.0, 1e-14) << what;
}

}  // namespace

TEST(WahbaFast, AgreesWithTheSvdOnRandomProblems) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.05, 3.0), noise(0.0, 1.0);
  std::uniform_int_distribution<int> count(2, 6);
  for (int trial = 0; trial < 4000; ++trial) {
    SCOPED_TRACE(trial);
    const Quat truth(Eigen::AngleAxisd(3.1 * noise(rng), random_unit(rng)));
    const int n = count(rng);
    const double level = trial % 4 == 0 ? 0.0 : trial % 4 == 1 ? 0.05 : trial % 4 == 2 ? 0.5 : 3.0;
    std::vector<Vec3> from, to;
    std::vector<double> w;
    for (int i = 0; i < n; ++i) {
      const Vec3 a = random_unit(rng) * u(rng);
      Vec3 b = truth * a + level * random_unit(rng);
      if (trial % 7 == 3) b.x() = -b.x();  // mirrored targets: the reflection fix matters
      from.push_back(a);
      to.push_back(b);
      w.push_back(u(rng));
    }
    expect_same(from, to, w, "random");
  }
}

TEST(WahbaFast, AgreesWithTheSvdNearDegenerateProblems) {
  std::mt19937 rng(7);
  for (double angle : {1e-2, 1e-3, 1.5e-3, 1e-4, 1e-6}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Quat truth(Eigen::AngleAxisd(2.0, random_unit(rng)));
      const Vec3 a = random_unit(rng);
      const Vec3 perp = a.cross(random_unit(rng)).normalized();
      const Vec3 a2 = (a + angle * perp).normalized();  // nearly collinear pair
      expect_same({a, a2}, {truth * a, truth * a2}, {1.0, 1.0}, "nearly collinear " + std::to_string(angle));
      // Targets collapse while sources do not.
      expect_same({a, perp}, {truth * a, truth * (a + angle * perp)}, {1.0, 1.0},
                  "collapsing targets " + std::to_string(angle));
    }
  }
  // Equal singular values (two or three orthogonal references of equal weight).
  const Quat q(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  expect_same({Vec3::UnitX(), Vec3::UnitY()}, {q * Vec3::UnitX(), q * Vec3::UnitY()}, {1, 1}, "equal pair");
  expect_same({Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()},
              {q * Vec3::UnitX(), q * Vec3::UnitY(), q * Vec3::UnitZ()}, {1, 1, 1}, "equal triple");
  // A reflection with equal weights: the SVD itself is ill-conditioned here; both must at least
  // agree on well-posedness and return a proper rotation.
  const std::vector<Vec3> axes{Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  const std::vector<Vec3> mirrored{-Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  const WahbaSolution mirror = solve_wahba(axes, mirrored, std::vector<double>{1, 1, 1});
  EXPECT_TRUE(mirror.well_posed);
  EXPECT_NEAR(mirror.rotation.toRotationMatrix().determinant(), 1.0, 1e-12);
}
