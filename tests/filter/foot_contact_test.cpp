#include "keyrig/filter/foot_contact.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace keyrig::filter {
namespace {

using math::Vec3;

// A foot that stands (frames 0–29), lifts and swings forward (30–49), stands (50–79), then
// jumps straight up (80–99, 30 cm apex) and lands (100–129). 60 fps, floor at y = 0.1.
struct Track {
  std::vector<Vec3> pos;
  std::vector<double> t;
};
Track walk_and_jump() {
  Track tr;
  for (int f = 0; f < 130; ++f) {
    const double t = f / 60.0;
    double x = 0.0, y = 0.1;
    if (f >= 30 && f < 50) {
      const double s = (f - 30) / 20.0;
      x = 0.6 * s;
      y += 0.12 * std::sin(3.14159265 * s);
    } else if (f >= 50) {
      x = 0.6;
    }
    if (f >= 80 && f < 100) y += 0.3 * std::sin(3.14159265 * (f - 80) / 20.0);
    tr.pos.emplace_back(x, y, 0.2);
    tr.t.push_back(t);
  }
  return tr;
}

TEST(FootContact, StandingIsContactSwingAndJumpAreNot) {
  const Track tr = walk_and_jump();
  const std::vector<bool> c = detect_contacts(tr.pos, tr.t, {}, floor_height_of(tr.pos));
  for (int f : {0, 10, 25, 55, 70, 110, 125}) EXPECT_TRUE(c[static_cast<size_t>(f)]) << f;
  for (int f : {36, 40, 45, 85, 90, 95}) EXPECT_FALSE(c[static_cast<size_t>(f)]) << f;
}

TEST(FootContact, HysteresisKeepsContactBetweenTheThresholds) {
  // Height between enter (5 cm) and exit (9 cm): stays in contact once in, never enters from out.
  // (It rises slowly, 0.21 m/s, so that speed does not end the contact either.)
  std::vector<Vec3> pos;
  std::vector<double> t;
  for (int f = 0; f < 40; ++f) {
    pos.emplace_back(0.0, 0.007 * std::clamp(f - 10, 0, 10), 0.0);
    t.push_back(f / 30.0);
  }
  const std::vector<bool> in = detect_contacts(pos, t, {.speed_window_s = 0.01}, 0.0);
  for (int f = 12; f < 40; ++f) EXPECT_TRUE(in[static_cast<size_t>(f)]) << f;
  for (auto& p : pos) p.y() = 0.07;
  const std::vector<bool> out = detect_contacts(pos, t, {}, 0.0);
  for (bool b : out) EXPECT_FALSE(b);
}

TEST(FootContact, CausalDetectorAgreesAwayFromTransitions) {
  const Track tr = walk_and_jump();
  const double floor = floor_height_of(tr.pos);
  const std::vector<bool> offline = detect_contacts(tr.pos, tr.t, {}, floor);
  FootContactDetector det({}, floor);
  int disagree = 0;
  for (size_t f = 0; f < tr.pos.size(); ++f) disagree += det.update(tr.t[f], tr.pos[f]) != offline[f] ? 1 : 0;
  EXPECT_LE(disagree, 16);  // ≤ 4 frames of trailing-window latency per transition (4 of them)
  EXPECT_GT(disagree, 0);   // it is causal: it cannot see the lift-off coming
}

// A foot landing while it slows down: 1.5 m/s forward, 2 cm above the floor, braking to rest
// over 60 ms, 120 fps. The causal detector must engage by the frame the foot's speed falls below
// 0.3 m/s (eval::contact_frames' threshold) plus one: a trailing 0.1 s window of 3D speed engaged
// 5 frames later, while the foot slid on.
TEST(FootContact, CausalDetectorEngagesAsALandingFootStops) {
  const double dt = 1.0 / 120.0, t0 = 0.2, brake = 0.06;
  FootContactDetector det({}, 0.0);
  double x = 0.0;
  int slow = -1, engaged = -1;
  for (int f = 0; f < 120; ++f) {
    const double t = f * dt;
    const double v = t < t0 ? 1.5 : 1.5 * std::max(0.0, 1.0 - (t - t0) / brake);
    x += v * dt;
    if (slow < 0 && v < 0.3) slow = f;
    // Sinking onto the floor as it lands: vertical speed is not skating.
    const double y = 0.02 + 0.03 * std::max(0.0, 1.0 - t / (t0 + brake));
    if (det.update(t, Vec3(x, y, 0.0)) && engaged < 0) engaged = f;
  }
  ASSERT_GE(slow, 0);
  ASSERT_GE(engaged, 0);
  EXPECT_LE(engaged, slow + 1) << "speed below 0.3 m/s at frame " << slow;
  EXPECT_GE(engaged, slow - 4);  // not while it still moves fast
}

TEST(FootContact, ValidateRejectsExitBelowEnter) {
  EXPECT_TRUE(FootContactParams{}.validate().ok());
  const FootContactParams inverted{.enter_height_m = 0.1, .exit_height_m = 0.05};
  EXPECT_EQ(inverted.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(FootContactParams{.speed_window_s = 0.0}.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(FootContactParams{.stream_enter_window_s = 0.0}.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(FootContactParams{.stream_enter_speed_mps = 0.8}.validate().error().code, ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace keyrig::filter
