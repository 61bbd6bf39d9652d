// keyrig/math/types.hpp — thin aliases over Eigen plus named constructors.
// Conventions (column vectors, column-major, x-y-z-w quaternions) are in math/conventions.hpp.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <span>

#include "keyrig/math/conventions.hpp"

namespace keyrig::math {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;  // column-major
using Quat = Eigen::Quaterniond;
using Vec3f = Eigen::Vector3f;
using Mat4f = Eigen::Matrix4f;

// Quaternion from its components, named by their order. Neither normalises.
inline Quat quat_from_xyzw(double x, double y, double z, double w) { return Quat(w, x, y, z); }
inline Quat quat_from_wxyz(double w, double x, double y, double z) { return Quat(w, x, y, z); }
inline std::array<double, 4> to_xyzw(const Quat& q) { return {q.x(), q.y(), q.z(), q.w()}; }

// 3x3 from rows (reads like a textbook) or from columns (reads like a frame: axes X, Y, Z).
inline Mat3 mat3_from_rows(const Vec3& r0, const Vec3& r1, const Vec3& r2) {
  Mat3 m;
  m.row(0) = r0.transpose();
  m.row(1) = r1.transpose();
  m.row(2) = r2.transpose();
  return m;
}
inline Mat3 mat3_from_columns(const Vec3& c0, const Vec3& c1, const Vec3& c2) {
  Mat3 m;
  m.col(0) = c0;
  m.col(1) = c1;
  m.col(2) = c2;
  return m;
}
inline Mat4 mat4_from_rows(const Vec4& r0, const Vec4& r1, const Vec4& r2, const Vec4& r3) {
  Mat4 m;
  m.row(0) = r0.transpose();
  m.row(1) = r1.transpose();
  m.row(2) = r2.transpose();
  m.row(3) = r3.transpose();
  return m;
}
inline Mat4 mat4_from_columns(const Vec4& c0, const Vec4& c1, const Vec4& c2, const Vec4& c3) {
  Mat4 m;
  m.col(0) = c0;
  m.col(1) = c1;
  m.col(2) = c2;
  m.col(3) = c3;
  return m;
}
// From/to a 16-number array stored column by column (glTF's `matrix`, accessor MAT4).
inline Mat4 mat4_from_column_major(std::span<const double, 16> a) {
  Mat4 m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m(r, c) = a[static_cast<size_t>(c * 4 + r)];
  return m;
}
inline std::array<double, 16> to_column_major(const Mat4& m) {
  std::array<double, 16> a{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) a[static_cast<size_t>(c * 4 + r)] = m(r, c);
  return a;
}

// Affine helpers for Mat4 in the layout drawn in conventions.hpp.
inline Vec3 translation_of(const Mat4& m) { return m.block<3, 1>(0, 3); }
inline Mat3 linear_of(const Mat4& m) { return m.block<3, 3>(0, 0); }
inline Vec3 transform_point(const Mat4& a_from_b, const Vec3& p_b) {
  return a_from_b.block<3, 3>(0, 0) * p_b + a_from_b.block<3, 1>(0, 3);
}
inline Vec3 transform_vector(const Mat4& a_from_b, const Vec3& v_b) {
  return a_from_b.block<3, 3>(0, 0) * v_b;
}
// Rotation part of an affine matrix whose linear part is a rotation times a positive uniform
// scale (what keyrig skeletons allow). Orthonormalised, so small drift does not accumulate.
Quat rotation_of(const Mat4& m);

// Translation, rotation, scale: matrix = T * R * S (glTF node order).
struct Transform {
  Vec3 translation = Vec3::Zero();
  Quat rotation = Quat::Identity();
  Vec3 scale = Vec3::Ones();

  static Transform identity() { return {}; }
  Mat4 to_matrix() const;
};

}  // namespace keyrig::math
