#include "keyrig/skeleton/fk.hpp"

#include <cassert>

namespace keyrig::skeleton {

void compute_world(const Skeleton& skel, std::span<const math::Transform> local,
                   std::span<math::Mat4> out_world_from_joint) {
  const int n = skel.joint_count();
  assert(static_cast<int>(local.size()) == n && static_cast<int>(out_world_from_joint.size()) == n);
  for (int i = 0; i < n; ++i) {
    const int p = skel.parent(i);
    const auto ui = static_cast<size_t>(i);
    const math::Mat4& world_from_parent =
        p < 0 ? skel.world_from_root_parent(i) : out_world_from_joint[static_cast<size_t>(p)];
    out_world_from_joint[ui] = world_from_parent * local[ui].to_matrix();
  }
}

std::vector<math::Mat4> compute_world(const Skeleton& skel, const Pose& pose) {
  std::vector<math::Mat4> out(static_cast<size_t>(skel.joint_count()));
  compute_world(skel, pose.local, out);
  return out;
}

std::vector<math::Vec3> joint_positions(const Skeleton& skel, const Pose& pose) {
  const auto world = compute_world(skel, pose);
  std::vector<math::Vec3> out;
  out.reserve(world.size());
  for (const auto& m : world) out.push_back(math::translation_of(m));
  return out;
}

}  // namespace keyrig::skeleton
