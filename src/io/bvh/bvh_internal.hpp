// Private helpers shared by the BVH reader and writer: the only Euler-angle code in keyrig.
#pragma once

#include <array>

#include "keyrig/io/bvh.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::io::bvh_detail {

// Axis index 0/1/2 of a rotation channel, or -1 for a position channel.
int rotation_axis(BvhChannel channel);
// Axis index 0/1/2 of a position channel, or -1 for a rotation channel.
int position_axis(BvhChannel channel);

// Active right-handed rotation by angle_rad about coordinate axis 0 (X), 1 (Y) or 2 (Z).
math::Quat axis_rotation(int axis, double angle_rad);

// Angles (a, b, c) in radians with R = R_i(a) · R_j(b) · R_k(c) for the axis permutation
// (i, j, k). b is in [-π/2, π/2]; at gimbal lock (|cos b| ≈ 0) c is set to 0 and a absorbs the
// whole remaining rotation, so the product stays exact.
std::array<double, 3> intrinsic_euler_from_matrix(const math::Mat3& r, int i, int j, int k);

}  // namespace keyrig::io::bvh_detail
