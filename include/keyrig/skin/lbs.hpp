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
#include <string>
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

// The blend loop skin_mesh runs. All give the same result up to float rounding (a few ulp: the
// AVX2 kernel fuses multiply-adds and normalises with rsqrt and a Newton step). Auto is the
// fastest one this CPU supports.
enum class SkinKernel {
  Auto,
  Portable,  // plain C++ (Eigen), any CPU: the reference the others are tested against
  Sse2,      // x86-64 baseline: 4 vertices per step, one SSE register per matrix column
  Avx2Fma,   // x86-64 with AVX2 + FMA (chosen at run time): two columns per register
};

// Whether `kernel` can run on this CPU (Auto and Portable always can).
bool skin_kernel_supported(SkinKernel kernel);
// What Auto runs on this CPU.
SkinKernel skin_kernel_auto();
// "auto", "portable", "sse2", "avx2+fma".
const char* skin_kernel_name(SkinKernel kernel);

// Skins positions (and normals, when both `mesh.normals` and `out_normals` are non-empty;
// normals use the inverse-transpose-free blend and are renormalised, exact for rigid + uniform
// scale; a normal whose blended squared length is below FLT_MIN, i.e. zero or shorter than
// 1e-19, or NaN, comes out as zero). Influences with weight 0 are skipped whatever their joint
// index. Sizes: out_positions = mesh.positions.size(), out_normals = 0 or the same. No
// allocation. `kernel` must be supported (asserted; an unsupported one runs Auto in release
// builds).
void skin_mesh(const SkinnedMesh& mesh, std::span<const math::Mat4f> skin,
               std::span<math::Vec3f> out_positions, std::span<math::Vec3f> out_normals,
               SkinKernel kernel = SkinKernel::Auto);

}  // namespace keyrig::skin
