#include "keyrig/skin/lowest_vertex.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

namespace keyrig::skin {

std::optional<double> lowest_vertex_height(const skeleton::Skeleton& skel, std::span<const SkinnedMesh> meshes,
                                           std::span<const math::Mat4> world_from_joint,
                                           const std::vector<bool>& joint_mask) {
  assert(static_cast<int>(world_from_joint.size()) == skel.joint_count());
  assert(joint_mask.empty() || static_cast<int>(joint_mask.size()) == skel.joint_count());
  std::vector<math::Mat4f> skin(world_from_joint.size());
  skinning_matrices(skel, world_from_joint, skin);
  std::optional<double> lowest;
  std::vector<math::Vec3f> positions;
  for (const SkinnedMesh& mesh : meshes) {
    positions.resize(mesh.positions.size());
    skin_mesh(mesh, skin, positions, {});
    for (size_t v = 0; v < positions.size(); ++v) {
      if (!joint_mask.empty()) {
        const auto& w = mesh.weights[v];
        const auto top = static_cast<size_t>(std::max_element(w.begin(), w.end()) - w.begin());
        const std::uint16_t j = mesh.joints[v][top];
        if (j >= joint_mask.size() || !joint_mask[j]) continue;
      }
      const float y = positions[v].y();
      if (std::isfinite(y) && (!lowest || y < *lowest)) lowest = y;
    }
  }
  return lowest;
}

}  // namespace keyrig::skin
