#include "keyrig/skin/lowest_vertex.hpp"

#include <cassert>
#include <cmath>
#include <vector>

namespace keyrig::skin {

std::optional<double> lowest_vertex_height(const skeleton::Skeleton& skel, std::span<const SkinnedMesh> meshes,
                                           std::span<const math::Mat4> world_from_joint) {
  assert(static_cast<int>(world_from_joint.size()) == skel.joint_count());
  std::vector<math::Mat4f> skin(world_from_joint.size());
  skinning_matrices(skel, world_from_joint, skin);
  std::optional<double> lowest;
  std::vector<math::Vec3f> positions;
  for (const SkinnedMesh& mesh : meshes) {
    positions.resize(mesh.positions.size());
    skin_mesh(mesh, skin, positions, {});
    for (const math::Vec3f& p : positions)
      if (std::isfinite(p.y()) && (!lowest || p.y() < *lowest)) lowest = p.y();
  }
  return lowest;
}

}  // namespace keyrig::skin
