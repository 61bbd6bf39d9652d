// keyrig/solve/two_bone_ik.hpp — analytic two-bone IK (upper leg / lower leg, upper arm /
// forearm): moves the end of a chain a → b → c to a target, keeping both bone lengths, with the
// middle joint on the chain's current bend plane (the side it bends to is kept).
// All positions in one frame (world, metres); the result rotations are in that frame too.
#pragma once

#include "keyrig/math/types.hpp"

namespace keyrig::solve {

struct TwoBoneIk {
  // Rotation about a to apply to the whole chain (world frame, active: R·(b − a)).
  math::Quat upper_delta = math::Quat::Identity();
  // Rotation about the new b to apply to the lower bone after upper_delta (world frame).
  math::Quat lower_delta = math::Quat::Identity();
  math::Vec3 b_new = math::Vec3::Zero();  // the middle joint after the solve
  math::Vec3 c_new = math::Vec3::Zero();  // the end: the target, or the closest reachable point
  bool reached = false;                   // target within reach (|t − a| in (|l1 − l2|, l1 + l2))
};

// `bend_hint`: the bend plane's normal to use when the chain is straight (e.g. the rig's knee
// hinge axis in this frame). With `hint_below_sin` > 0, a chain bent by θ < 90° with sin θ below it
// takes a normal blended from its own towards the hint (weight smoothstep(sin θ / hint_below_sin)
// on its own, the hint's side kept): a nearly straight chain's own plane is noise (a knee 2° off
// the hip–ankle line), and following it swung the knee about that line from frame to frame.
// Preconditions: non-zero bone lengths (asserted). Does not allocate.
TwoBoneIk solve_two_bone_ik(const math::Vec3& a, const math::Vec3& b, const math::Vec3& c,
                            const math::Vec3& target, const math::Vec3& bend_hint, double hint_below_sin = 0.0);

}  // namespace keyrig::solve
