// Private to src/skin: the SIMD blend loops behind skin::skin_mesh (lbs.hpp), on raw float
// arrays so that no Eigen template is instantiated inside target-specific code.
//
// Frames and units as in lbs.hpp: positions/normals in bind space, skin matrices world_from_bind
// (metres), results in world space. Matrices are column-major 4×4, 16 floats each.
#pragma once

#include <cstddef>
#include <cstdint>

namespace keyrig::skin::detail {

struct SkinJob {
  const float* positions = nullptr;     // 3 per vertex
  const float* normals = nullptr;       // 3 per vertex, or nullptr: positions only
  const std::uint16_t* joints = nullptr;  // 4 per vertex
  const float* weights = nullptr;       // 4 per vertex; a 0 weight's joint is never read
  const float* skin = nullptr;          // 16 per joint, 16-byte aligned (alignof(Mat4f)); 64 is faster
  float* out_positions = nullptr;       // 3 per vertex
  float* out_normals = nullptr;         // 3 per vertex; non-null iff normals is
  std::size_t count = 0;                // vertices
};

#if defined(__x86_64__)
// SSE2 (x86-64 baseline). The portable loop's operations in the same order.
void skin_sse2(const SkinJob& job);
// AVX2 + FMA, compiled with a target attribute: call only when the CPU has both.
void skin_avx2_fma(const SkinJob& job);
// __builtin_cpu_supports("avx2") && ("fma"), cached.
bool cpu_has_avx2_fma();
#endif

}  // namespace keyrig::skin::detail
