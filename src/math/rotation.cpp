#include "keyrig/math/rotation.hpp"

#include <Eigen/SVD>
#include <cassert>
#include <cmath>

namespace keyrig::math {

Quat swing_rotation(const Vec3& from, const Vec3& to) {
  assert(from.allFinite() && to.allFinite());
  const double nf = from.norm();
  const double nt = to.norm();
  assert(nf > 0.0 && nt > 0.0);
  const Vec3 a = from / nf;
  const Vec3 b = to / nt;
  const double c = a.dot(b);
  if (c < -1.0 + 1e-9) {
    // Opposite: half turn about any axis perpendicular to a. Cross with the coordinate axis
    // least aligned with a, so the axis is well conditioned.
    Vec3 helper = Vec3::UnitX();
    const Vec3 abs_a = a.cwiseAbs();
    if (abs_a.y() < abs_a.x() && abs_a.y() <= abs_a.z()) helper = Vec3::UnitY();
    else if (abs_a.z() < abs_a.x() && abs_a.z() < abs_a.y()) helper = Vec3::UnitZ();
    const Vec3 axis = a.cross(helper).normalized();
    return Quat(Eigen::AngleAxisd(kPi, axis));
  }
  // Half-angle form: q = (a×b, 1 + a·b) normalised. Accurate down to tiny angles and valid
  // until the opposite case above.
  const Vec3 v = a.cross(b);
  Quat q = quat_from_xyzw(v.x(), v.y(), v.z(), 1.0 + c);
  q.normalize();
  return q;
}

Mat3 closed_form_rotation_between(const Vec3& a, const Vec3& b) {
  const Vec3 v = a.cross(b);
  const double c = a.dot(b);
  const double k = 1.0 / (1.0 + c);
  // R = c·I + [v]x + k·v·vᵀ, written row by row: row i lists R(i, 0), R(i, 1), R(i, 2).
  return mat3_from_rows(Vec3(c + k * v.x() * v.x(), -v.z() + k * v.x() * v.y(), v.y() + k * v.x() * v.z()),
                        Vec3(v.z() + k * v.y() * v.x(), c + k * v.y() * v.y(), -v.x() + k * v.y() * v.z()),
                        Vec3(-v.y() + k * v.z() * v.x(), v.x() + k * v.z() * v.y(), c + k * v.z() * v.z()));
}

WahbaSolution solve_wahba(std::span<const Vec3> from, std::span<const Vec3> to,
                          std::span<const double> weights) {
  assert(from.size() == to.size() && from.size() == weights.size());
  Mat3 b = Mat3::Zero();
  int used = 0;
  Vec3 first_dir = Vec3::Zero();
  bool non_collinear = false;
  for (size_t i = 0; i < from.size(); ++i) {
    const double nf = from[i].norm();
    const double nt = to[i].norm();
    if (!(weights[i] > 0.0) || !(nf > 1e-12) || !(nt > 1e-12)) continue;
    const Vec3 a = from[i] / nf;
    b += weights[i] * (to[i] / nt) * a.transpose();
    if (used == 0) {
      first_dir = a;
    } else if (a.cross(first_dir).norm() > 1e-3) {
      non_collinear = true;
    }
    ++used;
  }
  WahbaSolution out;
  if (used < 2 || !non_collinear) return out;
  Eigen::JacobiSVD<Mat3> svd(b, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3& u = svd.matrixU();
  const Mat3& v = svd.matrixV();
  Mat3 d = Mat3::Identity();
  d(2, 2) = (u * v.transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Vec3 s = svd.singularValues();
  // The second singular value vanishes when all weighted references are collinear on at
  // least one side (the target side may collapse even if the source side does not).
  if (s(1) <= 1e-6 * s(0)) return out;
  out.rotation = Quat(u * d * v.transpose()).normalized();
  out.well_posed = true;
  return out;
}

double angle_of(const Quat& q) {
  const Quat n = q.normalized();
  return 2.0 * std::atan2(n.vec().norm(), std::abs(n.w()));
}

}  // namespace keyrig::math
