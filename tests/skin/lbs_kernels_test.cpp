// skin_mesh's kernels (portable, SSE2, AVX2+FMA) against a double-precision oracle on random
// skin matrices (random rotations times non-uniform scales and shears, random translations),
// random 1–4 influence weights with garbage joint indices on the zero weights, every tail length.
#include <gtest/gtest.h>

#include <limits>
#include <new>
#include <random>

#include "keyrig/skin/lbs.hpp"

using namespace keyrig;
using namespace keyrig::math;
using skin::SkinKernel;

namespace {

constexpr std::uint16_t kJoints = 7;

struct Case {
  skin::SkinnedMesh mesh;
  std::vector<Mat4f> skin;
};

Case make_case(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Case c;
  for (std::uint16_t j = 0; j < kJoints; ++j) {
    const Eigen::Quaternionf q = Eigen::Quaternionf(u(rng), u(rng), u(rng), u(rng)).normalized();
    Eigen::Matrix3f shear = Eigen::Matrix3f::Identity();
    shear(0, 1) = 0.3f * u(rng);
    shear(2, 0) = 0.3f * u(rng);
    const Eigen::Vector3f scale(1.25f + 0.75f * u(rng), 1.25f + 0.75f * u(rng), 1.25f + 0.75f * u(rng));
    Mat4f m = Mat4f::Identity();
    m.topLeftCorner<3, 3>() = q.toRotationMatrix() * shear * scale.asDiagonal();
    m.col(3).head<3>() = Vec3f(u(rng), u(rng), u(rng)) * 2.0f;
    c.skin.push_back(m);
  }
  std::uniform_int_distribution<int> joint(0, kJoints - 1), count(1, 4);
  for (std::size_t v = 0; v < n; ++v) {
    c.mesh.positions.emplace_back(u(rng), u(rng), u(rng));
    c.mesh.normals.push_back(Vec3f(u(rng), u(rng), u(rng)).normalized());
    std::array<float, 4> w{};
    std::array<std::uint16_t, 4> jv{};
    const int used = count(rng);
    float sum = 0.0f;
    for (int k = 0; k < 4; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (k < used) {
        w[uk] = 0.1f + 0.5f * (u(rng) + 1.0f);
        jv[uk] = static_cast<std::uint16_t>(joint(rng));
        sum += w[uk];
      } else {
        jv[uk] = static_cast<std::uint16_t>(60000 + k);  // never read: its weight is 0
      }
    }
    for (int k = 0; k < used; ++k) w[static_cast<std::size_t>(k)] /= sum;
    // Influences in a shuffled order, so a zero weight can come first.
    for (int k = 3; k > 0; --k) {
      const auto a = static_cast<std::size_t>(k);
      const auto b = static_cast<std::size_t>(std::uniform_int_distribution<int>(0, k)(rng));
      std::swap(w[a], w[b]);
      std::swap(jv[a], jv[b]);
    }
    c.mesh.weights.push_back(w);
    c.mesh.joints.push_back(jv);
  }
  return c;
}

// Σ_k w_k · skin[j_k] · (p, 1), and the normalised Σ_k w_k · linear(skin[j_k]) · n, in double.
void oracle(const Case& c, std::size_t v, Vec3& p_out, Vec3& n_out) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  for (std::size_t k = 0; k < 4; ++k) {
    const double w = c.mesh.weights[v][k];
    if (w != 0.0) m += w * c.skin[c.mesh.joints[v][k]].cast<double>();
  }
  p_out = (m * c.mesh.positions[v].cast<double>().homogeneous()).head<3>();
  const Vec3 n = m.topLeftCorner<3, 3>() * c.mesh.normals[v].cast<double>();
  n_out = n.squaredNorm() > 0.0 ? Vec3(n.normalized()) : Vec3::Zero();
}

std::vector<SkinKernel> kernels() {
  std::vector<SkinKernel> ks = {SkinKernel::Auto, SkinKernel::Portable};
#if defined(__x86_64__)
  EXPECT_TRUE(skin::skin_kernel_supported(SkinKernel::Sse2));
#endif
  for (SkinKernel k : {SkinKernel::Sse2, SkinKernel::Avx2Fma})
    if (skin::skin_kernel_supported(k)) ks.push_back(k);
  return ks;
}

}  // namespace

TEST(SkinKernels, EveryKernelMatchesTheDoubleOracleForEveryTailLength) {
  for (std::size_t n : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u, 9u, 13u, 64u, 1001u}) {
    const Case c = make_case(n, static_cast<unsigned>(n) * 7919u + 1u);
    for (SkinKernel kernel : kernels()) {
      // Sentinels after the n outputs: no kernel may write past the end.
      const Vec3f sentinel(123.0f, -456.0f, 789.0f);
      std::vector<Vec3f> out_p(n + 4, sentinel), out_n(n + 4, sentinel);
      skin::skin_mesh(c.mesh, c.skin, std::span<Vec3f>(out_p).first(n), std::span<Vec3f>(out_n).first(n),
                      kernel);
      for (std::size_t v = 0; v < n; ++v) {
        Vec3 p, nn;
        oracle(c, v, p, nn);
        ASSERT_LT((out_p[v].cast<double>() - p).norm(), 1e-5 * (1.0 + p.norm()))
            << skin::skin_kernel_name(kernel) << " n=" << n << " v=" << v;
        ASSERT_LT((out_n[v].cast<double>() - nn).norm(), 2e-6)
            << skin::skin_kernel_name(kernel) << " n=" << n << " v=" << v;
      }
      for (std::size_t v = n; v < n + 4; ++v) {
        EXPECT_EQ(out_p[v], sentinel) << skin::skin_kernel_name(kernel) << " n=" << n;
        EXPECT_EQ(out_n[v], sentinel) << skin::skin_kernel_name(kernel) << " n=" << n;
      }
    }
  }
}

TEST(SkinKernels, PositionsOnlyGivesTheSamePositions) {
  const Case c = make_case(11, 5);
  for (SkinKernel kernel : kernels()) {
    std::vector<Vec3f> with_p(11), with_n(11), only_p(11, Vec3f::Constant(9.0f));
    skin::skin_mesh(c.mesh, c.skin, with_p, with_n, kernel);
    skin::skin_mesh(c.mesh, c.skin, only_p, {}, kernel);
    for (std::size_t v = 0; v < 11; ++v) EXPECT_EQ(only_p[v], with_p[v]) << skin::skin_kernel_name(kernel);
  }
}

// Same operations in the same order: identical positions; normals within a few ulp (Eigen sums
// the squared length in its own order).
TEST(SkinKernels, Sse2GivesThePortableLoopsPositionsExactly) {
  if (!skin::skin_kernel_supported(SkinKernel::Sse2)) GTEST_SKIP() << "not an x86-64 build";
  const Case c = make_case(257, 11);
  std::vector<Vec3f> pp(257), pn(257), sp(257), sn(257);
  skin::skin_mesh(c.mesh, c.skin, pp, pn, SkinKernel::Portable);
  skin::skin_mesh(c.mesh, c.skin, sp, sn, SkinKernel::Sse2);
  for (std::size_t v = 0; v < 257; ++v) {
    EXPECT_EQ(sp[v], pp[v]) << v;
    EXPECT_LE((sn[v] - pn[v]).cwiseAbs().maxCoeff(), 4e-7f) << v;
  }
}

TEST(SkinKernels, ZeroNormalsAndAllZeroWeightsGiveZeros) {
  Case c = make_case(6, 3);
  c.mesh.normals[1] = Vec3f::Zero();          // blends to zero length
  c.mesh.normals[2] = Vec3f(std::numeric_limits<float>::quiet_NaN(), 0.0f, 1.0f);  // NaN length
  c.mesh.weights[4] = {0.0f, 0.0f, 0.0f, 0.0f};  // no influence at all: every index is garbage
  c.mesh.joints[4] = {65535, 65534, 9, 8};
  for (SkinKernel kernel : kernels()) {
    std::vector<Vec3f> out_p(6), out_n(6);
    skin::skin_mesh(c.mesh, c.skin, out_p, out_n, kernel);
    EXPECT_EQ(out_n[1], Vec3f::Zero()) << skin::skin_kernel_name(kernel);
    EXPECT_EQ(out_n[2], Vec3f::Zero()) << skin::skin_kernel_name(kernel);
    EXPECT_EQ(out_p[4], Vec3f::Zero()) << skin::skin_kernel_name(kernel);
    EXPECT_EQ(out_n[4], Vec3f::Zero()) << skin::skin_kernel_name(kernel);
    EXPECT_NEAR(out_n[0].norm(), 1.0f, 1e-6f) << skin::skin_kernel_name(kernel);
  }
}

// skin_mesh copies palettes of up to 256 joints that are not 64-byte aligned to an aligned buffer
// (lbs.cpp); a palette at any 16-byte offset, and one too long to copy, give the same bits.
TEST(SkinKernels, ThePalettesAddressAndLengthDoNotChangeTheResult) {
  const Case c = make_case(37, 17);
  constexpr std::size_t kLong = 300;
  for (SkinKernel kernel : kernels()) {
    std::vector<Vec3f> ref_p(37), ref_n(37);
    skin::skin_mesh(c.mesh, c.skin, ref_p, ref_n, kernel);
    // Room for kLong matrices at every 16-byte offset from a 64-byte boundary.
    std::vector<float> storage((kLong + 4) * 16 + 16);
    for (std::size_t shift = 0; shift < 4; ++shift) {
      for (std::size_t joints : {static_cast<std::size_t>(kJoints), kLong}) {
        auto addr = reinterpret_cast<std::uintptr_t>(storage.data());
        addr = (addr + 63) / 64 * 64 + 16 * shift;
        auto* palette = reinterpret_cast<Mat4f*>(addr);  // storage for `joints` matrices, constructed below
        for (std::size_t j = 0; j < joints; ++j)
          new (static_cast<void*>(palette + j)) Mat4f(j < c.skin.size() ? c.skin[j] : Mat4f::Constant(1e30f));  // never read
        std::vector<Vec3f> out_p(37), out_n(37);
        skin::skin_mesh(c.mesh, std::span<const Mat4f>(palette, joints), out_p, out_n, kernel);
        for (std::size_t v = 0; v < 37; ++v) {
          ASSERT_EQ(out_p[v], ref_p[v]) << skin::skin_kernel_name(kernel) << " shift " << shift << " joints " << joints;
          ASSERT_EQ(out_n[v], ref_n[v]) << skin::skin_kernel_name(kernel) << " shift " << shift << " joints " << joints;
        }
      }
    }
  }
}

TEST(SkinKernels, AutoIsTheBestSupportedKernel) {
  const SkinKernel a = skin::skin_kernel_auto();
  EXPECT_NE(a, SkinKernel::Auto);
  EXPECT_TRUE(skin::skin_kernel_supported(a));
#if defined(__x86_64__)
  EXPECT_EQ(a, skin::skin_kernel_supported(SkinKernel::Avx2Fma) ? SkinKernel::Avx2Fma : SkinKernel::Sse2);
#endif
}
