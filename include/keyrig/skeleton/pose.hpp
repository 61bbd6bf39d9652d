// keyrig/skeleton/pose.hpp — a pose: one local transform (parent_from_joint) per joint.
// Metres, internal frame. Indices follow the Skeleton's joint order.
#pragma once

#include <vector>

#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::skeleton {

struct Pose {
  std::vector<math::Transform> local;  // parent_from_joint, size = joint_count
};

// The rest pose of `skel` (copies rest_local).
Pose rest_pose(const Skeleton& skel);

}  // namespace keyrig::skeleton
