#include "keyrig/filter/zero_phase.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace keyrig::filter {
namespace {

using math::Vec3;

double amplitude_after(double freq_hz, double cutoff_hz, double fps) {
  std::vector<double> s(2000);
  for (size_t i = 0; i < s.size(); ++i) s[i] = std::sin(2.0 * std::numbers::pi * freq_hz * double(i) / fps);
  filtfilt_lowpass(s, cutoff_hz, fps);
  double peak = 0.0;
  for (size_t i = 500; i < 1500; ++i) peak = std::max(peak, std::abs(s[i]));
  return peak;
}

TEST(ZeroPhase, MagnitudeIsHalfAtTheCutoffAndPassesLowFrequencies) {
  EXPECT_NEAR(amplitude_after(6.0, 6.0, 120.0), 0.5, 0.01);
  EXPECT_GT(amplitude_after(1.0, 6.0, 120.0), 0.99);
  EXPECT_LT(amplitude_after(30.0, 6.0, 120.0), 0.01);
}

TEST(ZeroPhase, NoDelayAndEdgesKeepLinearTrends) {
  const double fps = 100.0;
  std::vector<double> s(300);
  for (size_t i = 0; i < s.size(); ++i) s[i] = std::sin(2.0 * std::numbers::pi * 1.0 * double(i) / fps) + 0.01 * double(i);
  std::vector<double> f = s;
  filtfilt_lowpass(f, 6.0, fps);
  // A 1 Hz sine passes nearly unchanged and undelayed, up to the ends (odd reflection keeps the trend).
  for (size_t i = 0; i < s.size(); ++i) EXPECT_NEAR(f[i], s[i], 0.02) << i;
}

TEST(ZeroPhase, MissingSamplesAreNotSmoothedInAsZeros) {
  keypoints::KeypointClip c;
  c.names = {"pelvis"};
  for (int f = 0; f < 100; ++f) {
    c.times_s.push_back(f / 50.0);
    c.positions.push_back(Vec3(1.0, 2.0, 3.0));
    c.confidence.push_back(1.0f);
  }
  for (int f = 40; f < 50; ++f) {
    c.positions[size_t(f)] = Vec3::Zero();
    c.confidence[size_t(f)] = 0.0f;
  }
  ASSERT_TRUE(smooth_clip_zero_phase(c));
  for (int f = 0; f < 100; ++f) EXPECT_NEAR((c.positions[size_t(f)] - Vec3(1, 2, 3)).norm(), 0.0, 1e-9) << f;
  EXPECT_EQ(c.confidence[45], 0.0f);
}

TEST(ZeroPhase, ReducesNoise) {
  keypoints::KeypointClip c;
  c.names = {"left_knee"};
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.01);
  for (int f = 0; f < 600; ++f) {
    c.times_s.push_back(f / 120.0);
    c.positions.push_back(Vec3(n(rng), 1.0 + n(rng), n(rng)));
    c.confidence.push_back(1.0f);
  }
  ASSERT_TRUE(smooth_clip_zero_phase(c));
  double rms = 0.0;
  for (const Vec3& p : c.positions) rms += (p - Vec3(0, 1, 0)).squaredNorm();
  rms = std::sqrt(rms / 600.0 / 3.0);
  EXPECT_LT(rms, 0.01 * 0.35);  // a 6 Hz cut-off keeps about (2·6/120) of white noise power
}

TEST(ZeroPhase, ValidateNamesTheField) {
  ZeroPhaseParams p;
  p.hand_hz = 0.0;
  Status s = p.validate();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("hand_hz"), std::string::npos);
  p = {};
  p.min_confidence = 2.0;
  EXPECT_FALSE(p.validate());
}

}  // namespace
}  // namespace keyrig::filter
