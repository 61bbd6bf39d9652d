// keyrig/math/conventions.hpp — the one place where keyrig's geometric conventions are stated.
// tests/math/conventions_test.cpp is the authority; docs/conventions.md explains them.
//
//  * Frame: right-handed, +Y up, +Z forward (the glTF frame). A character facing +Z has its
//    own left side at +X.
//  * Units: metres, seconds, radians. Readers convert to these once; writers convert out once.
//  * Vectors are columns; matrices multiply on the left: p_world = world_from_joint * p_joint.
//    Transforms are named by the frames they connect (`a_from_b` maps b-coordinates to a).
//    Compositions chain: world_from_joint = world_from_parent * parent_from_joint.
//  * Storage is column-major (Eigen's default and glTF's): m(r, c) is row r, column c, and
//    m.col(3).head<3>() is the translation of an affine Mat4:
//
//        | m(0,0) m(0,1) m(0,2) m(0,3) |     | Xx Yx Zx Tx |
//        | m(1,0) m(1,1) m(1,2) m(1,3) |  =  | Xy Yy Zy Ty |     (X, Y, Z: the frame's axes,
//        | m(2,0) m(2,1) m(2,2) m(2,3) |     | Xz Yz Zz Tz |      T: its origin, all in the
//        |   0      0      0      1    |     |  0  0  0  1 |      parent frame)
//
//    A 16-float array in glTF is m(0,0), m(1,0), m(2,0), m(3,0), m(0,1), ... (column by column).
//  * Quaternions are unit and, whenever stored as four numbers, stored x, y, z, w (glTF order).
//    Build them only through quat_from_xyzw / quat_from_wxyz (math/types.hpp): Eigen's
//    4-argument constructor takes w first while its coeffs() stores w last.
//  * Rotations are active: R * v rotates the vector v; a positive angle turns
//    counter-clockwise looking down the axis toward the origin (+90° about Z maps +X to +Y).
#pragma once

namespace keyrig::math {

inline constexpr double kPi = 3.14159265358979323846;

// Degrees/radians at API boundaries only; inside the library everything is radians.
constexpr double deg_from_rad(double angle_rad) { return angle_rad * 180.0 / kPi; }
constexpr double rad_from_deg(double angle_deg) { return angle_deg * kPi / 180.0; }

}  // namespace keyrig::math
