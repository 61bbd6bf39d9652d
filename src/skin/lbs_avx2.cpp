// AVX2 + FMA blend loop of skin::skin_mesh (lbs_kernels.hpp; frames and units in lbs.hpp).
//
// Compiled for baseline x86-64 like the rest of the library: only the functions below carry
// __attribute__((target("avx2,fma"))), all have internal linkage except skin_avx2_fma, and none
// uses a template from outside this file (no Eigen, no std algorithms), so no AVX2 code can be
// picked by the linker for a caller on a CPU without it. lbs.cpp calls skin_avx2_fma only when
// __builtin_cpu_supports reports both AVX2 and FMA.
//
// Four vertices per step. Their 16 joint indices become matrix byte offsets in two 8-lane
// registers (zero weights masked to joint 0), taken out 64 bits at a time. Per vertex, columns
// 0|1 and 2|3 of the four skin matrices are blended in two 8-float registers (8 fused
// multiply-adds); position = c0·x + c1·y + c2·z + c3 and normal = c0·x + c1·y + c2·z in 4-float
// registers (3 fused multiply-adds each). The four normals are transposed, normalised together
// (rsqrt and one Newton step) and interleaved back; positions and normals leave as three 16-byte
// stores per array. The loop is short of shuffle slots more than of arithmetic: each shuffle
// taken out (the per-lane broadcasts of the normalisation, 32-bit index extracts) showed in the
// timings (docs/perf.md, 2026-12-20).

#include "lbs_kernels.hpp"

#if defined(__x86_64__)

#include <immintrin.h>


#define KEYRIG_AVX2 __attribute__((target("avx2,fma")))
#define KEYRIG_INLINE __attribute__((always_inline))

namespace keyrig::skin::detail {

namespace {

constexpr float kMinLength2 = 1.17549435e-38f;  // FLT_MIN: a shorter normal comes out as zero

struct Columns2 {
  __m256 c01, c23;
};

// Byte offsets into the skin matrices of 4 vertices' 16 influences (64 bytes per matrix; 32-bit
// lanes, vertices 0|1 and 2|3), a zero weight's joint masked to joint 0 (never read as an address:
// it is multiplied by 0): two 8-float compares, two 16→32-bit widenings.
struct Offsets4 {
  __m256i v01, v23;
};

KEYRIG_AVX2 KEYRIG_INLINE inline Offsets4 offsets4(const float* w, const std::uint16_t* j) {
  const __m256 zero = _mm256_setzero_ps();
  const __m256i nz01 = _mm256_castps_si256(_mm256_cmp_ps(_mm256_loadu_ps(w), zero, _CMP_NEQ_UQ));
  const __m256i nz23 = _mm256_castps_si256(_mm256_cmp_ps(_mm256_loadu_ps(w + 8), zero, _CMP_NEQ_UQ));
  const __m256i j01 = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(j)));
  const __m256i j23 = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(j + 8)));
  return {_mm256_slli_epi32(_mm256_and_si256(j01, nz01), 6), _mm256_slli_epi32(_mm256_and_si256(j23, nz23), 6)};
}

// One vertex's 4 weights `w` and matrix byte offsets `off` (a quarter of Offsets4), taken out as
// two 64-bit halves (two moves to general registers instead of four 32-bit extracts).
KEYRIG_AVX2 KEYRIG_INLINE inline Columns2 blend(const float* skin, const float* w, __m128i off) {
  const char* base = reinterpret_cast<const char*>(skin);
  const auto lo = static_cast<std::uint64_t>(_mm_cvtsi128_si64(off));
  const auto hi = static_cast<std::uint64_t>(_mm_extract_epi64(off, 1));
  const auto* m0 = reinterpret_cast<const float*>(base + (lo & 0xFFFFFFFFu));
  const auto* m1 = reinterpret_cast<const float*>(base + (lo >> 32));
  const auto* m2 = reinterpret_cast<const float*>(base + (hi & 0xFFFFFFFFu));
  const auto* m3 = reinterpret_cast<const float*>(base + (hi >> 32));
  const __m256 w0 = _mm256_broadcast_ss(w);
  const __m256 w1 = _mm256_broadcast_ss(w + 1);
  const __m256 w2 = _mm256_broadcast_ss(w + 2);
  const __m256 w3 = _mm256_broadcast_ss(w + 3);
  Columns2 c;
  c.c01 = _mm256_mul_ps(w0, _mm256_loadu_ps(m0));
  c.c23 = _mm256_mul_ps(w0, _mm256_loadu_ps(m0 + 8));
  c.c01 = _mm256_fmadd_ps(w1, _mm256_loadu_ps(m1), c.c01);
  c.c23 = _mm256_fmadd_ps(w1, _mm256_loadu_ps(m1 + 8), c.c23);
  c.c01 = _mm256_fmadd_ps(w2, _mm256_loadu_ps(m2), c.c01);
  c.c23 = _mm256_fmadd_ps(w2, _mm256_loadu_ps(m2 + 8), c.c23);
  c.c01 = _mm256_fmadd_ps(w3, _mm256_loadu_ps(m3), c.c01);
  c.c23 = _mm256_fmadd_ps(w3, _mm256_loadu_ps(m3 + 8), c.c23);
  return c;
}

// The four columns as 4-float registers (the low halves are free, the high ones one extract).
struct Columns {
  __m128 c0, c1, c2, c3;
};

KEYRIG_AVX2 KEYRIG_INLINE inline Columns split(const Columns2& c) {
  return {_mm256_castps256_ps128(c.c01), _mm256_extractf128_ps(c.c01, 1), _mm256_castps256_ps128(c.c23),
          _mm256_extractf128_ps(c.c23, 1)};
}

// c0·p0 + c1·p1 + c2·p2 + c3, fused, in 4-float registers: on CPUs that split 8-float operations
// in two (Zen 1) this is half the work of combining the 8-float halves.
KEYRIG_AVX2 KEYRIG_INLINE inline __m128 point(const Columns& c, const float* p) {
  __m128 s = _mm_fmadd_ps(c.c2, _mm_broadcast_ss(p + 2), c.c3);
  s = _mm_fmadd_ps(c.c1, _mm_broadcast_ss(p + 1), s);
  return _mm_fmadd_ps(c.c0, _mm_broadcast_ss(p), s);
}

// c0·n0 + c1·n1 + c2·n2.
KEYRIG_AVX2 KEYRIG_INLINE inline __m128 direction(const Columns& c, const float* n) {
  __m128 s = _mm_mul_ps(c.c2, _mm_broadcast_ss(n + 2));
  s = _mm_fmadd_ps(c.c1, _mm_broadcast_ss(n + 1), s);
  return _mm_fmadd_ps(c.c0, _mm_broadcast_ss(n), s);
}

// Four xyz results (lanes 0–2 of a..d) as 12 consecutive floats: three 16-byte stores.
KEYRIG_AVX2 KEYRIG_INLINE inline void store_xyz4(float* out, __m128 a, __m128 b, __m128 c, __m128 d) {
  const __m128 a2b0 = _mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 2, 2));          // a2 a2 b0 b0
  _mm_storeu_ps(out, _mm_shuffle_ps(a, a2b0, _MM_SHUFFLE(2, 0, 1, 0)));       // a0 a1 a2 b0
  _mm_storeu_ps(out + 4, _mm_shuffle_ps(b, c, _MM_SHUFFLE(1, 0, 2, 1)));      // b1 b2 c0 c1
  const __m128 c2d0 = _mm_shuffle_ps(c, d, _MM_SHUFFLE(0, 0, 2, 2));          // c2 c2 d0 d0
  _mm_storeu_ps(out + 8, _mm_shuffle_ps(c2d0, d, _MM_SHUFFLE(2, 1, 2, 0)));   // c2 d0 d1 d2
}

// Normalises the four normals a..d (xyz in lanes 0–2) and stores them as 12 floats: transposed
// to x, y, z of the four, scaled by 1/length there (one rsqrt and one Newton step for all four),
// and interleaved back with nine shuffles.
KEYRIG_AVX2 KEYRIG_INLINE inline void normalize_store4(float* out, __m128 a, __m128 b, __m128 c, __m128 d) {
  const __m128 ab_lo = _mm_unpacklo_ps(a, b);  // a0 b0 a1 b1
  const __m128 cd_lo = _mm_unpacklo_ps(c, d);  // c0 d0 c1 d1
  const __m128 ab_hi = _mm_unpackhi_ps(a, b);  // a2 b2 . .
  const __m128 cd_hi = _mm_unpackhi_ps(c, d);  // c2 d2 . .
  __m128 x = _mm_movelh_ps(ab_lo, cd_lo);
  __m128 y = _mm_movehl_ps(cd_lo, ab_lo);
  __m128 z = _mm_movelh_ps(ab_hi, cd_hi);
  const __m128 len2 = _mm_fmadd_ps(z, z, _mm_fmadd_ps(y, y, _mm_mul_ps(x, x)));
  // 1/sqrt: the 12-bit estimate and one Newton step (r·(1.5 − 0.5·len2·r²), ~1 ulp), instead of
  // sqrt and division, whose latency this loop waits on.
  const __m128 r = _mm_rsqrt_ps(len2);
  const __m128 half_len2_r = _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(0.5f), len2), r);
  const __m128 inv = _mm_mul_ps(r, _mm_fnmadd_ps(half_len2_r, r, _mm_set1_ps(1.5f)));
  // Below the smallest normal float (and for NaN) the estimate is not usable: zero, as in every
  // kernel. The mask goes on the products, since 0 · NaN is NaN.
  const __m128 keep = _mm_cmpge_ps(len2, _mm_set1_ps(kMinLength2));
  x = _mm_and_ps(_mm_mul_ps(x, inv), keep);
  y = _mm_and_ps(_mm_mul_ps(y, inv), keep);
  z = _mm_and_ps(_mm_mul_ps(z, inv), keep);
  // x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3
  const __m128 xy_lo = _mm_unpacklo_ps(x, y);                              // x0 y0 x1 y1
  const __m128 xy_hi = _mm_unpackhi_ps(x, y);                              // x2 y2 x3 y3
  const __m128 yz_lo = _mm_unpacklo_ps(y, z);                              // y0 z0 y1 z1
  const __m128 z0x1 = _mm_shuffle_ps(z, x, _MM_SHUFFLE(1, 1, 0, 0));       // z0 z0 x1 x1
  _mm_storeu_ps(out, _mm_shuffle_ps(xy_lo, z0x1, _MM_SHUFFLE(2, 0, 1, 0)));  // x0 y0 z0 x1
  _mm_storeu_ps(out + 4, _mm_shuffle_ps(yz_lo, xy_hi, _MM_SHUFFLE(1, 0, 3, 2)));  // y1 z1 x2 y2
  const __m128 z2x3 = _mm_shuffle_ps(z, xy_hi, _MM_SHUFFLE(2, 2, 2, 2));   // z2 z2 x3 x3
  const __m128 y3z3 = _mm_shuffle_ps(xy_hi, z, _MM_SHUFFLE(3, 3, 3, 3));   // y3 y3 z3 z3
  _mm_storeu_ps(out + 8, _mm_shuffle_ps(z2x3, y3z3, _MM_SHUFFLE(2, 0, 2, 0)));  // z2 x3 y3 z3
}

// Four consecutive vertices: positions p, normals n (12 floats each), joints j and weights w
// (16 each) into out_p (and out_n), 12 floats each. Written out, not looped, so that the eight
// results stay in registers.
template <bool kNormals>
KEYRIG_AVX2 KEYRIG_INLINE inline void skin4(const float* skin, const float* p, const float* n, const std::uint16_t* j,
                                            const float* w, float* out_p, float* out_n) {
  const Offsets4 off = offsets4(w, j);
  const Columns c0 = split(blend(skin, w, _mm256_castsi256_si128(off.v01)));
  const __m128 p0 = point(c0, p);
  [[maybe_unused]] __m128 n0 = kNormals ? direction(c0, n) : _mm_setzero_ps();
  const Columns c1 = split(blend(skin, w + 4, _mm256_extracti128_si256(off.v01, 1)));
  const __m128 p1 = point(c1, p + 3);
  [[maybe_unused]] __m128 n1 = kNormals ? direction(c1, n + 3) : _mm_setzero_ps();
  const Columns c2 = split(blend(skin, w + 8, _mm256_castsi256_si128(off.v23)));
  const __m128 p2 = point(c2, p + 6);
  [[maybe_unused]] __m128 n2 = kNormals ? direction(c2, n + 6) : _mm_setzero_ps();
  const Columns c3 = split(blend(skin, w + 12, _mm256_extracti128_si256(off.v23, 1)));
  const __m128 p3 = point(c3, p + 9);
  [[maybe_unused]] __m128 n3 = kNormals ? direction(c3, n + 9) : _mm_setzero_ps();
  store_xyz4(out_p, p0, p1, p2, p3);
  if constexpr (kNormals) normalize_store4(out_n, n0, n1, n2, n3);
}

template <bool kNormals>
KEYRIG_AVX2 void run(const SkinJob& job) {
  // Locals, so that the stores through float pointers do not make the compiler reload them.
  const float* const skin = job.skin;
  const float* const positions = job.positions;
  const float* const normals = job.normals;
  const std::uint16_t* const joints = job.joints;
  const float* const weights = job.weights;
  float* const out_positions = job.out_positions;
  float* const out_normals = job.out_normals;
  const std::size_t count = job.count;
  std::size_t v = 0;
  for (; v + 4 <= count; v += 4) {
    skin4<kNormals>(skin, positions + 3 * v, kNormals ? normals + 3 * v : nullptr, joints + 4 * v, weights + 4 * v,
                    out_positions + 3 * v, kNormals ? out_normals + 3 * v : nullptr);
  }
  if (v == count) return;
  // 1–3 left: copied into a step of 4 with the last vertex repeated; only the real ones go out.
  const std::size_t rest = count - v;
  float p[12], n[12], w[16], out_p[12], out_n[12];
  std::uint16_t j[16];
  for (std::size_t k = 0; k < 4; ++k) {
    const std::size_t src = k < rest ? v + k : count - 1;
    __builtin_memcpy(p + 3 * k, positions + 3 * src, 3 * sizeof(float));
    if constexpr (kNormals) __builtin_memcpy(n + 3 * k, normals + 3 * src, 3 * sizeof(float));
    __builtin_memcpy(w + 4 * k, weights + 4 * src, 4 * sizeof(float));
    __builtin_memcpy(j + 4 * k, joints + 4 * src, 4 * sizeof(std::uint16_t));
  }
  skin4<kNormals>(skin, p, n, j, w, out_p, out_n);
  __builtin_memcpy(out_positions + 3 * v, out_p, 3 * rest * sizeof(float));
  if constexpr (kNormals) __builtin_memcpy(out_normals + 3 * v, out_n, 3 * rest * sizeof(float));
}

}  // namespace

KEYRIG_AVX2 void skin_avx2_fma(const SkinJob& job) {
  if (job.normals) run<true>(job);
  else run<false>(job);
}

}  // namespace keyrig::skin::detail

#undef KEYRIG_AVX2
#undef KEYRIG_INLINE

#endif  // __x86_64__
