#include "keyrig/skeleton/pose.hpp"

#include <string>

namespace keyrig::skeleton {

Pose rest_pose(const Skeleton& skel) { return Pose{skel.rest_locals()}; }

Result<Skeleton> with_rest_pose(const Skeleton& skel, const Pose& pose) {
  if (pose.local.size() != static_cast<size_t>(skel.joint_count()))
    return make_error(ErrorCode::InvalidArgument, "with_rest_pose: the pose has " + std::to_string(pose.local.size()) +
                                                      " transforms for " + std::to_string(skel.joint_count()) +
                                                      " joints");
  SkeletonDesc desc;
  desc.where = "rest pose";
  desc.joints.reserve(pose.local.size());
  for (int j = 0; j < skel.joint_count(); ++j) {
    JointDesc d;
    d.name = skel.name(j);
    d.parent = skel.parent(j);
    d.rest_local = pose.local[static_cast<size_t>(j)];
    d.world_from_root_parent = skel.world_from_root_parent(j);
    d.tail_local = skel.tail_local(j);
    d.source_index = skel.source_index(j);
    desc.joints.push_back(std::move(d));
  }
  return build_skeleton(desc);
}

}  // namespace keyrig::skeleton
