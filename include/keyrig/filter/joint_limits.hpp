// keyrig/filter/joint_limits.hpp — per-bone joint limits: a swing cone and a twist range, applied
// softly to a pose, with presets for the humanoid canonical bones (keypoints/humanoid.hpp).
//
// For a joint j with bone axis a (unit, j's frame: towards its tail), the posed bone direction in
// the parent's frame is d = q_j·a (q_j = local rotation). The swing limit keeps d inside a cone
// (axis `cone_axis`, half angle `cone_half_angle_rad`, parent frame). The cone axis need not be the
// rest direction: a knee's cone is tilted towards flexion so that the straight leg sits at its
// edge, which lets the knee bend forwards and never backwards. The twist is the rotation about
// the rest bone axis r = q_rest·a left after removing the swing from q_j·q_rest⁻¹ (radians,
// right-handed about r), kept in [twist_min_rad, twist_max_rad].
// Soft clamp: angles up to (limit − softness) pass unchanged; beyond, they are compressed with
// tanh so that they approach but never pass the limit.
#pragma once

#include <optional>
#include <vector>

#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::filter {

struct JointLimit {
  int joint = -1;
  math::Vec3 bone_axis_local = math::Vec3::UnitY();  // a, unit, joint frame
  math::Quat rest_rotation = math::Quat::Identity();  // q_rest (parent_from_joint at rest)
  math::Vec3 cone_axis = math::Vec3::UnitY();         // unit, parent frame
  double cone_half_angle_rad = 3.14159265358979;
  double twist_min_rad = -3.14159265358979, twist_max_rad = 3.14159265358979;
};

struct JointLimits {
  std::vector<JointLimit> limits;
  double softness_rad = 0.05;  // width of the soft zone below each limit; default ≈ 2.9°
};

// Which presets humanoid_joint_limits builds.
enum class HumanoidLimitSet {
  // The knees and elbows (keyrig pose's default). Their hinge cones measure flexion from the
  // straight limb, so they do not depend on how the rest pose holds the limbs (their twist
  // ranges are measured from the rest pose, but the built-in maps turn shins and forearms by
  // swing alone, so those stay at rest).
  Hinges,
  All,  // every preset; the cones of the bones other than knees and elbows are centred on the rest pose
};

// Presets for the canonical bones found on `skel`, built from the rig's rest pose and its body
// axes (columns left, up, forward; world; keypoints::humanoid_body_axes). Knees bend towards the
// back from −5° (soft hyper-extension: never bent further backwards) to 145°, elbows towards
// the front from −4° to 150°; with `All`, hips, shoulders,
// spine, neck, head, hands, feet and toes get wide anatomical cones and twist ranges about their
// rest directions (see the table in joint_limits.cpp and docs/feet-and-depth.md). The hips (root)
// are not limited.
JointLimits humanoid_joint_limits(const skeleton::Skeleton& skel, const keypoints::HumanoidMatch& match,
                                  const math::Mat3& body_axes, HumanoidLimitSet set = HumanoidLimitSet::All);

// Applies the limits to `pose` in place (parents first, as listed). Does not allocate.
// Clamping a joint after its children were solved turns the children's world directions with
// it; the solver therefore applies limits joint by joint while solving (solve::SolvePlan::limits),
// and this whole-pose form is for poses that do not come from the solver.
void apply_joint_limits(const JointLimits& limits, skeleton::Pose& pose);

// One joint's limit applied to its local rotation (parent_from_joint) in place.
void apply_joint_limit(const JointLimit& limit, double softness_rad, math::Quat& local_rotation);

// The angle (radians) between the posed bone direction of `limit.joint` and its cone axis, and
// its twist, for tests and reports.
struct LimitAngles {
  double swing_from_axis_rad = 0.0;
  double twist_rad = 0.0;
};
LimitAngles limit_angles(const JointLimit& limit, const math::Quat& local_rotation);

}  // namespace keyrig::filter
