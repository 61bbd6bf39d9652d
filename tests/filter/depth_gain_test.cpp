#include "keyrig/filter/depth_gain.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "keyrig/filter/bone_lengths.hpp"
#include "keyrig/keypoints/point_tree.hpp"

namespace keyrig::filter {
namespace {

using math::Vec3;

const std::vector<int> kParents = {-1, 0, 1, 0};

// A rigid chain turning through depth (root 0; 1 ← 0; 2 ← 1; 3 ← 0), 300 frames.
keypoints::KeypointClip rigid_chain() {
  keypoints::KeypointClip c;
  c.names = {"r", "a", "b", "c"};
  for (int f = 0; f < 300; ++f) {
    c.times_s.push_back(f / 30.0);
    const double t = 0.05 * f;
    const Vec3 r(0.0, 1.0, 3.0);
    const Vec3 a = r + 0.4 * Vec3(std::sin(t), -0.6 * std::cos(t), 0.8 * std::cos(t)).normalized();
    const Vec3 b = a + 0.35 * Vec3(0.3, -1.0, 0.9 * std::sin(1.7 * t)).normalized();
    const Vec3 cc = r + 0.3 * Vec3(-1.0, 0.2, 0.5 * std::cos(t)).normalized();
    for (const Vec3& p : {r, a, b, cc}) {
      c.positions.push_back(p);
      c.confidence.push_back(1.0f);
    }
  }
  return c;
}

DepthModel true_lengths() {
  BoneLengths b;
  b.bones = keypoints::point_tree_bones(kParents);
  b.length_m = {0.4, 0.35, 0.3};
  return make_depth_model(kParents, b);
}

TEST(DepthGain, UndoesTheCompressionOfAClip) {
  const keypoints::KeypointClip exact = rigid_chain();
  for (double compression : {1.0, 0.6, 0.4, 0.25}) {
    auto squashed = scale_depth(exact, kParents, compression);
    ASSERT_TRUE(squashed.ok());
    const double g = estimate_depth_gain(*squashed, true_lengths(), Vec3::UnitZ(), 0.5);
    EXPECT_NEAR(g, 1.0 / compression, 1e-9) << compression;  // exact with true lengths, no noise
  }
  // Beyond 5 (a tracker without depth) it is clamped.
  auto flat = scale_depth(exact, kParents, 0.05);
  EXPECT_DOUBLE_EQ(estimate_depth_gain(*flat, true_lengths(), Vec3::UnitZ(), 0.5), 5.0);
}

TEST(DepthGain, NoiseOnAnExactClipReadsAsLittleCompression) {
  // 1 cm noise on every coordinate, lengths calibrated on the noisy clip as the repair does.
  keypoints::KeypointClip noisy = rigid_chain();
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 0.01);
  for (Vec3& p : noisy.positions) p += Vec3(n(rng), n(rng), n(rng));
  const DepthModel model =
      make_depth_model(kParents, calibrate_bone_lengths(noisy, keypoints::point_tree_bones(kParents), {.quantile = 0.6}));
  const double g = estimate_depth_gain(noisy, model, Vec3::UnitZ(), 0.5);
  std::printf("[depth] rigid chain, exact depth + 1 cm noise: depth gain %.3f\n", g);
  EXPECT_LT(g, 1.1);
  auto squashed = scale_depth(noisy, kParents, 0.4);
  const DepthModel squashed_model = make_depth_model(
      kParents, calibrate_bone_lengths(*squashed, keypoints::point_tree_bones(kParents), {.quantile = 0.6}));
  const double g_squashed = estimate_depth_gain(*squashed, squashed_model, Vec3::UnitZ(), 0.5);
  std::printf("[depth] the same, depth x0.4: depth gain %.3f\n", g_squashed);
  EXPECT_GT(g_squashed, 2.0);
  EXPECT_LT(g_squashed, 2.8);
}

TEST(DepthGain, FrameByFrameIsTheWholeClipsAndIgnoresUnconfidentPoints) {
  auto squashed = scale_depth(rigid_chain(), kParents, 0.5);
  ASSERT_TRUE(squashed.ok());
  const DepthModel model = true_lengths();
  DepthGainEstimate running;
  EXPECT_DOUBLE_EQ(running.gain(), 1.0);  // before any evidence
  keypoints::KeypointClip with_glitch = *squashed;
  const size_t n = 4;
  for (size_t f = 0; f < static_cast<size_t>(with_glitch.frame_count()); ++f) {
    if (f % 7 == 0) {  // an unconfident point far off: not counted
      with_glitch.positions[f * n + 2] += Vec3(0.0, 0.0, 5.0);
      with_glitch.confidence[f * n + 2] = 0.1f;
    }
    running.add_frame(model, Vec3::UnitZ(), 0.5, std::span<const Vec3>(with_glitch.positions).subspan(f * n, n),
                      std::span<const float>(with_glitch.confidence).subspan(f * n, n));
  }
  EXPECT_NEAR(running.gain(), 2.0, 1e-9);
}

}  // namespace
}  // namespace keyrig::filter
