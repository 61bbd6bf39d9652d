#include "keyrig/math/rotation.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cassert>
#include <cmath>

namespace keyrig::math {

Quat swing_rotation(const Vec3& from, const Vec3& to) {
  assert(from.allFinite() && to.allFinite());
  // Half-angle form on the unnormalised vectors: q = (f×t, |f||t| + f·t), normalised. Accurate
  // down to tiny angles and valid until the opposite case below; two square roots, no
  // per-vector normalisation. Lengths whose product over- or underflows are normalised first.
  const double n = std::sqrt(from.squaredNorm() * to.squaredNorm());
  assert(n > 0.0);
  if (!(n > 1e-150 && n < 1e150)) return swing_rotation(from.stableNormalized(), to.stableNormalized());
  const double w = n + from.dot(to);
  if (w < 1e-9 * n) {
    // Opposite: half turn about any axis perpendicular to `from`. Cross with the coordinate axis
    // least aligned with it, so the axis is well conditioned.
    Vec3 helper = Vec3::UnitX();
    const Vec3 abs_a = from.cwiseAbs();
    if (abs_a.y() < abs_a.x() && abs_a.y() <= abs_a.z()) helper = Vec3::UnitY();
    else if (abs_a.z() < abs_a.x() && abs_a.z() < abs_a.y()) helper = Vec3::UnitZ();
    const Vec3 axis = from.cross(helper).normalized();
    return Quat(Eigen::AngleAxisd(kPi, axis));
  }
  const Vec3 v = from.cross(to);
  const double inv = 1.0 / std::sqrt(v.squaredNorm() + w * w);
  return quat_from_xyzw(inv * v.x(), inv * v.y(), inv * v.z(), inv * w);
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

namespace {

// B = Σ w_i to_i from_iᵀ over unit-normalised, usable pairs, and the sum of their weights; false
// when fewer than two usable pairs or all of them collinear.
bool attitude_profile(std::span<const Vec3> from, std::span<const Vec3> to, std::span<const double> weights,
                      Mat3& b, double& weight_sum) {
  assert(from.size() == to.size() && from.size() == weights.size());
  b = Mat3::Zero();
  weight_sum = 0.0;
  int used = 0;
  Vec3 first_dir = Vec3::Zero();
  bool non_collinear = false;
  for (size_t i = 0; i < from.size(); ++i) {
    const double nf = from[i].norm();
    const double nt = to[i].norm();
    if (!(weights[i] > 0.0) || !(nf > 1e-12) || !(nt > 1e-12)) continue;
    const Vec3 a = from[i] / nf;
    b += weights[i] * (to[i] / nt) * a.transpose();
    weight_sum += weights[i];
    if (used == 0) {
      first_dir = a;
    } else if (a.cross(first_dir).norm() > 1e-3) {
      non_collinear = true;
    }
    ++used;
  }
  return used >= 2 && non_collinear;
}

// The 3×3 minors of a 4×4 matrix `a` (rows r0..r3) from the 2×2 minors of its row pairs (0, 1)
// and (2, 3): minor(i, j) is the determinant of `a` without row i and column j.
struct Minors4 {
  double t[4][4], s[4][4];  // t[p][q] = a0p a1q − a0q a1p, s[p][q] = a2p a3q − a2q a3p
  const Mat4& a;
  explicit Minors4(const Mat4& m) : a(m) {
    for (int p = 0; p < 4; ++p)
      for (int q = 0; q < 4; ++q) {
        t[p][q] = a(0, p) * a(1, q) - a(0, q) * a(1, p);
        s[p][q] = a(2, p) * a(3, q) - a(2, q) * a(3, p);
      }
  }
  double minor(int i, int j) const {
    const int c0 = j == 0 ? 1 : 0, c1 = j <= 1 ? 2 : 1, c2 = j <= 2 ? 3 : 2;
    // Expand along the row that is not part of the remaining 2×2-minor pair.
    const int row = i == 0 ? 1 : i == 1 ? 0 : i == 2 ? 3 : 2;
    const double(&m)[4][4] = i <= 1 ? s : t;
    return a(row, c0) * m[c1][c2] - a(row, c1) * m[c0][c2] + a(row, c2) * m[c0][c1];
  }
};

// Davenport's q-method, solved as QUEST does: the optimal rotation's quaternion (w, x, y, z) is
// the eigenvector of the largest eigenvalue λ of the symmetric, traceless 4×4 matrix N built from
// B (Horn 1987), tr(RᵀB) = qᵀNq. λ is the largest root of N's characteristic polynomial
// λ⁴ − 2‖B‖²λ² − 8 det(B) λ + det(N), reached by Newton steps from Σ w ≥ λ (monotone: above
// the largest root of a polynomial with real roots every derivative is positive); the
// eigenvector is the largest column of adj(N − λI). No trigonometry, no iteration on matrices.
// Accurate to ~1e-13 rad when λ is well separated from N's other eigenvalues, measured by
// p'(λ) = Π (λ − λ_k) ≥ 0.1 λ³ (λ_k = ±σ0 ± σ1 ± σ2 from B's singular values, so this also
// implies a well-posed problem); false otherwise, and the caller takes the slower path.
bool wahba_from_quaternion_eigen(const Mat3& b, double weight_sum, Quat& out) {
  Mat4 n;
  n << b(0, 0) + b(1, 1) + b(2, 2), b(2, 1) - b(1, 2), b(0, 2) - b(2, 0), b(1, 0) - b(0, 1),  //
      b(2, 1) - b(1, 2), b(0, 0) - b(1, 1) - b(2, 2), b(0, 1) + b(1, 0), b(2, 0) + b(0, 2),   //
      b(0, 2) - b(2, 0), b(0, 1) + b(1, 0), -b(0, 0) + b(1, 1) - b(2, 2), b(1, 2) + b(2, 1),  //
      b(1, 0) - b(0, 1), b(2, 0) + b(0, 2), b(1, 2) + b(2, 1), -b(0, 0) - b(1, 1) + b(2, 2);
  const double c2 = -2.0 * b.squaredNorm(), c1 = -8.0 * b.determinant(), c0 = n.determinant();
  double lambda = weight_sum;
  for (int iter = 0; iter < 64; ++iter) {
    const double l2 = lambda * lambda;
    const double p = (l2 + c2) * l2 + c1 * lambda + c0;
    const double dp = (4.0 * l2 + 2.0 * c2) * lambda + c1;
    if (!(dp > 0.0)) return false;
    const double step = p / dp;
    lambda -= step;
    // Quadratic convergence: after a step this small the root is exact to rounding.
    if (!(std::abs(step) > 1e-10 * weight_sum)) break;
  }
  const double l2 = lambda * lambda;
  if (!((4.0 * l2 + 2.0 * c2) * lambda + c1 >= 0.1 * l2 * lambda)) return false;
  n.diagonal().array() -= lambda;
  // adj(N − λI) = (Π (λ_k − λ)) q qᵀ: its largest diagonal entry picks the best-conditioned column.
  const Minors4 minors(n);
  int best = 0;
  double best_minor = std::abs(minors.minor(0, 0));
  for (int i = 1; i < 4; ++i) {
    const double m = std::abs(minors.minor(i, i));
    if (m > best_minor) best_minor = m, best = i;
  }
  Eigen::Vector4d q;
  for (int j = 0; j < 4; ++j) q(j) = ((j + best) % 2 != 0 ? -1.0 : 1.0) * minors.minor(best, j);
  const double norm = q.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return false;
  q /= norm;
  out = Quat(q(0), q(1), q(2), q(3));
  return true;
}

WahbaSolution wahba_from_svd(const Mat3& b) {
  WahbaSolution out;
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

}  // namespace

WahbaSolution solve_wahba_svd(std::span<const Vec3> from, std::span<const Vec3> to,
                              std::span<const double> weights) {
  Mat3 b;
  double weight_sum = 0.0;
  if (!attitude_profile(from, to, weights, b, weight_sum)) return {};
  return wahba_from_svd(b);
}

WahbaSolution solve_wahba(std::span<const Vec3> from, std::span<const Vec3> to,
                          std::span<const double> weights) {
  Mat3 b;
  double weight_sum = 0.0;
  if (!attitude_profile(from, to, weights, b, weight_sum)) return {};
  WahbaSolution out;
  if (wahba_from_quaternion_eigen(b, weight_sum, out.rotation)) {
    out.well_posed = true;
    return out;
  }
  // Second path, for problems whose largest eigenvalue is not well separated (about 3x cheaper
  // than a 3x3 Jacobi SVD, 2x dearer than the quaternion path): B = U Σ Vᵀ, and the optimal proper
  // rotation U·diag(1, 1, det U·det V)·Vᵀ maps v0 → u0, v1 → u1 and v0×v1 → u0×u1. The two
  // leading right singular vectors come from the closed-form eigen-decomposition of BᵀB,
  // u_i = B·v_i / σ_i; Newton steps on tr(Rᵀ B) then restore full double precision (the
  // closed form loses about half the digits). Near-degenerate problems, where that is
  // not reliable, go to the SVD.
  Eigen::SelfAdjointEigenSolver<Mat3> es;
  es.computeDirect(Mat3(b.transpose() * b));
  const Vec3 lambda = es.eigenvalues();  // ascending
  const double s0 = std::sqrt(std::max(lambda(2), 0.0));
  const double s1 = std::sqrt(std::max(lambda(1), 0.0));
  const double s2 = std::sqrt(std::max(lambda(0), 0.0));
  const double d = b.determinant() < 0.0 ? -1.0 : 1.0;
  // Margins: the well-posedness threshold (σ1 ≤ 1e-6 σ0) is decided by the SVD itself, and the
  // Newton step's curvature (smallest eigenvalue σ1 + d·σ2 of its Hessian) must be healthy.
  if (!(s0 > 0.0) || !(s1 > 1e-4 * s0) || !(s1 + d * s2 > 1e-3 * s0)) return wahba_from_svd(b);
  const Vec3 v0 = es.eigenvectors().col(2);
  const Vec3 v1 = (es.eigenvectors().col(1) - es.eigenvectors().col(1).dot(v0) * v0).normalized();
  const Vec3 u0 = (b * v0).normalized();
  Vec3 u1 = b * v1;
  u1 = (u1 - u1.dot(u0) * u0).normalized();
  Mat3 r = u0 * v0.transpose() + u1 * v1.transpose() + u0.cross(u1) * v0.cross(v1).transpose();
  // Newton on f(ω) = tr((R·exp[ω]×)ᵀ B): gradient g = axial part of M = RᵀB, Hessian
  // H = tr(M)·I − sym(M) (positive definite near the optimum by the checks above).
  for (int iter = 0; iter < 3; ++iter) {
    const Mat3 m = r.transpose() * b;
    const Vec3 g(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
    if (!(g.norm() > 1e-15 * s0)) break;
    const Mat3 h = m.trace() * Mat3::Identity() - 0.5 * (m + m.transpose());
    const Vec3 omega = h.inverse() * g;
    const double angle = omega.norm();
    if (!std::isfinite(angle)) return wahba_from_svd(b);
    r = r * Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
  }
  out.rotation = Quat(r).normalized();
  out.well_posed = true;
  return out;
}

double angle_of(const Quat& q) {
  const Quat n = q.normalized();
  return 2.0 * std::atan2(n.vec().norm(), std::abs(n.w()));
}

}  // namespace keyrig::math
