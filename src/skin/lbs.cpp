#include "keyrig/skin/lbs.hpp"

#include <cassert>

namespace keyrig::skin {

void skinning_matrices(const skeleton::Skeleton& skel, std::span<const math::Mat4> world_from_joint,
                       std::span<math::Mat4f> out_skin) {
  assert(static_cast<int>(world_from_joint.size()) == skel.joint_count());
  assert(out_skin.size() == world_from_joint.size());
  for (int i = 0; i < skel.joint_count(); ++i) {
    const auto ui = static_cast<size_t>(i);
    out_skin[ui] = (world_from_joint[ui] * skel.joint_from_bind(i)).cast<float>();
  }
}

void skin_mesh(const SkinnedMesh& mesh, std::span<const math::Mat4f> skin,
               std::span<math::Vec3f> out_positions, std::span<math::Vec3f> out_normals) {
  const size_t n = mesh.positions.size();
  assert(out_positions.size() == n);
  assert(mesh.joints.size() == n && mesh.weights.size() == n);
  const bool do_normals = !out_normals.empty() && !mesh.normals.empty();
  assert(!do_normals || (out_normals.size() == n && mesh.normals.size() == n));
  for (size_t v = 0; v < n; ++v) {
    Eigen::Matrix<float, 3, 4> m = Eigen::Matrix<float, 3, 4>::Zero();
    for (int k = 0; k < 4; ++k) {
      const float w = mesh.weights[v][static_cast<size_t>(k)];
      if (w == 0.0f) continue;
      const auto j = mesh.joints[v][static_cast<size_t>(k)];
      assert(j < skin.size());
      m += w * skin[j].topRows<3>();
    }
    out_positions[v] = m.leftCols<3>() * mesh.positions[v] + m.col(3);
    if (do_normals) out_normals[v] = (m.leftCols<3>() * mesh.normals[v]).normalized();
  }
}

}  // namespace keyrig::skin
