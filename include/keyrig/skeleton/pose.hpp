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

// `skel` with `pose` as its rest pose: the same joints, names, order, source indices, scene
// transforms above the roots and bone tails (each in its joint's frame, so they move with their
// bones); inverse binds are those of the new rest pose (nothing is bound to a skeleton that gets
// a new rest pose: BVH). Errors: InvalidArgument when `pose` has not skel.joint_count()
// transforms; those of build_skeleton (a pose with non-uniform scale, NaN).
Result<Skeleton> with_rest_pose(const Skeleton& skel, const Pose& pose);

}  // namespace keyrig::skeleton
