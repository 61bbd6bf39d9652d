#include "keyrig/skeleton/skeleton.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace keyrig::skeleton {

namespace {

bool finite(const math::Transform& t) {
  return t.translation.allFinite() && t.rotation.coeffs().allFinite() && t.scale.allFinite();
}

}  // namespace

int Skeleton::find(std::string_view name) const {
  for (size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return static_cast<int>(i);
  return -1;
}

Result<Skeleton> build_skeleton(const SkeletonDesc& desc) {
  const auto n = desc.joints.size();
  auto at = [&](size_t i) { return desc.where + "/joints/" + std::to_string(i); };
  if (n == 0) return make_error(ErrorCode::Format, "skeleton has no joints", desc.where);

  std::unordered_map<std::string, size_t> by_name;
  for (size_t i = 0; i < n; ++i) {
    const JointDesc& j = desc.joints[i];
    if (j.parent < -1 || j.parent >= static_cast<int>(n) || j.parent == static_cast<int>(i))
      return make_error(ErrorCode::Format,
                        "parent index " + std::to_string(j.parent) + " out of range [-1, " +
                            std::to_string(n) + ")",
                        at(i));
    if (!finite(j.rest_local) || (j.joint_from_bind && !j.joint_from_bind->allFinite()) ||
        !j.world_from_root_parent.allFinite() || (j.tail_local && !j.tail_local->allFinite()))
      return make_error(ErrorCode::Format, "joint '" + j.name + "' has a non-finite transform",
                        at(i));
    const math::Vec3& s = j.rest_local.scale;
    if (!(s.x() > 0.0) || std::abs(s.x() - s.y()) > 1e-4 * s.x() ||
        std::abs(s.x() - s.z()) > 1e-4 * s.x())
      return make_error(ErrorCode::Unsupported,
                        "joint '" + j.name + "' has non-uniform or non-positive scale (" +
                            std::to_string(s.x()) + ", " + std::to_string(s.y()) + ", " +
                            std::to_string(s.z()) + "); keyrig needs uniform joint scale",
                        at(i));
    if (std::abs(j.rest_local.rotation.norm() - 1.0) > 1e-3)
      return make_error(ErrorCode::Format,
                        "joint '" + j.name + "' rotation is not a unit quaternion (norm " +
                            std::to_string(j.rest_local.rotation.norm()) + ")",
                        at(i));
    if (!by_name.emplace(j.name, i).second)
      return make_error(ErrorCode::Format, "duplicate joint name '" + j.name + "'", at(i));
  }

  // Topological order: depth-first from each root keeps chains together and is stable.
  std::vector<std::vector<size_t>> kids(n);
  std::vector<size_t> order;
  order.reserve(n);
  for (size_t i = 0; i < n; ++i)
    if (desc.joints[i].parent >= 0) kids[static_cast<size_t>(desc.joints[i].parent)].push_back(i);
  std::vector<size_t> stack;
  for (size_t r = 0; r < n; ++r) {
    if (desc.joints[r].parent >= 0) continue;
    stack.push_back(r);
    while (!stack.empty()) {
      const size_t j = stack.back();
      stack.pop_back();
      order.push_back(j);
      for (auto it = kids[j].rbegin(); it != kids[j].rend(); ++it) stack.push_back(*it);
    }
  }
  if (order.size() != n) {
    for (size_t i = 0; i < n; ++i) {
      bool seen = false;
      for (size_t o : order) seen = seen || o == i;
      if (!seen)
        return make_error(ErrorCode::Format,
                          "joint '" + desc.joints[i].name + "' is part of a parent cycle", at(i));
    }
  }
  // If the input was already parents-first, keep its order exactly.
  bool already_sorted = true;
  for (size_t i = 0; i < n; ++i)
    already_sorted = already_sorted && desc.joints[i].parent < static_cast<int>(i);
  if (already_sorted)
    for (size_t i = 0; i < n; ++i) order[i] = i;

  std::vector<int> new_index(n);
  for (size_t k = 0; k < n; ++k) new_index[order[k]] = static_cast<int>(k);

  Skeleton s;
  s.names_.resize(n);
  s.parents_.resize(n);
  s.children_.resize(n);
  s.rest_local_.resize(n);
  s.joint_from_bind_.resize(n);
  s.world_from_root_parent_.resize(n);
  s.tail_local_.resize(n);
  s.rest_world_.resize(n);
  s.source_index_.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const JointDesc& j = desc.joints[order[k]];
    s.names_[k] = j.name;
    s.parents_[k] = j.parent < 0 ? -1 : new_index[static_cast<size_t>(j.parent)];
    s.rest_local_[k] = j.rest_local;
    s.rest_local_[k].rotation.normalize();
    s.world_from_root_parent_[k] = j.parent < 0 ? j.world_from_root_parent : math::Mat4::Identity();
    s.source_index_[k] = j.source_index;
    if (s.parents_[k] >= 0) s.children_[static_cast<size_t>(s.parents_[k])].push_back(static_cast<int>(k));
  }
  for (size_t k = 0; k < n; ++k) {
    const int p = s.parents_[k];
    const math::Mat4 above = p < 0 ? s.world_from_root_parent_[k] : s.rest_world_[static_cast<size_t>(p)];
    s.rest_world_[k] = above * s.rest_local_[k].to_matrix();
  }
  // Lengths below `eps` count as zero: a child at its parent's origin (CMU's LeftFingerBase and
  // LThumb at the hand's origin) or an End Site of OFFSET 0 0 0 (CMU's head, Bandai's hands)
  // gives no bone direction.
  double extent = 0.0;
  for (size_t k = 0; k < n; ++k)
    extent = std::max(extent, (math::translation_of(s.rest_world_[k]) - math::translation_of(s.rest_world_[0])).norm());
  const double eps = std::max(1e-9, 1e-5 * extent);
  for (size_t k = 0; k < n; ++k) {
    const JointDesc& j = desc.joints[order[k]];
    s.joint_from_bind_[k] = j.joint_from_bind ? *j.joint_from_bind : math::Mat4(s.rest_world_[k].inverse());
  }
  // Children before parents: a child at this joint's origin lends its own tail.
  for (size_t k = n; k-- > 0;) {
    const JointDesc& j = desc.joints[order[k]];
    if (j.tail_local && j.tail_local->norm() >= eps) {
      s.tail_local_[k] = *j.tail_local;
      continue;
    }
    const auto& ch = s.children_[k];
    math::Vec3 sum = math::Vec3::Zero();
    for (int c : ch) {
      const auto uc = static_cast<size_t>(c);
      const math::Vec3& origin = s.rest_local_[uc].translation;
      sum += origin.norm() >= eps ? origin : math::transform_point(s.rest_local_[uc].to_matrix(), s.tail_local_[uc]);
    }
    if (!ch.empty() && sum.norm() >= eps * static_cast<double>(ch.size())) {
      s.tail_local_[k] = sum / static_cast<double>(ch.size());
      continue;
    }
    // Leaf (or children that give no direction): continue the nearest ancestor bone of non-zero
    // length for half its length, in this joint's frame.
    const math::Mat4& world_from_joint = s.rest_world_[k];
    math::Vec3 dir_world = math::Vec3::Zero();
    for (int q = static_cast<int>(k), p = s.parents_[k]; p >= 0 && dir_world.norm() < eps; q = p, p = s.parents_[static_cast<size_t>(p)])
      dir_world = math::translation_of(s.rest_world_[static_cast<size_t>(q)]) -
                  math::translation_of(s.rest_world_[static_cast<size_t>(p)]);
    if (dir_world.norm() < eps) dir_world = math::transform_vector(world_from_joint, math::Vec3(0, 0.1, 0));
    const math::Vec3 tail_world = math::translation_of(world_from_joint) + 0.5 * dir_world;
    s.tail_local_[k] = math::transform_point(math::Mat4(world_from_joint.inverse()), tail_world);
  }
  return s;
}

}  // namespace keyrig::skeleton
