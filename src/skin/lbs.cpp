#include "keyrig/skin/lbs.hpp"

#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "lbs_kernels.hpp"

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

namespace {

// The reference loop (SkinKernel::Portable).
void skin_portable(const SkinnedMesh& mesh, std::span<const math::Mat4f> skin,
                   std::span<math::Vec3f> out_positions, std::span<math::Vec3f> out_normals,
                   bool do_normals) {
  const size_t n = mesh.positions.size();
  // Branch-free over the 4 influences: a zero weight takes joint 0's matrix times 0, which adds
  // exactly nothing, so the sums are those of skipping it. Blending whole 4-float columns lets
  // the compiler use one SIMD register per column.
  using Vec4f = Eigen::Vector4f;
  for (size_t v = 0; v < n; ++v) {
    const std::array<float, 4>& w = mesh.weights[v];
    const std::array<std::uint16_t, 4>& jv = mesh.joints[v];
    Vec4f c0 = Vec4f::Zero(), c1 = Vec4f::Zero(), c2 = Vec4f::Zero(), c3 = Vec4f::Zero();
    for (size_t k = 0; k < 4; ++k) {
      const size_t j = w[k] == 0.0f ? 0 : jv[k];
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
      // One division instead of three; a squared length below FLT_MIN (zero, tiny) or NaN gives a
      // zero normal, in every kernel.
      out_normals[v] = len2 >= std::numeric_limits<float>::min() ? math::Vec3f(sn.head<3>() * (1.0f / std::sqrt(len2))) : math::Vec3f::Zero();
    }
  }
}

}  // namespace

bool skin_kernel_supported(SkinKernel kernel) {
  switch (kernel) {
    case SkinKernel::Auto:
    case SkinKernel::Portable: return true;
#if defined(__x86_64__)
    case SkinKernel::Sse2: return true;
    case SkinKernel::Avx2Fma: return detail::cpu_has_avx2_fma();
#else
    case SkinKernel::Sse2:
    case SkinKernel::Avx2Fma: return false;
#endif
  }
  return false;
}

SkinKernel skin_kernel_auto() {
#if defined(__x86_64__)
  return detail::cpu_has_avx2_fma() ? SkinKernel::Avx2Fma : SkinKernel::Sse2;
#else
  return SkinKernel::Portable;
#endif
}

const char* skin_kernel_name(SkinKernel kernel) {
  switch (kernel) {
    case SkinKernel::Auto: return "auto";
    case SkinKernel::Portable: return "portable";
    case SkinKernel::Sse2: return "sse2";
    case SkinKernel::Avx2Fma: return "avx2+fma";
  }
  return "?";
}

void skin_mesh(const SkinnedMesh& mesh, std::span<const math::Mat4f> skin,
               std::span<math::Vec3f> out_positions, std::span<math::Vec3f> out_normals,
               SkinKernel kernel) {
  const size_t n = mesh.positions.size();
  assert(out_positions.size() == n);
  assert(mesh.joints.size() == n && mesh.weights.size() == n);
  const bool do_normals = !out_normals.empty() && !mesh.normals.empty();
  assert(!do_normals || (out_normals.size() == n && mesh.normals.size() == n));
  assert(!skin.empty());
  assert(skin_kernel_supported(kernel));
#ifndef NDEBUG
  for (size_t v = 0; v < n; ++v)
    for (size_t k = 0; k < 4; ++k) assert(mesh.weights[v][k] == 0.0f || mesh.joints[v][k] < skin.size());
#endif
  if (n == 0) return;
  if (kernel == SkinKernel::Auto || !skin_kernel_supported(kernel)) kernel = skin_kernel_auto();
  if (kernel == SkinKernel::Portable) {
    skin_portable(mesh, skin, out_positions, out_normals, do_normals);
    return;
  }
#if defined(__x86_64__)
  // The kernels read the Eigen arrays as plain floats.
  static_assert(sizeof(math::Vec3f) == 3 * sizeof(float));
  static_assert(sizeof(math::Mat4f) == 16 * sizeof(float) && alignof(math::Mat4f) >= 16);
  static_assert(sizeof(std::array<std::uint16_t, 4>) == 8 && sizeof(std::array<float, 4>) == 16);
  detail::SkinJob job;
  job.positions = mesh.positions.front().data();
  job.normals = do_normals ? mesh.normals.front().data() : nullptr;
  job.joints = mesh.joints.front().data();
  job.weights = mesh.weights.front().data();
  job.skin = skin.front().data();
  // The kernels load each matrix as two 32-byte halves; from a palette that is only 16-byte
  // aligned (what std::vector<Mat4f> gets) every other half straddles two cache lines, which cost
  // the AVX2 loop ~6% in cache. Palettes up to kAlignedPaletteJoints joints (16 KiB) are therefore
  // copied to an aligned buffer on the stack first (no heap: skin_mesh allocates nothing) when the
  // mesh has at least as many vertices as joints: the copy is 64 bytes per joint, against 48 bytes
  // read per vertex.
  constexpr size_t kAlignedPaletteJoints = 256;
  alignas(64) float aligned_palette[kAlignedPaletteJoints * 16];
  if (reinterpret_cast<std::uintptr_t>(job.skin) % 64 != 0 && skin.size() <= kAlignedPaletteJoints && n >= skin.size()) {
    std::memcpy(aligned_palette, job.skin, skin.size() * sizeof(math::Mat4f));
    job.skin = aligned_palette;
  }
  job.out_positions = out_positions.front().data();
  job.out_normals = do_normals ? out_normals.front().data() : nullptr;
  job.count = n;
  if (kernel == SkinKernel::Avx2Fma) detail::skin_avx2_fma(job);
  else detail::skin_sse2(job);
#endif
}

#if defined(__x86_64__)
bool detail::cpu_has_avx2_fma() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return has;
}
#endif

}  // namespace keyrig::skin
