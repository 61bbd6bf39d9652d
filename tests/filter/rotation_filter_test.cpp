#include "keyrig/filter/rotation_filter.hpp"
#include "keyrig/math/rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace keyrig::filter {
namespace {

using math::Quat;
using math::Vec3;
constexpr double kPi = std::numbers::pi;

// A two-joint chain: "upper" with its bone along +X (child at (0.3, 0, 0)), "lower" a leaf.
skeleton::Skeleton chain() {
  skeleton::SkeletonDesc d;
  skeleton::JointDesc a;
  a.name = "upper";
  skeleton::JointDesc b;
  b.name = "lower";
  b.parent = 0;
  b.rest_local.translation = Vec3(0.3, 0.0, 0.0);
  d.joints = {a, b};
  auto s = skeleton::build_skeleton(d);
  EXPECT_TRUE(s);
  return *s;
}

Quat about(const Vec3& axis, double angle) { return Quat(Eigen::AngleAxisd(angle, axis.normalized())); }

TEST(RotationFilter, SwingTwistRecomposesAndSeparates) {
  const Vec3 axis = Vec3::UnitX();
  const Quat q = about(Vec3(0, 0, 1), 0.7) * about(axis, 0.4);
  const SwingTwist st = swing_twist(q, axis);
  EXPECT_NEAR(std::abs((st.swing * st.twist).coeffs().dot(q.coeffs())), 1.0, 1e-12);
  EXPECT_NEAR(st.swing.vec().dot(axis), 0.0, 1e-12);          // swing axis ⟂ bone
  EXPECT_NEAR(st.twist.vec().cross(axis).norm(), 0.0, 1e-12);  // twist about the bone
  EXPECT_NEAR(2.0 * std::atan2(st.twist.vec().dot(axis), st.twist.w()), 0.4, 1e-12);
  EXPECT_EQ(bone_axis(chain(), 0), axis);
}

TEST(RotationFilter, ConstantRotationsAndSignFlipsAreUnchanged) {
  const skeleton::Skeleton skel = chain();
  const Quat q = about(Vec3(1, 2, 3), 1.1);
  RotationFilter f(skel, {0});
  std::vector<double> times;
  std::vector<Quat> offline;
  for (int i = 0; i < 50; ++i) {
    Quat r[1] = {i % 2 ? Quat(-q.coeffs()) : q};  // the same rotation with alternating signs
    f.filter(i / 30.0, r);
    EXPECT_NEAR(std::abs(r[0].coeffs().dot(q.coeffs())), 1.0, 1e-12) << i;
    times.push_back(i / 30.0);
    offline.push_back(i % 2 ? Quat(-q.coeffs()) : q);
  }
  ASSERT_TRUE(smooth_rotations_zero_phase(skel, std::vector<int>{0}, times, offline));
  for (size_t i = 0; i < offline.size(); ++i) {
    EXPECT_NEAR(offline[i].coeffs().dot(q.coeffs()), 1.0, 1e-9) << i;  // and sign-continuous
    EXPECT_NEAR(offline[i].norm(), 1.0, 1e-12);
  }
}

// Twist noise is removed more strongly than swing noise, and strength 0 leaves a joint alone.
TEST(RotationFilter, TwistIsSmoothedMoreThanSwingAndStrengthZeroIsOff) {
  const skeleton::Skeleton skel = chain();
  const Vec3 axis = Vec3::UnitX();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 0.05);
  std::vector<double> times;
  std::vector<Quat> rot;
  const int frames = 600;
  for (int i = 0; i < frames; ++i) {
    times.push_back(i / 60.0);
    rot.push_back(about(Vec3::UnitZ(), 0.5 + n(rng)) * about(axis, 0.3 + n(rng)));
  }
  auto residual = [&](const std::vector<Quat>& r) {
    double swing = 0.0, twist = 0.0;
    for (const Quat& q : r) {
      const SwingTwist st = swing_twist(q, axis);
      swing += std::abs(2.0 * std::atan2(st.swing.vec().norm(), std::abs(st.swing.w())) - 0.5);
      twist += std::abs(2.0 * std::atan2(st.twist.vec().dot(axis), st.twist.w()) - 0.3);
    }
    return std::pair{swing / frames, twist / frames};
  };
  const auto raw = residual(rot);
  std::vector<Quat> off = rot;
  ASSERT_TRUE(smooth_rotations_zero_phase(skel, std::vector<int>{0}, times, off));
  const auto smoothed = residual(off);
  EXPECT_LT(smoothed.first, 0.6 * raw.first);
  EXPECT_LT(smoothed.second / raw.second, 0.85 * smoothed.first / raw.first);  // 3 Hz twist vs 6 Hz swing

  std::vector<Quat> streamed = rot;
  RotationFilter f(skel, {0});
  for (int i = 0; i < frames; ++i) f.filter(times[size_t(i)], std::span(streamed).subspan(size_t(i), 1));
  const auto s = residual(streamed);
  EXPECT_LT(s.second, 0.6 * raw.second);

  RotationFilterParams p;
  p.strength = {{"upper", 0.0}};
  std::vector<Quat> untouched = rot;
  ASSERT_TRUE(smooth_rotations_zero_phase(skel, std::vector<int>{0}, times, untouched, p));
  for (int i = 0; i < frames; ++i) EXPECT_EQ(untouched[size_t(i)].coeffs(), rot[size_t(i)].coeffs());
}

TEST(RotationFilter, TwistUnwrapsThroughHalfTurns) {
  // A steady twist through ±π: the filter must not spin the long way round.
  const skeleton::Skeleton skel = chain();
  std::vector<double> times;
  std::vector<Quat> rot;
  for (int i = 0; i < 240; ++i) {
    times.push_back(i / 60.0);
    rot.push_back(about(Vec3::UnitX(), 0.05 * i));
  }
  std::vector<Quat> off = rot;
  ASSERT_TRUE(smooth_rotations_zero_phase(skel, std::vector<int>{0}, times, off));
  for (size_t i = 5; i + 5 < rot.size(); ++i) EXPECT_LT(math::angle_of(off[i] * rot[i].conjugate()), 1e-3) << i;
}

TEST(RotationFilter, ValidateAndSizes) {
  const skeleton::Skeleton skel = chain();
  RotationFilterParams p;
  p.offline_twist_hz = 0.0;
  std::vector<Quat> r(4, Quat::Identity());
  const std::vector<double> t = {0.0, 0.1};
  EXPECT_FALSE(smooth_rotations_zero_phase(skel, std::vector<int>{0, 1}, t, r, p));
  p = {};
  p.strength = {{"lower", -1.0}};
  EXPECT_FALSE(p.validate());
  std::vector<Quat> wrong(3, Quat::Identity());
  auto s = smooth_rotations_zero_phase(skel, std::vector<int>{0, 1}, t, wrong);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace keyrig::filter
