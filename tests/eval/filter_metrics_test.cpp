#include "keyrig/eval/filter_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace keyrig::eval {
namespace {

using keypoints::KeypointClip;
using math::Vec3;

KeypointClip circle(int frames, double fps, int delay_frames) {
  KeypointClip c;
  c.names = {"a", "b"};
  c.fps = fps;
  for (int f = 0; f < frames; ++f) {
    const double t = (f - delay_frames) / fps;
    c.times_s.push_back(f / fps);
    c.positions.push_back(Vec3(std::cos(3.0 * t), std::sin(3.0 * t), 0.0));
    c.positions.push_back(Vec3(0.0, 0.5 * std::sin(5.0 * t), 0.2));
    c.confidence.insert(c.confidence.end(), {1.0f, 1.0f});
  }
  return c;
}

TEST(FilterMetrics, PositionLagFindsAWholeFrameDelay) {
  const KeypointClip ref = circle(200, 60.0, 0);
  for (int d : {0, 2, -1}) {
    auto lag = position_lag_frames(circle(200, 60.0, d), ref);
    ASSERT_TRUE(lag);
    EXPECT_NEAR(lag->value, d, 0.05) << d;
  }
  EXPECT_FALSE(position_lag_frames(circle(8, 60.0, 0), circle(8, 60.0, 0)));  // too short
}

TEST(FilterMetrics, NoiseJitterIgnoresTheMotion) {
  const KeypointClip ref = circle(100, 60.0, 0);
  auto j = noise_jitter(ref, ref);
  ASSERT_TRUE(j);
  EXPECT_EQ(j->value, 0.0);  // the motion itself accelerates (9 m/s² on the circle) but is not noise
  KeypointClip shifted = ref;
  for (size_t i = 0; i < shifted.positions.size(); i += 2) shifted.positions[i].z() += (i / 2) % 2 ? 0.01 : 0.0;
  j = noise_jitter(shifted, ref);
  ASSERT_TRUE(j);
  EXPECT_NEAR(j->value, 0.5 * 0.02 * 3600.0, 1e-6);  // ±1 cm alternation on one point of two
}

}  // namespace
}  // namespace keyrig::eval
