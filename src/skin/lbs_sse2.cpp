// SSE2 blend loop of skin::skin_mesh (lbs_kernels.hpp; frames and units in lbs.hpp).
//
// One vertex: its four skin matrices are blended one 4-float column per register (16 multiplies,
// 12 adds), the position is c0·x + c1·y + c2·z + c3 and the normal c0·x + c1·y + c2·z, in the
// portable loop's order, so the positions are the portable loop's to the bit (normals to an ulp
// or two: Eigen sums the squared length in its own order). Four vertices per step: the
// four normals are transposed to take one sqrt and one division for all four, and the 4 × xyz
// results are packed into three 16-byte stores. Branch-free: a zero weight's joint index is
// masked to joint 0 (times 0 adds nothing), so it is never used to address memory.
#include "lbs_kernels.hpp"

#if defined(__x86_64__)

#include <emmintrin.h>

#include <algorithm>
#include <cstring>

#define KEYRIG_INLINE __attribute__((always_inline))

namespace keyrig::skin::detail {

namespace {

template <int K>
KEYRIG_INLINE inline __m128 splat(__m128 v) {
  return _mm_shuffle_ps(v, v, _MM_SHUFFLE(K, K, K, K));
}

struct Columns {
  __m128 c0, c1, c2, c3;
};

template <int K>
KEYRIG_INLINE inline void accumulate(Columns& c, __m128 w, const float* m) {
  const __m128 wk = splat<K>(w);
  c.c0 = _mm_add_ps(c.c0, _mm_mul_ps(wk, _mm_load_ps(m)));
  c.c1 = _mm_add_ps(c.c1, _mm_mul_ps(wk, _mm_load_ps(m + 4)));
  c.c2 = _mm_add_ps(c.c2, _mm_mul_ps(wk, _mm_load_ps(m + 8)));
  c.c3 = _mm_add_ps(c.c3, _mm_mul_ps(wk, _mm_load_ps(m + 12)));
}

// Σ_k w_k · skin[j_k] of vertex v, as four columns.
KEYRIG_INLINE inline Columns blend(const SkinJob& job, std::size_t v) {
  const __m128 w = _mm_loadu_ps(job.weights + 4 * v);
  // 16-bit lane k = 0xFFFF where w_k != 0, then joint k & lane k: joint 0 for a zero weight.
  const __m128i nonzero = _mm_castps_si128(_mm_cmpneq_ps(w, _mm_setzero_ps()));
  const __m128i j = _mm_and_si128(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(job.joints + 4 * v)),
                                  _mm_packs_epi32(nonzero, nonzero));
  const auto bits = static_cast<std::uint64_t>(_mm_cvtsi128_si64(j));
  const float* m = job.skin;
  Columns c{_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
  accumulate<0>(c, w, m + 16 * (bits & 0xFFFFu));
  accumulate<1>(c, w, m + 16 * ((bits >> 16) & 0xFFFFu));
  accumulate<2>(c, w, m + 16 * ((bits >> 32) & 0xFFFFu));
  accumulate<3>(c, w, m + 16 * (bits >> 48));
  return c;
}

KEYRIG_INLINE inline __m128 linear(const Columns& c, const float* p) {
  return _mm_add_ps(_mm_add_ps(_mm_mul_ps(c.c0, _mm_set1_ps(p[0])), _mm_mul_ps(c.c1, _mm_set1_ps(p[1]))),
                    _mm_mul_ps(c.c2, _mm_set1_ps(p[2])));
}

// a, b, c, d scaled to unit length (lanes x, y, z; lane 3 is ignored); zero where the squared
// length is below FLT_MIN (zero, tiny) or NaN.
KEYRIG_INLINE inline void normalize4(__m128& a, __m128& b, __m128& c, __m128& d) {
  const __m128 ab_lo = _mm_unpacklo_ps(a, b);  // a0 b0 a1 b1
  const __m128 cd_lo = _mm_unpacklo_ps(c, d);  // c0 d0 c1 d1
  const __m128 ab_hi = _mm_unpackhi_ps(a, b);  // a2 b2 . .
  const __m128 cd_hi = _mm_unpackhi_ps(c, d);  // c2 d2 . .
  const __m128 x = _mm_movelh_ps(ab_lo, cd_lo);
  const __m128 y = _mm_movehl_ps(cd_lo, ab_lo);
  const __m128 z = _mm_movelh_ps(ab_hi, cd_hi);
  const __m128 len2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z));
  const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(len2));
  const __m128 keep = _mm_cmpge_ps(len2, _mm_set1_ps(1.17549435e-38f));  // FLT_MIN, as in every kernel
  a = _mm_and_ps(_mm_mul_ps(a, splat<0>(inv)), splat<0>(keep));
  b = _mm_and_ps(_mm_mul_ps(b, splat<1>(inv)), splat<1>(keep));
  c = _mm_and_ps(_mm_mul_ps(c, splat<2>(inv)), splat<2>(keep));
  d = _mm_and_ps(_mm_mul_ps(d, splat<3>(inv)), splat<3>(keep));
}

// Lanes x, y, z of a, b, c, d as 12 consecutive floats.
KEYRIG_INLINE inline void store_xyz4(float* out, __m128 a, __m128 b, __m128 c, __m128 d) {
  const __m128 a2b0 = _mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 2, 2));          // a2 a2 b0 b0
  _mm_storeu_ps(out, _mm_shuffle_ps(a, a2b0, _MM_SHUFFLE(2, 0, 1, 0)));       // a0 a1 a2 b0
  _mm_storeu_ps(out + 4, _mm_shuffle_ps(b, c, _MM_SHUFFLE(1, 0, 2, 1)));      // b1 b2 c0 c1
  const __m128 c2d0 = _mm_shuffle_ps(c, d, _MM_SHUFFLE(0, 0, 2, 2));          // c2 c2 d0 d0
  _mm_storeu_ps(out + 8, _mm_shuffle_ps(c2d0, d, _MM_SHUFFLE(2, 1, 2, 0)));   // c2 d0 d1 d2
}

// Vertices vi[0..3] into out_p (and out_n), 12 floats each.
// Vertices v0..v3 into out_p (and out_n), 12 floats each. Written out, not looped, so that
// the eight results stay in registers.
template <bool kNormals>
KEYRIG_INLINE inline void skin4(const SkinJob& job, std::size_t v0, std::size_t v1, std::size_t v2,
                  std::size_t v3, float* out_p, float* out_n) {
  const Columns c0 = blend(job, v0);
  const __m128 p0 = _mm_add_ps(linear(c0, job.positions + 3 * v0), c0.c3);
  [[maybe_unused]] __m128 n0 = kNormals ? linear(c0, job.normals + 3 * v0) : _mm_setzero_ps();
  const Columns c1 = blend(job, v1);
  const __m128 p1 = _mm_add_ps(linear(c1, job.positions + 3 * v1), c1.c3);
  [[maybe_unused]] __m128 n1 = kNormals ? linear(c1, job.normals + 3 * v1) : _mm_setzero_ps();
  const Columns c2 = blend(job, v2);
  const __m128 p2 = _mm_add_ps(linear(c2, job.positions + 3 * v2), c2.c3);
  [[maybe_unused]] __m128 n2 = kNormals ? linear(c2, job.normals + 3 * v2) : _mm_setzero_ps();
  const Columns c3 = blend(job, v3);
  const __m128 p3 = _mm_add_ps(linear(c3, job.positions + 3 * v3), c3.c3);
  [[maybe_unused]] __m128 n3 = kNormals ? linear(c3, job.normals + 3 * v3) : _mm_setzero_ps();
  store_xyz4(out_p, p0, p1, p2, p3);
  if constexpr (kNormals) {
    normalize4(n0, n1, n2, n3);
    store_xyz4(out_n, n0, n1, n2, n3);
  }
}

template <bool kNormals>
void run(const SkinJob& job) {
  const std::size_t count = job.count;
  std::size_t v = 0;
  for (; v + 4 <= count; v += 4) {
    skin4<kNormals>(job, v, v + 1, v + 2, v + 3, job.out_positions + 3 * v, kNormals ? job.out_normals + 3 * v : nullptr);
  }
  if (v == count) return;
  // 1–3 left: the last vertex repeated to fill the step, only the real ones copied out.
  const std::size_t rest = count - v;
  const std::size_t vi[4] = {v, std::min(v + 1, count - 1), std::min(v + 2, count - 1), count - 1};
  float p[12], n[12];
  skin4<kNormals>(job, vi[0], vi[1], vi[2], vi[3], p, n);
  std::memcpy(job.out_positions + 3 * v, p, 3 * rest * sizeof(float));
  if constexpr (kNormals) std::memcpy(job.out_normals + 3 * v, n, 3 * rest * sizeof(float));
}

}  // namespace

void skin_sse2(const SkinJob& job) {
  if (job.normals) run<true>(job);
  else run<false>(job);
}

}  // namespace keyrig::skin::detail

#undef KEYRIG_INLINE

#endif  // __x86_64__
