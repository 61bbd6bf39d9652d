// keyrig/math/rotation.hpp — rotations from direction correspondences.
// Frames: both arguments of each function are in the same (any) frame; the result is a
// rotation in that frame. Unit-free (directions are normalised internally). No allocation.
#pragma once

#include <span>

#include "keyrig/math/types.hpp"

namespace keyrig::math {

// The minimal ("swing") rotation R with R * from/|from| == to/|to|.
// Robust for all pairs: when `from` and `to` are (nearly) opposite, the result is a half turn
// about an axis perpendicular to `from` (the least-aligned coordinate axis crossed with
// `from`), never NaN. Preconditions: both vectors non-zero and finite (asserted).
Quat swing_rotation(const Vec3& from, const Vec3& to);

// The textbook closed form R = c·I + [v]x + k·v·vᵀ (v = a×b, c = a·b, k = 1/(1+c)) for unit
// a, b, built row by row with mat3_from_rows so that R * a == b. Singular for opposite vectors:
// kept as the oracle in tests (valid for c > -1 + 1e-6); use swing_rotation in code.
Mat3 closed_form_rotation_between(const Vec3& a_unit, const Vec3& b_unit);

// Weighted Wahba / Kabsch problem: the rotation R minimising Σ w_i |to_i − R·from_i|² over
// unit-normalised pairs (zero-length pairs and zero weights are skipped): the proper rotation
// (det = +1) of the SVD of B = Σ w_i to_i from_iᵀ. solve_wahba takes, in order: Davenport's
// quaternion eigenproblem solved as QUEST does (Newton on the characteristic polynomial, eigenvector
// from the adjugate; no trigonometry) when its largest eigenvalue is well separated, which is
// nearly always; else the closed-form eigen-decomposition of BᵀB refined by Newton steps; else,
// for near-degenerate problems, the SVD. solve_wahba_svd is the plain SVD, kept as the
// reference: tests check that both agree to 1e-12 rad on the quaternion path and 1e-11 rad
// on the others.
struct WahbaSolution {
  Quat rotation = Quat::Identity();
  // False when the references do not fix a rotation (fewer than two pairs that are not
  // collinear); `rotation` is then the identity and callers should fall back to swing.
  bool well_posed = false;
};
WahbaSolution solve_wahba(std::span<const Vec3> from, std::span<const Vec3> to,
                          std::span<const double> weights);
WahbaSolution solve_wahba_svd(std::span<const Vec3> from, std::span<const Vec3> to,
                              std::span<const double> weights);

// Angle of a rotation in [0, pi].
double angle_of(const Quat& q);

}  // namespace keyrig::math
