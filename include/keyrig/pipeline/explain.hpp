// keyrig/pipeline/explain.hpp — a joint's motion in words, for `keyrig explain`.
// All quantities in the world frame (metres, degrees only in `angle_deg`).
#pragma once

#include "keyrig/math/types.hpp"

namespace keyrig::pipeline {

struct JointDifference {
  // world_posed · inverse(world_rest): maps the joint's rest placement to its posed one.
  math::Mat4 difference = math::Mat4::Identity();
  math::Vec3 axis = math::Vec3::UnitY();  // unit rotation axis (world); arbitrary if angle ≈ 0
  double angle_deg = 0.0;                 // in [0, 180]
  math::Vec3 rest_position = math::Vec3::Zero();   // joint origin at rest (the pivot)
  math::Vec3 posed_position = math::Vec3::Zero();  // joint origin posed
  double scale = 1.0;                     // uniform scale change (1 = none)
};

// Preconditions: both are affine with a rotation × positive uniform scale linear part.
JointDifference joint_difference(const math::Mat4& world_from_joint_posed,
                                 const math::Mat4& world_from_joint_rest);

}  // namespace keyrig::pipeline
