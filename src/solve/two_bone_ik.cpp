#include "keyrig/solve/two_bone_ik.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "keyrig/math/rotation.hpp"

namespace keyrig::solve {

namespace {

math::Vec3 any_perpendicular(const math::Vec3& v) {
  const math::Vec3 axis = std::abs(v.x()) < 0.9 ? math::Vec3::UnitX() : math::Vec3::UnitY();
  return v.cross(axis).normalized();
}

// The rotation taking the orthonormal frame (x0, y0) to (x1, y1), R·x0 = x1 and R·y0 = y1.
math::Quat frame_rotation(const math::Vec3& x0, const math::Vec3& y0, const math::Vec3& x1, const math::Vec3& y1) {
  math::Mat3 f0, f1;
  f0.col(0) = x0; f0.col(1) = y0; f0.col(2) = x0.cross(y0);
  f1.col(0) = x1; f1.col(1) = y1; f1.col(2) = x1.cross(y1);
  const math::Mat3 r = f1 * f0.transpose();
  return math::Quat(r).normalized();
}

}  // namespace

TwoBoneIk solve_two_bone_ik(const math::Vec3& a, const math::Vec3& b, const math::Vec3& c,
                            const math::Vec3& target, const math::Vec3& bend_hint, double hint_below_sin) {
  TwoBoneIk out;
  const math::Vec3 upper = b - a, lower = c - b;
  const double l1 = upper.norm(), l2 = lower.norm();
  assert(l1 > 0.0 && l2 > 0.0);
  // Bend plane normal: from the current bend, or the hint for a straight chain (blended towards
  // it for a nearly straight one).
  math::Vec3 n = upper.cross(lower);
  const double sin_bend = n.norm() / (l1 * l2);
  math::Vec3 hint = bend_hint - bend_hint.dot(upper) / (l1 * l1) * upper;
  if (hint.norm() < 1e-9) hint = any_perpendicular(upper);
  hint.normalize();
  if (sin_bend < 1e-6) {
    n = hint;
  } else if (sin_bend < hint_below_sin && upper.dot(lower) > 0.0) {  // nearly straight, not folded
    n /= n.norm();
    if (n.dot(hint) < 0.0) n = -n;  // the hint's side: a knee does not bend backwards
    const double t = sin_bend / hint_below_sin, w = t * t * (3.0 - 2.0 * t);
    n = w * n + (1.0 - w) * hint;
    if (n.norm() < 1e-9) n = hint;
  }
  n.normalize();
  const math::Vec3 to_target = target - a;
  const double dist = to_target.norm();
  const double min_d = std::abs(l1 - l2) + 1e-9, max_d = l1 + l2 - 1e-9;
  const double d = std::clamp(dist, min_d, max_d);
  out.reached = dist >= min_d && dist <= max_d;
  math::Vec3 u = dist > 1e-12 ? math::Vec3(to_target / dist) : math::Vec3(upper / l1);
  // w = u × n points to the middle joint's side: for the current chain, with u0 towards c,
  // b − a = p·u0 + q·(u0 × n) with q > 0.
  math::Vec3 w = u.cross(n);
  if (w.norm() < 1e-9) w = any_perpendicular(u);
  w.normalize();
  const double cos_alpha = std::clamp((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d), -1.0, 1.0);
  const double sin_alpha = std::sqrt(std::max(0.0, 1.0 - cos_alpha * cos_alpha));
  out.b_new = a + l1 * (cos_alpha * u + sin_alpha * w);
  out.c_new = a + d * u;
  const math::Vec3 n_new = w.cross(u).normalized();  // n made perpendicular to u
  out.upper_delta = frame_rotation(upper / l1, n, (out.b_new - a) / l1, n_new);
  const math::Vec3 lower_rotated = out.upper_delta * lower;
  out.lower_delta = math::swing_rotation(lower_rotated, out.c_new - out.b_new);
  return out;
}

}  // namespace keyrig::solve
