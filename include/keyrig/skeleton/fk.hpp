// keyrig/skeleton/fk.hpp — forward kinematics.
// world_from_joint[i] = world_from_joint[parent(i)] * parent_from_joint[i], or for a root
// world_from_root_parent(i) * parent_from_joint[i]. Metres, internal frame.
#pragma once

#include <span>
#include <vector>

#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::skeleton {

// Writes world_from_joint for every joint. Preconditions (asserted): pose.local.size() and
// out_world_from_joint.size() equal skel.joint_count(). Does not allocate.
void compute_world(const Skeleton& skel, std::span<const math::Transform> local,
                   std::span<math::Mat4> out_world_from_joint);

// Convenience that allocates the result.
std::vector<math::Mat4> compute_world(const Skeleton& skel, const Pose& pose);

// World-space joint origins (metres) of a pose.
std::vector<math::Vec3> joint_positions(const Skeleton& skel, const Pose& pose);

}  // namespace keyrig::skeleton
