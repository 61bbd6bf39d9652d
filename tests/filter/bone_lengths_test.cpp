#include "keyrig/filter/bone_lengths.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace keyrig::filter {
namespace {

using math::Vec3;

// Two points; the second at distance lengths[f] from the first along a direction that turns.
keypoints::KeypointClip two_point_clip(const std::vector<double>& lengths) {
  keypoints::KeypointClip c;
  c.names = {"a", "b"};
  for (size_t f = 0; f < lengths.size(); ++f) {
    c.times_s.push_back(static_cast<double>(f) / 30.0);
    const double ang = 0.1 * static_cast<double>(f);
    const Vec3 a(0.2, 1.0, -0.3);
    c.positions.push_back(a);
    c.positions.push_back(a + lengths[f] * Vec3(std::cos(ang), std::sin(ang), 0.5).normalized());
    c.confidence.push_back(1.0f);
    c.confidence.push_back(1.0f);
  }
  return c;
}

TEST(BoneLengths, MedianIgnoresOutliersAndUnconfidentFrames) {
  std::vector<double> l;
  for (int i = 0; i < 41; ++i) l.push_back(0.40 + 0.001 * (i % 5 - 2));  // 0.398 … 0.402
  l[3] = 1.5;   // a swap
  l[17] = 0.05;  // a glitch
  keypoints::KeypointClip c = two_point_clip(l);
  c.positions[2 * 20 + 1] = Vec3(50.0, 0.0, 0.0);
  c.confidence[2 * 20 + 1] = 0.0f;  // missing: never counted
  const BoneLengths b = calibrate_bone_lengths(c, {{0, 1}});
  ASSERT_EQ(b.length_m.size(), 1u);
  EXPECT_NEAR(b.length_m[0], 0.400, 1e-9);
  EXPECT_EQ(b.samples[0], 41 - 3);  // two outliers rejected, one unconfident frame skipped
}

TEST(BoneLengths, QuantileSelectsWithinTheKeptLengths) {
  std::vector<double> l;
  for (int i = 0; i <= 100; ++i) l.push_back(0.30 + 0.001 * i);  // 0.30 … 0.40, uniform
  const keypoints::KeypointClip c = two_point_clip(l);
  EXPECT_NEAR(calibrate_bone_lengths(c, {{0, 1}}, {.quantile = 0.9}).length_m[0], 0.39, 1e-9);
  EXPECT_NEAR(calibrate_bone_lengths(c, {{0, 1}}, {.quantile = 0.5}).length_m[0], 0.35, 1e-9);
}

TEST(BoneLengths, NoConfidentFrameGivesNaN) {
  keypoints::KeypointClip c = two_point_clip({0.3, 0.3});
  for (float& x : c.confidence) x = 0.2f;
  const BoneLengths b = calibrate_bone_lengths(c, {{0, 1}});
  EXPECT_TRUE(std::isnan(b.length_m[0]));
  EXPECT_EQ(b.samples[0], 0);
}

TEST(BoneLengths, ValidateRejectsEachBadField) {
  EXPECT_TRUE(BoneLengthParams{}.validate().ok());
  EXPECT_EQ(BoneLengthParams{.min_confidence = 1.5}.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(BoneLengthParams{.mad_k = 0.0}.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(BoneLengthParams{.quantile = -0.1}.validate().error().code, ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace keyrig::filter
