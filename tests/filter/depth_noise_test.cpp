#include "keyrig/filter/depth_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace keyrig::filter {
namespace {

using math::Vec3;

const std::vector<int> kParents = {-1, 0, 1, 0};

// A chain moving slowly (a 0.2 Hz swing at 30 fps: its second differences are tiny), with
// Gaussian noise of `across_sigma` on x and y and `depth_sigma` on z.
keypoints::KeypointClip noisy_chain(double across_sigma, double depth_sigma, unsigned seed) {
  keypoints::KeypointClip c;
  c.names = {"r", "a", "b", "c"};
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int f = 0; f < 600; ++f) {
    c.times_s.push_back(f / 30.0);
    const double t = 2.0 * 3.14159265 * 0.2 * f / 30.0;
    const Vec3 r(0.0, 1.0, 3.0);
    const Vec3 a = r + 0.4 * Vec3(std::sin(t), -0.6, 0.8 * std::cos(t)).normalized();
    const Vec3 b = a + Vec3(0.1, -0.35, 0.1 * std::sin(t));
    const Vec3 cc = r + Vec3(-0.3, 0.1, 0.05);
    for (const Vec3& p : {r, a, b, cc}) {
      c.positions.push_back(p + Vec3(across_sigma * n(rng), across_sigma * n(rng), depth_sigma * n(rng)));
      c.confidence.push_back(1.0f);
    }
  }
  return c;
}

TEST(DepthNoise, MeasuresDepthJitterAgainstAcrossJitter) {
  EXPECT_NEAR(estimate_depth_noise_ratio(noisy_chain(0.01, 0.01, 1), kParents), 1.0, 0.05);
  EXPECT_NEAR(estimate_depth_noise_ratio(noisy_chain(0.01, 0.015, 2), kParents), 1.5, 0.08);
  EXPECT_NEAR(estimate_depth_noise_ratio(noisy_chain(0.01, 0.007, 3), kParents), 0.7, 0.05);
  // Depth-only noise: clamped.
  EXPECT_DOUBLE_EQ(estimate_depth_noise_ratio(noisy_chain(0.0, 0.02, 4), kParents), 2.0);
  // Along another axis: the same clip's noise seen along x is across noise.
  EXPECT_NEAR(estimate_depth_noise_ratio(noisy_chain(0.01, 0.015, 2), kParents, Vec3::UnitX()), 0.85, 0.08);
  // Before any evidence.
  EXPECT_DOUBLE_EQ(DepthNoiseEstimate(kParents).ratio(), 1.0);
}

TEST(DepthNoise, SkipsUnconfidentPointsAndIsTheWholeClipsFrameByFrame) {
  keypoints::KeypointClip c = noisy_chain(0.01, 0.01, 5);
  for (int f = 0; f < c.frame_count(); f += 5) {  // a point far off in depth, unconfident
    c.positions[static_cast<size_t>(f * 4 + 2)].z() += 3.0;
    c.confidence[static_cast<size_t>(f * 4 + 2)] = 0.2f;
  }
  DepthNoiseEstimate e(kParents);
  for (size_t f = 0; f < static_cast<size_t>(c.frame_count()); ++f)
    e.add_frame(std::span<const Vec3>(c.positions).subspan(4 * f, 4), std::span<const float>(c.confidence).subspan(4 * f, 4));
  EXPECT_NEAR(e.ratio(), 1.0, 0.08);  // with the glitches counted: 2 (clamped)
}

}  // namespace
}  // namespace keyrig::filter
