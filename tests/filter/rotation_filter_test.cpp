#include "keyrig/filter/rotation_filter.hpp"
#include "keyrig/math/rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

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

TEST(RotationFilter, StreamTwistTurnsAtMostItsSpeedLimit) {
  // A twist the references cannot pin down jumps: 150° about the bone in one frame at 30 fps
  // (video2bvh's elbow plane flips so). The filtered twist turns at most 720°/s (24° a frame) and
  // then arrives; a swing step of the same size is not limited; a 360°/s twist is not held back.
  const skeleton::Skeleton skel = chain();
  const double dt = 1.0 / 30.0;
  const double limit = math::rad_from_deg(720.0) * dt;  // the default
  RotationFilter twist(skel, {0}), swing(skel, {0});
  std::vector<Quat> tw, sw;
  for (int i = 0; i < 40; ++i) {
    const double angle = i < 10 ? 0.0 : math::rad_from_deg(150.0);
    Quat a = about(Vec3::UnitX(), angle), b = about(Vec3::UnitZ(), angle);
    twist.filter(i * dt, std::span<Quat>(&a, 1));
    swing.filter(i * dt, std::span<Quat>(&b, 1));
    tw.push_back(a);
    sw.push_back(b);
  }
  double twist_step = 0.0, swing_step = 0.0;
  for (size_t i = 1; i < tw.size(); ++i) {
    twist_step = std::max(twist_step, math::angle_of(tw[i] * tw[i - 1].conjugate()));
    swing_step = std::max(swing_step, math::angle_of(sw[i] * sw[i - 1].conjugate()));
  }
  EXPECT_LE(twist_step, limit + 1e-9);
  EXPECT_GT(swing_step, 2.0 * limit);  // the swing's One Euro filter follows a step in a few frames
  EXPECT_LT(math::angle_of(tw.back() * about(Vec3::UnitX(), math::rad_from_deg(150.0)).conjugate()), 0.01);

  // 0° → 150° → 300° (= −60°): the held-back twist goes back the short way (60°), not on through
  // the half-turn (300°, 13 frames).
  RotationFilter back(skel, {0});
  std::vector<Quat> bw;
  for (int i = 0; i < 40; ++i) {
    const double angle = i < 10 ? 0.0 : i == 10 ? math::rad_from_deg(150.0) : math::rad_from_deg(300.0);
    Quat a = about(Vec3::UnitX(), angle);
    back.filter(i * dt, std::span<Quat>(&a, 1));
    bw.push_back(a);
  }
  double travelled = 0.0;
  for (size_t i = 1; i < bw.size(); ++i) travelled += math::angle_of(bw[i] * bw[i - 1].conjugate());
  EXPECT_LT(travelled, math::rad_from_deg(60.0 + 2 * 24.0 + 1.0));
  EXPECT_LT(math::angle_of(bw.back() * about(Vec3::UnitX(), math::rad_from_deg(300.0)).conjugate()), 0.01);

  // The largest lag behind a steady 360°/s twist in its second second.
  auto steady_lag = [&](const RotationFilterParams& params) {
    RotationFilter f(skel, {0}, params);
    double lag = 0.0;
    for (int i = 0; i < 60; ++i) {
      const Quat target = about(Vec3::UnitX(), math::rad_from_deg(360.0) * i * dt);
      Quat q = target;
      f.filter(i * dt, std::span<Quat>(&q, 1));
      if (i >= 30) lag = std::max(lag, math::angle_of(q * target.conjugate()));
    }
    return lag;
  };
  RotationFilterParams unlimited;
  unlimited.stream_max_twist_speed_dps = std::numeric_limits<double>::infinity();
  EXPECT_NEAR(steady_lag({}), steady_lag(unlimited), 1e-9);
}

// Rigs whose joints have large, non-symmetric rest local rotations (a leg hanging from a body
// bone pointing up is a half-turn away from its parent): three limbs under a root, with the
// given rest rotations and bone ends in arbitrary joint-frame directions (glTF-style) or along +Y
// (Blender-style). `with_rest` false gives the same bones with identity rest rotations.
skeleton::Skeleton turned_rig(bool with_rest) {
  const Quat rests[3] = {about(Vec3(1.0, 0.0, 0.3), kPi * 175.0 / 180.0),   // a leg: bone flipped down
                         about(Vec3(0.2, 0.1, 1.0), kPi * 150.0 / 180.0),   // an arm
                         about(Vec3(0.6, -0.8, 0.1), kPi * 179.5 / 180.0)};  // next to a half-turn
  const Vec3 tails[3] = {Vec3(0.0, 0.4, 0.0), Vec3(0.05, 0.3, -0.1), Vec3(0.1, 0.05, 0.2)};
  skeleton::SkeletonDesc d;
  skeleton::JointDesc root;
  root.name = "root";
  d.joints.push_back(root);
  for (int i = 0; i < 3; ++i) {
    skeleton::JointDesc j;
    j.name = "limb" + std::to_string(i);
    j.parent = 0;
    j.rest_local.translation = Vec3(0.1 * i, -0.1, 0.0);
    if (with_rest) j.rest_local.rotation = rests[i];
    j.tail_local = tails[i];
    d.joints.push_back(j);
  }
  auto s = skeleton::build_skeleton(d);
  EXPECT_TRUE(s);
  return *s;
}

// A smooth walk-like motion relative to rest: swing about two axes across the bone and a twist.
std::vector<Quat> smooth_motion(const skeleton::Skeleton& skel, const std::vector<int>& joints, int frames, double fps) {
  std::vector<Quat> rot;
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    for (int j : joints) {
      const Vec3 a = bone_axis(skel, j);
      const Vec3 u = a.unitOrthogonal(), v = a.cross(u);
      const Quat r = about(u, 0.5 * std::sin(2.0 * kPi * 0.9 * t + j)) * about(v, 0.3 * std::sin(2.0 * kPi * 0.6 * t)) *
                     about(a, 0.25 * std::sin(2.0 * kPi * 0.8 * t + 0.5 * j));
      rot.push_back(skel.rest_local(j).rotation * r);
    }
  }
  return rot;
}

double max_step(const std::vector<Quat>& rot, size_t nj, size_t k) {
  double m = 0.0;
  for (size_t f = 1; f * nj < rot.size(); ++f)
    m = std::max(m, math::angle_of(rot[f * nj + k] * rot[(f - 1) * nj + k].conjugate()));
  return m;
}

// The split is taken relative to the rest rotation: a rig's rest rotations, however large, change
// nothing (filtering R·r gives R·filter(r)), the output stays close to a smooth input and never
// jumps. Split on the absolute local rotation, the twist of the bones next to a half-turn swept
// through hundreds of degrees and the filter swung them by tens of degrees.
TEST(RotationFilter, LargeRestRotationsDoNotSwingTheBones) {
  const skeleton::Skeleton turned = turned_rig(true), plain = turned_rig(false);
  const std::vector<int> joints = {1, 2, 3};
  const size_t nj = joints.size();
  const int frames = 240;
  const double fps = 60.0;
  std::vector<double> times;
  for (int f = 0; f < frames; ++f) times.push_back(f / fps);
  const std::vector<Quat> input = smooth_motion(turned, joints, frames, fps);
  const std::vector<Quat> input_plain = smooth_motion(plain, joints, frames, fps);

  std::vector<Quat> off = input, off_plain = input_plain, str = input, str_plain = input_plain;
  ASSERT_TRUE(smooth_rotations_zero_phase(turned, joints, times, off));
  ASSERT_TRUE(smooth_rotations_zero_phase(plain, joints, times, off_plain));
  RotationFilter f(turned, joints), f_plain(plain, joints);
  for (size_t i = 0; i < size_t(frames); ++i) {
    f.filter(times[i], std::span(str).subspan(i * nj, nj));
    f_plain.filter(times[i], std::span(str_plain).subspan(i * nj, nj));
  }
  for (size_t k = 0; k < nj; ++k) {
    SCOPED_TRACE(turned.name(joints[k]));
    const Quat rest = turned.rest_local(joints[k]).rotation;
    double off_err = 0.0, str_err = 0.0, str_err_plain = 0.0, same = 0.0;
    for (size_t i = 0; i < size_t(frames); ++i) {
      const size_t at = i * nj + k;
      off_err = std::max(off_err, math::angle_of(off[at] * input[at].conjugate()));
      str_err = std::max(str_err, math::angle_of(str[at] * input[at].conjugate()));
      str_err_plain = std::max(str_err_plain, math::angle_of(str_plain[at] * input_plain[at].conjugate()));
      same = std::max(same, math::angle_of(off[at] * Quat(rest * off_plain[at]).conjugate()));
      same = std::max(same, math::angle_of(str[at] * Quat(rest * str_plain[at]).conjugate()));
      if (i > 0) {
        EXPECT_GT(off[at].coeffs().dot(off[at - nj].coeffs()), 0.0) << i;  // sign-continuous
        EXPECT_GT(str[at].coeffs().dot(str[at - nj].coeffs()), 0.0) << i;
      }
    }
    EXPECT_LT(same, 1e-6);
    EXPECT_LT(off_err, kPi / 180.0);                  // zero-phase: within 1° of a smooth motion
    EXPECT_LT(str_err, str_err_plain + 1e-6);         // causal: no more lag than without rest rotations
    EXPECT_LT(str_err, 8.0 * kPi / 180.0);
    const double in_step = max_step(input, nj, k);
    EXPECT_LT(max_step(off, nj, k), in_step + 0.1 * kPi / 180.0);
    EXPECT_LT(max_step(str, nj, k), in_step + 0.1 * kPi / 180.0);
  }
  EXPECT_NEAR(math::angle_of(rest_rotation(turned, 3)), kPi * 179.5 / 180.0, 1e-9);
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
  p = {};
  p.stream_max_twist_speed_dps = 0.0;
  EXPECT_FALSE(p.validate());
  p.stream_max_twist_speed_dps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(p.validate());
  std::vector<Quat> wrong(3, Quat::Identity());
  auto s = smooth_rotations_zero_phase(skel, std::vector<int>{0, 1}, t, wrong);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace keyrig::filter
