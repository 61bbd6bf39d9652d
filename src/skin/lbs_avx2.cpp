// AVX2 + FMA blend loop of skin::skin_mesh (lbs_kernels.hpp; frames and units in lbs.hpp).
//
// Compiled for baseline x86-64 like the rest of the library: only the functions below carry
// __attribute__((target("avx2,fma"))), all have internal linkage except skin_avx2_fma, and none
// uses a template from outside this file (no Eigen, no std algorithms), so no AVX2 code can be
// picked by the linker for a caller on a CPU without it. lbs.cpp calls skin_avx2_fma only when
// __builtin_cpu_supports reports both AVX2 and FMA.
//
// One vertex: columns 0|1 and 2|3 of the four skin matrices are blended in two 8-float registers
// (8 fused multiply-adds); position = c0·x + c1·y + c2·z + c3 and normal = c0·x + c1·y + c2·z in
// 4-float registers (3 fused multiply-adds each). Four vertices per step; the four normals are normalised
// together with rsqrt and one Newton step, and stored as in the SSE2 loop (three 16-byte stores
// per array).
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

template <int K>
KEYRIG_AVX2 KEYRIG_INLINE inline __m128 splat(__m128 v) {
  return _mm_shuffle_ps(v, v, _MM_SHUFFLE(K, K, K, K));
}

KEYRIG_AVX2 KEYRIG_INLINE inline Columns2 blend(const SkinJob& job, std::size_t v) {
  const float* w = job.weights + 4 * v;
  const __m128 wv = _mm_loadu_ps(w);
  const __m128i nonzero = _mm_castps_si128(_mm_cmpneq_ps(wv, _mm_setzero_ps()));
  const __m128i j = _mm_and_si128(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(job.joints + 4 * v)),
                                  _mm_packs_epi32(nonzero, nonzero));
  const auto bits = static_cast<std::uint64_t>(_mm_cvtsi128_si64(j));
  const float* m0 = job.skin + 16 * (bits & 0xFFFFu);
  const float* m1 = job.skin + 16 * ((bits >> 16) & 0xFFFFu);
  const float* m2 = job.skin + 16 * ((bits >> 32) & 0xFFFFu);
  const float* m3 = job.skin + 16 * (bits >> 48);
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

KEYRIG_AVX2 KEYRIG_INLINE inline void normalize4(__m128& a, __m128& b, __m128& c, __m128& d) {
  const __m128 ab_lo = _mm_unpacklo_ps(a, b);  // a0 b0 a1 b1
  const __m128 cd_lo = _mm_unpacklo_ps(c, d);  // c0 d0 c1 d1
  const __m128 ab_hi = _mm_unpackhi_ps(a, b);  // a2 b2 . .
  const __m128 cd_hi = _mm_unpackhi_ps(c, d);  // c2 d2 . .
  const __m128 x = _mm_movelh_ps(ab_lo, cd_lo);
  const __m128 y = _mm_movehl_ps(cd_lo, ab_lo);
  const __m128 z = _mm_movelh_ps(ab_hi, cd_hi);
  const __m128 len2 = _mm_fmadd_ps(z, z, _mm_fmadd_ps(y, y, _mm_mul_ps(x, x)));
  // 1/sqrt: the 12-bit estimate and one Newton step (r·(1.5 − 0.5·len2·r²), ~1 ulp), instead of
  // sqrt and division, whose latency this loop waits on (Zen 1: most of the step).
  const __m128 r = _mm_rsqrt_ps(len2);
  const __m128 half_len2_r = _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(0.5f), len2), r);
  const __m128 inv = _mm_mul_ps(r, _mm_fnmadd_ps(half_len2_r, r, _mm_set1_ps(1.5f)));
  // Below the smallest normal float the estimate is not usable: zero, as in every kernel.
  const __m128 keep = _mm_cmpge_ps(len2, _mm_set1_ps(kMinLength2));
  a = _mm_and_ps(_mm_mul_ps(a, splat<0>(inv)), splat<0>(keep));
  b = _mm_and_ps(_mm_mul_ps(b, splat<1>(inv)), splat<1>(keep));
  c = _mm_and_ps(_mm_mul_ps(c, splat<2>(inv)), splat<2>(keep));
  d = _mm_and_ps(_mm_mul_ps(d, splat<3>(inv)), splat<3>(keep));
}

KEYRIG_AVX2 KEYRIG_INLINE inline void store_xyz4(float* out, __m128 a, __m128 b, __m128 c, __m128 d) {
  const __m128 a2b0 = _mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 2, 2));          // a2 a2 b0 b0
  _mm_storeu_ps(out, _mm_shuffle_ps(a, a2b0, _MM_SHUFFLE(2, 0, 1, 0)));       // a0 a1 a2 b0
  _mm_storeu_ps(out + 4, _mm_shuffle_ps(b, c, _MM_SHUFFLE(1, 0, 2, 1)));      // b1 b2 c0 c1
  const __m128 c2d0 = _mm_shuffle_ps(c, d, _MM_SHUFFLE(0, 0, 2, 2));          // c2 c2 d0 d0
  _mm_storeu_ps(out + 8, _mm_shuffle_ps(c2d0, d, _MM_SHUFFLE(2, 1, 2, 0)));   // c2 d0 d1 d2
}

// Vertices v0..v3 into out_p (and out_n), 12 floats each. Written out, not looped, so that
// the eight results stay in registers.
template <bool kNormals>
KEYRIG_AVX2 KEYRIG_INLINE inline void skin4(const SkinJob& job, std::size_t v0, std::size_t v1, std::size_t v2,
                  std::size_t v3, float* out_p, float* out_n) {
  const Columns c0 = split(blend(job, v0));
  const __m128 p0 = point(c0, job.positions + 3 * v0);
  [[maybe_unused]] __m128 n0 = kNormals ? direction(c0, job.normals + 3 * v0) : _mm_setzero_ps();
  const Columns c1 = split(blend(job, v1));
  const __m128 p1 = point(c1, job.positions + 3 * v1);
  [[maybe_unused]] __m128 n1 = kNormals ? direction(c1, job.normals + 3 * v1) : _mm_setzero_ps();
  const Columns c2 = split(blend(job, v2));
  const __m128 p2 = point(c2, job.positions + 3 * v2);
  [[maybe_unused]] __m128 n2 = kNormals ? direction(c2, job.normals + 3 * v2) : _mm_setzero_ps();
  const Columns c3 = split(blend(job, v3));
  const __m128 p3 = point(c3, job.positions + 3 * v3);
  [[maybe_unused]] __m128 n3 = kNormals ? direction(c3, job.normals + 3 * v3) : _mm_setzero_ps();
  store_xyz4(out_p, p0, p1, p2, p3);
  if constexpr (kNormals) {
    normalize4(n0, n1, n2, n3);
    store_xyz4(out_n, n0, n1, n2, n3);
  }
}

template <bool kNormals>
KEYRIG_AVX2 void run(const SkinJob& job) {
  const std::size_t count = job.count;
  std::size_t v = 0;
  for (; v + 4 <= count; v += 4) {
    skin4<kNormals>(job, v, v + 1, v + 2, v + 3, job.out_positions + 3 * v, kNormals ? job.out_normals + 3 * v : nullptr);
  }
  if (v == count) return;
  // 1–3 left: the last vertex repeated to fill the step, only the real ones copied out.
  const std::size_t rest = count - v;
  const std::size_t last = count - 1;
  const std::size_t vi[4] = {v, v + 1 < last ? v + 1 : last, v + 2 < last ? v + 2 : last, last};
  float p[12], n[12];
  skin4<kNormals>(job, vi[0], vi[1], vi[2], vi[3], p, n);
  __builtin_memcpy(job.out_positions + 3 * v, p, 3 * rest * sizeof(float));
  if constexpr (kNormals) __builtin_memcpy(job.out_normals + 3 * v, n, 3 * rest * sizeof(float));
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
