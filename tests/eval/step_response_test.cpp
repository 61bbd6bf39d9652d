#include "keyrig/eval/step_response.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace keyrig::eval {
namespace {

TEST(StepResponse, InputHasNoDelayAndAPureDelayIsCounted) {
  std::vector<double> y(20, 1.0);
  for (int f = 10; f < 20; ++f) y[size_t(f)] = 3.0;
  auto r = step_response(y, 10, 1.0, 3.0);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->delay_frames, 0.0, 1e-12);
  EXPECT_NEAR(r->overshoot, 0.0, 1e-12);
  std::vector<double> late(20, 1.0);
  for (int f = 12; f < 20; ++f) late[size_t(f)] = 3.0;  // two frames late
  r = step_response(late, 10, 1.0, 3.0);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->delay_frames, 2.0, 1e-12);
}

TEST(StepResponse, InterpolatesAndMeasuresOvershoot) {
  // Normalised 0, 0.25, 0.75, 1.2, 1.0 ...: half-way at frame 10.5 → delay 1; 20 % overshoot.
  std::vector<double> y = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.25, 0.75, 1.2, 1, 1, 1, 1};
  auto r = step_response(y, 10, 0.0, 1.0);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->delay_frames, 1.0, 1e-12);
  EXPECT_NEAR(r->overshoot, 0.2, 1e-12);
  EXPECT_NEAR(r->rise_frames, (11.0 + 0.15 / 0.45) - (9.0 + 0.1 / 0.25), 1e-12);
  // Downward steps are normalised the same way.
  for (double& v : y) v = 1.0 - v;
  r = step_response(y, 10, 1.0, 0.0);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->delay_frames, 1.0, 1e-12);
}

TEST(StepResponse, RejectsBadInput) {
  const std::vector<double> y(10, 0.0);
  EXPECT_FALSE(step_response(y, 5, 0.0, 0.0));   // no step
  EXPECT_FALSE(step_response(y, 0, 0.0, 1.0));   // step at the first frame
  EXPECT_FALSE(step_response(y, 10, 0.0, 1.0));  // outside
  EXPECT_FALSE(step_response(y, 5, 0.0, 1.0));   // never gets there
}

}  // namespace
}  // namespace keyrig::eval
