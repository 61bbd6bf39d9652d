#include "keyrig/skin/lbs.hpp"

#include <cassert>
#include <cmath>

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
  assert(!skin.empty());
  // Branch-free over the 4 influences: a zero weight takes joint 0's matrix times 0, which adds
  // exactly nothing, so the sums are those of skipping it. Blending whole 4-float columns lets
  // the compiler use one SIMD register per column (bench/bench_skin.cpp measures this loop).
  using Vec4f = Eigen::Vector4f;
  for (size_t v = 0; v < n; ++v) {
    const std::array<float, 4>& w = mesh.weights[v];
    const std::array<std::uint16_t, 4>& jv = mesh.joints[v];
    Vec4f c0 = Vec4f::Zero(), c1 = Vec4f::Zero(), c2 = Vec4f::Zero(), c3 = Vec4f::Zero();
    for (size_t k = 0; k < 4; ++k) {
      const size_t j = w[k] == 0.0f ? 0 : jv[k];
      assert(w[k] == 0.0f || j < skin.size());
      const math::Mat4f& m = skin[j];
      c0 += w[k] * m.col(0);
      c1 += w[k] * m.col(1);
      c2 += w[k] * m.col(2);
      c3 += w[k] * m.col(3);
    }
    const math::Vec3f& p = mesh.positions[v];
    const Vec4f sp = c0 * p.x() + c1 * p.y() + c2 * p.z() + c3;
    out_positions[v] = sp.head<3>();
    if (do_normals) {
      const math::Vec3f& nb = mesh.normals[v];
      const Vec4f sn = c0 * nb.x() + c1 * nb.y() + c2 * nb.z();
      const float len2 = sn.head<3>().squaredNorm();
      // One division instead of three; a zero normal stays zero (as Eigen's normalized()).
      out_normals[v] = len2 > 0.0f ? math::Vec3f(sn.head<3>() * (1.0f / std::sqrt(len2))) : math::Vec3f::Zero();
    }
  }
}

}  // namespace keyrig::skin
