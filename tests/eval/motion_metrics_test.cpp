#include "keyrig/eval/motion_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace keyrig::eval {
namespace {

using keypoints::KeypointClip;
using math::Vec3;

// A clip of `points` points over `frames` frames at `fps`, positions from f(frame, point).
template <class F>
KeypointClip make_clip(int frames, int points, double fps, F f) {
  KeypointClip c;
  c.fps = fps;
  for (int p = 0; p < points; ++p) c.names.push_back("p" + std::to_string(p));
  for (int i = 0; i < frames; ++i) {
    c.times_s.push_back(i / fps);
    for (int p = 0; p < points; ++p) {
      c.positions.push_back(f(i, p));
      c.confidence.push_back(1.0f);
    }
  }
  return c;
}

TEST(MotionMetrics, JitterIsTheAccelerationMagnitude) {
  const double fps = 50.0;
  const Vec3 a(0.0, -9.81, 2.0);
  const KeypointClip ballistic = make_clip(40, 2, fps, [&](int i, int p) {
    const double t = i / fps;
    return Vec3(Vec3(p, 1.0, 0.3) + Vec3(1.0, 4.0, 0.0) * t + 0.5 * a * t * t);
  });
  const Measure j = jitter(ballistic);
  EXPECT_NEAR(j.value, a.norm(), 1e-6);
  EXPECT_EQ(j.count, 2 * 38);
  const KeypointClip uniform = make_clip(40, 1, fps, [&](int i, int) { return Vec3(0.1 * i, 0.0, -0.02 * i); });
  EXPECT_NEAR(jitter(uniform).value, 0.0, 1e-9);
}

TEST(MotionMetrics, JitterSkipsUnconfidentSamples) {
  KeypointClip c = make_clip(10, 1, 30.0, [](int, int) { return Vec3(0.0, 1.0, 0.0); });
  c.positions[5] = Vec3(5.0, 0.0, 0.0);  // a wild sample, but marked as missing
  c.confidence[5] = 0.0f;
  const Measure j = jitter(c);
  EXPECT_NEAR(j.value, 0.0, 1e-12);
  EXPECT_EQ(j.count, 8 - 3);
  c.confidence[5] = 1.0f;
  EXPECT_GT(jitter(c).value, 100.0);
}

TEST(MotionMetrics, MpjpeIsTheMeanDistance) {
  const KeypointClip ref = make_clip(5, 3, 30.0, [](int i, int p) { return Vec3(i, p, 0.0); });
  KeypointClip est = ref;
  for (size_t k = 0; k < est.positions.size(); ++k) est.positions[k] += Vec3(0.03, 0.0, 0.04);
  est.positions[0] += Vec3(100.0, 0.0, 0.0);
  est.confidence[0] = 0.1f;  // not counted
  const auto m = mpjpe(est, ref);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->value, 0.05, 1e-12);
  EXPECT_EQ(m->count, 14);
  KeypointClip shorter = ref;
  shorter.times_s.pop_back();
  EXPECT_EQ(mpjpe(shorter, ref).error().code, ErrorCode::InvalidArgument);
}

TEST(MotionMetrics, ProcrustesRemovesSimilarityButNotShape) {
  const KeypointClip ref = make_clip(4, 5, 30.0, [](int i, int p) {
    return Vec3(std::sin(p + 0.3 * i), 0.2 * p * p, std::cos(2.0 * p) + 0.1 * i);
  });
  const math::Quat q(Eigen::AngleAxisd(0.7, Vec3(0.2, 1.0, -0.4).normalized()));
  KeypointClip est = ref;
  for (auto& x : est.positions) x = Vec3(1.7 * (q * x) + Vec3(3.0, -1.0, 2.0));
  const auto aligned = procrustes_mpjpe(est, ref);
  ASSERT_TRUE(aligned);
  EXPECT_NEAR(aligned->value, 0.0, 1e-9);
  EXPECT_GT(mpjpe(est, ref)->value, 1.0);
  est.positions[2] += Vec3(0.5, 0.0, 0.0);  // a shape change is not aligned away
  EXPECT_GT(procrustes_mpjpe(est, ref)->value, 0.01);
}

TEST(MotionMetrics, LagFindsTheDelayInFrames) {
  const double fps = 60.0;
  auto wave = [&](double shift_frames) {
    return make_clip(240, 2, fps, [&, shift_frames](int i, int p) {
      const double t = (i - shift_frames) / fps;
      return Vec3(std::sin(2.0 * std::numbers::pi * 0.7 * t + p), 0.5 * std::cos(2.0 * std::numbers::pi * 1.3 * t), p);
    });
  };
  const KeypointClip ref = wave(0.0);
  EXPECT_NEAR(lag_frames(wave(3.0), ref)->value, 3.0, 0.05);
  EXPECT_NEAR(lag_frames(wave(-2.0), ref)->value, -2.0, 0.05);
  EXPECT_NEAR(lag_frames(wave(1.5), ref)->value, 1.5, 0.1);
  EXPECT_NEAR(lag_frames(ref, ref)->value, 0.0, 0.01);
  EXPECT_FALSE(lag_frames(ref, ref, 0));
}

TEST(MotionMetrics, BoneLengthDriftIsRelativeDeviation) {
  const std::pair<int, int> bone{0, 1};
  const KeypointClip rigid = make_clip(10, 2, 30.0, [](int i, int p) { return Vec3(p * std::cos(0.1 * i), 0.0, p * std::sin(0.1 * i)); });
  EXPECT_NEAR(bone_length_drift(rigid, std::span(&bone, 1)).value, 0.0, 1e-9);
  const KeypointClip stretchy = make_clip(10, 2, 30.0, [](int i, int p) { return Vec3(p * (i % 2 ? 3.0 : 1.0), 0.0, 0.0); });
  EXPECT_NEAR(bone_length_drift(stretchy, std::span(&bone, 1)).value, 0.5, 1e-12);  // std 1 / mean 2
}

TEST(MotionMetrics, FootSkatingMeasuresDriftDuringContact) {
  // A foot that swings (frames 0-9), stands but slides 2 cm (10-29), then swings again.
  const double fps = 30.0;
  const KeypointClip foot = make_clip(40, 1, fps, [](int i, int) {
    if (i < 10) return Vec3(0.1 * i, 0.2 * std::sin(i / 9.0 * std::numbers::pi) + 0.05, 0.0);
    if (i < 30) return Vec3(1.0 + 0.001 * (i - 10), 0.0, 0.0);
    return Vec3(1.02 + 0.1 * (i - 29), 0.3, 0.0);
  });
  const std::vector<bool> contact = contact_frames(foot, 0);
  int n = 0;
  for (int i = 0; i < 40; ++i) n += contact[static_cast<size_t>(i)];
  EXPECT_GE(n, 17);
  EXPECT_FALSE(contact[5]);
  EXPECT_FALSE(contact[35]);
  EXPECT_TRUE(contact[20]);
  const auto s = foot_skating(foot, 0, contact);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->mean_drift.count, 1);
  EXPECT_NEAR(s->max_drift, 0.019, 0.0021);  // 19-20 frames of 1 mm
  EXPECT_FALSE(foot_skating(foot, 0, std::vector<bool>(3, true)));
}

}  // namespace
}  // namespace keyrig::eval
