// keyrig/skin/lbs.hpp — linear blend skinning on the CPU.
//
// Frames: vertex positions/normals are in bind space (glTF: the mesh's own coordinates at bind
// time). skin matrix i = world_from_joint[i] * joint_from_bind[i], so a skinned vertex is in
// world space: v_world = Σ_k w_k · skin[joints_k] · v_bind. Metres. Joint indices refer to the
// Skeleton's joint order (readers remap glTF skin order to it).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::skin {

struct SkinnedMesh {
  std::string name;
  std::vector<math::Vec3f> positions;                   // bind space
  std::vector<math::Vec3f> normals;                     // bind space, may be empty
  std::vector<std::array<std::uint16_t, 4>> joints;     // Skeleton joint indices
  std::vector<std::array<float, 4>> weights;            // sum to 1 (readers renormalise)
  std::vector<std::uint32_t> indices;                   // triangles, may be empty
};

// out[i] = world_from_joint[i] * skel.joint_from_bind(i). Sizes: joint_count (asserted).
void skinning_matrices(const skeleton::Skeleton& skel, std::span<const math::Mat4> world_from_joint,
                       std::span<math::Mat4f> out_skin);

// Skins positions (and normals, when both `mesh.normals` and `out_normals` are non-empty;
// normals use the inverse-transpose-free blend and are renormalised, exact for rigid + uniform
// scale). Sizes: out_positions = mesh.positions.size(), out_normals = 0 or the same. No
// allocation.
void skin_mesh(const SkinnedMesh& mesh, std::span<const math::Mat4f> skin,
               std::span<math::Vec3f> out_positions, std::span<math::Vec3f> out_normals);

}  // namespace keyrig::skin
