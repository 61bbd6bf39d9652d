#include "keyrig/math/types.hpp"

#include <Eigen/SVD>

namespace keyrig::math {

Mat4 Transform::to_matrix() const {
  Mat4 m = Mat4::Identity();
  m.block<3, 3>(0, 0) = rotation.normalized().toRotationMatrix() * scale.asDiagonal();
  m.block<3, 1>(0, 3) = translation;
  return m;
}

Quat rotation_of(const Mat4& m) {
  // Polar decomposition via SVD gives the nearest rotation even with rounding drift.
  const Mat3 a = linear_of(m);
  Eigen::JacobiSVD<Mat3> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Mat3 u = svd.matrixU();
    u.col(2) *= -1.0;
    r = u * svd.matrixV().transpose();
  }
  return Quat(r).normalized();
}

}  // namespace keyrig::math
