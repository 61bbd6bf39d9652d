// keyrig/skeleton/skeleton.hpp — joint hierarchy with rest pose and bind matrices.
//
// Two kinds of data (ozz-animation's split): SkeletonDesc is editable and easy to build in
// tests; Skeleton is the validated, immutable result of build_skeleton(): joints sorted so that
// parents come before children (parents[i] < i), roots have parent -1.
//
// Frames and units: all transforms in metres, in the internal frame (math/conventions.hpp).
//  * rest_local[i]            parent_from_joint at rest (for a root: root_parent_from_joint).
//  * world_from_root_parent[i] for roots only: the product of the scene nodes above the root
//                             (identity for non-roots). Lets a rig sit under e.g. a Z_UP node.
//  * joint_from_bind[i]       the inverse bind matrix (glTF inverseBindMatrices).
//  * tail_local[i]            the end of the bone that starts at joint i, in joint i's frame:
//                             the mean of its children's origins (a child at joint i's own
//                             origin lends its tail instead), or for a leaf bone an estimate
//                             (readers may pass the skin-weight centroid; the default continues
//                             the nearest ancestor bone of non-zero length for half its length).
//                             Never of zero length: lengths below 1e-5 of the rest pose's extent
//                             count as zero.
//  * Joint scale must be uniform and positive; build_skeleton rejects anything else.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::skeleton {

struct JointDesc {
  std::string name;
  int parent = -1;  // index into SkeletonDesc::joints, or -1 for a root
  math::Transform rest_local;
  // Defaults to the inverse of the rest world transform when absent.
  std::optional<math::Mat4> joint_from_bind;
  // Only used for roots: the transform of the scene nodes above this joint.
  math::Mat4 world_from_root_parent = math::Mat4::Identity();
  // Bone end in this joint's frame. Absent or of zero length: computed by build_skeleton
  // (children's mean; for a leaf, the nearest ancestor bone's direction continued for half its
  // length).
  std::optional<math::Vec3> tail_local;
  // Index of the source object (e.g. glTF node index) this joint came from; -1 if none.
  int source_index = -1;
};

struct SkeletonDesc {
  std::vector<JointDesc> joints;
  std::string where;  // used to locate errors, e.g. "fox.glb: /skins/0"
};

class Skeleton {
 public:
  int joint_count() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const { return names_; }
  const std::string& name(int joint) const { return names_[static_cast<size_t>(joint)]; }
  int parent(int joint) const { return parents_[static_cast<size_t>(joint)]; }
  const std::vector<int>& parents() const { return parents_; }
  const std::vector<int>& children(int joint) const { return children_[static_cast<size_t>(joint)]; }
  const math::Transform& rest_local(int joint) const { return rest_local_[static_cast<size_t>(joint)]; }
  const std::vector<math::Transform>& rest_locals() const { return rest_local_; }
  const math::Mat4& joint_from_bind(int joint) const { return joint_from_bind_[static_cast<size_t>(joint)]; }
  const math::Mat4& world_from_root_parent(int joint) const {
    return world_from_root_parent_[static_cast<size_t>(joint)];
  }
  const math::Vec3& tail_local(int joint) const { return tail_local_[static_cast<size_t>(joint)]; }
  // Rest world transforms (world_from_joint at rest), computed once.
  const std::vector<math::Mat4>& rest_world() const { return rest_world_; }
  int source_index(int joint) const { return source_index_[static_cast<size_t>(joint)]; }
  // Index of the joint named `name`, or -1.
  int find(std::string_view name) const;

 private:
  friend Result<Skeleton> build_skeleton(const SkeletonDesc& desc);
  std::vector<std::string> names_;
  std::vector<int> parents_;
  std::vector<std::vector<int>> children_;
  std::vector<math::Transform> rest_local_;
  std::vector<math::Mat4> joint_from_bind_;
  std::vector<math::Mat4> world_from_root_parent_;
  std::vector<math::Vec3> tail_local_;
  std::vector<math::Mat4> rest_world_;
  std::vector<int> source_index_;
};

// Validates and builds. Reorders joints parents-first when needed (stable otherwise); the
// order is reported by Skeleton::source_index. Errors (ErrorCode::Format/Unsupported, where =
// desc.where + "/joints/i"): empty skeleton, parent out of range, cycles, duplicate names,
// non-finite numbers, non-uniform or non-positive scale. Allocates; safe on untrusted input.
Result<Skeleton> build_skeleton(const SkeletonDesc& desc);

}  // namespace keyrig::skeleton
