#include "keyrig/filter/depth_repair.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace keyrig::filter {
namespace {

using math::Vec3;

// A small tree: 0 root; 1 ← 0; 2 ← 1; 3 ← 0. Depth (z) offsets of every sign.
const std::vector<int> kParents = {-1, 0, 1, 0};

std::vector<Vec3> true_frame(double t) {
  const Vec3 root(0.1 + 0.01 * t, 0.9, 2.0);
  const Vec3 p1 = root + Vec3(0.10, -0.30, 0.25 * std::cos(t));
  const Vec3 p2 = p1 + Vec3(-0.05, -0.35, -0.20 + 0.05 * t);
  const Vec3 p3 = root + Vec3(-0.2, 0.4, 0.15);
  return {root, p1, p2, p3};
}

keypoints::KeypointClip true_clip(int frames) {
  keypoints::KeypointClip c;
  c.names = {"r", "a", "b", "c"};
  for (int f = 0; f < frames; ++f) {
    c.times_s.push_back(f / 30.0);
    for (const Vec3& p : true_frame(0.7 * f)) {
      c.positions.push_back(p);
      c.confidence.push_back(1.0f);
    }
  }
  return c;
}

// The true lengths of one frame (the chain above is not rigid over time, so each frame is
// repaired with its own).
DepthModel model_for(const std::vector<Vec3>& p) {
  BoneLengths b;
  b.bones = {{0, 1}, {1, 2}, {0, 3}};
  b.length_m = {(p[1] - p[0]).norm(), (p[2] - p[1]).norm(), (p[3] - p[0]).norm()};
  return make_depth_model(kParents, b);
}

TEST(DepthRepair, RestoresCompressedDepthExactlyWithTrueLengths) {
  // With the true gain both estimates are the truth.
  const std::vector<float> conf(4, 1.0f);
  for (double t : {0.0, 0.4, 1.3, 2.9}) {
    const std::vector<Vec3> truth = true_frame(t);
    std::vector<Vec3> p = truth;
    scale_depth_frame(0, 0.4, Vec3::UnitZ(), p);
    EXPECT_GT((p[2] - truth[2]).norm(), 0.02);  // the corruption is real
    repair_depth_frame(model_for(truth), {}, {.gain = 2.5}, conf, p);
    for (size_t i = 0; i < p.size(); ++i) EXPECT_LT((p[i] - truth[i]).norm(), 1e-9) << "point " << i << " t " << t;
  }
}

TEST(DepthRepair, DepthAxisIsAParameter) {
  // The same corruption along X: repairing along Z would not fix it, along X does.
  const std::vector<float> conf(4, 1.0f);
  const std::vector<Vec3> truth = true_frame(0.3);
  std::vector<Vec3> p = truth;
  scale_depth_frame(0, 0.5, Vec3::UnitX(), p);
  std::vector<Vec3> wrong_axis = p;
  repair_depth_frame(model_for(truth), {.depth_axis = Vec3::UnitX()}, {.gain = 2.0}, conf, p);
  repair_depth_frame(model_for(truth), {.depth_axis = Vec3::UnitZ()}, {.gain = 2.0}, conf, wrong_axis);
  EXPECT_LT((p[2] - truth[2]).norm(), 1e-9);
  EXPECT_GT((wrong_axis[2] - truth[2]).norm(), 1e-3);
}

TEST(DepthRepair, KeepsSegmentsLongerThanTheBoneAndUnconfidentPoints) {
  const std::vector<Vec3> truth = true_frame(0.5);
  BoneLengths short_bones;
  short_bones.bones = {{0, 1}, {1, 2}, {0, 3}};
  short_bones.length_m = {0.1, 0.1, 0.1};  // all shorter than measured: nothing changes
  std::vector<Vec3> p = truth;
  repair_depth_frame(make_depth_model(kParents, short_bones), {}, {}, std::vector<float>(4, 1.0f), p);
  for (size_t i = 0; i < p.size(); ++i) EXPECT_LT((p[i] - truth[i]).norm(), 1e-12);

  std::vector<Vec3> q = truth;
  scale_depth_frame(0, 0.4, Vec3::UnitZ(), q);
  const std::vector<Vec3> squashed = q;
  std::vector<float> conf(4, 1.0f);
  conf[1] = 0.0f;  // point 1 unknown: it and the offset of its child stay as measured
  repair_depth_frame(model_for(truth), {}, {.gain = 2.5}, conf, q);
  EXPECT_LT((q[1] - squashed[1]).norm(), 1e-12);
  EXPECT_LT((q[2] - squashed[2]).norm(), 1e-12);
  EXPECT_LT((q[3] - truth[3]).norm(), 1e-9);  // the other branch is repaired
}

TEST(DepthRepair, ScaleModeUndoesAKnownFactorAboutTheRoot) {
  const keypoints::KeypointClip truth = true_clip(10);
  auto squashed = scale_depth(truth, kParents, 0.4);
  ASSERT_TRUE(squashed.ok());
  auto back = scale_depth(*squashed, kParents, 2.5);
  ASSERT_TRUE(back.ok());
  for (size_t i = 0; i < truth.positions.size(); ++i) EXPECT_LT((back->positions[i] - truth.positions[i]).norm(), 1e-12);
  for (int f = 0; f < truth.frame_count(); ++f) EXPECT_EQ(squashed->position(f, 0), truth.position(f, 0));
  EXPECT_EQ(scale_depth(truth, kParents, 0.0).error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(scale_depth(truth, {-1, 0}, 2.0).error().code, ErrorCode::InvalidArgument);
}

TEST(DepthRepair, WholeClipCalibratesOnTheClipItself) {
  // A rigid chain seen with compressed depth and no noise: the 0.9-quantile lengths come from the
  // frames where the bones cross the camera plane, and repair brings the others back to them.
  keypoints::KeypointClip c;
  c.names = {"r", "a", "b", "c"};
  const double l1 = 0.4, l2 = 0.35, l3 = 0.3;
  for (int f = 0; f < 120; ++f) {
    c.times_s.push_back(f / 30.0);
    const double t = 0.11 * f;
    const Vec3 r(0.0, 1.0, 3.0);
    const Vec3 a = r + l1 * Vec3(std::sin(t), -std::cos(t) * 0.6, std::cos(t) * 0.8).normalized();
    const Vec3 b = a + l2 * Vec3(0.3, -1.0, 0.9 * std::sin(1.7 * t)).normalized();
    const Vec3 cc = r + l3 * Vec3(-1.0, 0.2, 0.5 * std::cos(t)).normalized();
    for (const Vec3& p : {r, a, b, cc}) {
      c.positions.push_back(p);
      c.confidence.push_back(1.0f);
    }
  }
  auto squashed = scale_depth(c, kParents, 0.4);
  ASSERT_TRUE(squashed.ok());
  auto repaired = repair_depth(*squashed, kParents, {}, {.quantile = 0.9});
  ASSERT_TRUE(repaired.ok());
  double err_raw = 0, err_fixed = 0;
  for (size_t i = 0; i < c.positions.size(); ++i) {
    err_raw += (squashed->positions[i] - c.positions[i]).norm();
    err_fixed += (repaired->positions[i] - c.positions[i]).norm();
  }
  EXPECT_LT(err_fixed, 0.25 * err_raw);
}

// Point 1 on a bone of `length_m` from root point 0.
DepthModel one_bone_model(double length_m) {
  BoneLengths b;
  b.bones = {{0, 1}};
  b.length_m = {length_m};
  return make_depth_model({-1, 0}, b);
}

TEST(DepthRepair, PreviousFrameOutvotesNoiseAroundZeroDepth) {
  // A bone 37° out of the camera plane by its length (0.4 across, 0.5 long: ±0.3 deep) measured at
  // +1 cm depth (noise), the previous frame at −0.3 m. Its length's estimate weighs
  // 0.3² : 0.4² against the measurement.
  const DepthModel m = one_bone_model(0.5);
  const std::vector<float> conf(2, 1.0f);
  const std::vector<Vec3> previous = {Vec3::Zero(), Vec3(0.0, -0.4, -0.3)};
  std::vector<Vec3> p = {Vec3::Zero(), Vec3(0.0, -0.4, 0.01)};
  std::vector<Vec3> alone = p;
  repair_depth_frame(m, {}, {}, conf, p, previous);
  repair_depth_frame(m, {}, {}, conf, alone);
  EXPECT_LT(p[1].z(), 0.0);      // follows the previous frame
  EXPECT_GT(alone[1].z(), 0.0);  // without it: the measured side
  // Neither vote (1 cm − 7.5 cm; 1 cm) reaches full_depth_evidence (0.8) of the 0.3 m the length
  // asks for: the length's estimate is the proportional part, vote / 0.8.
  const double w = 0.09 / (0.09 + 0.16);
  EXPECT_NEAR(p[1].z(), w * (0.01 - 0.25 * 0.3) / 0.8 + (1.0 - w) * 0.01, 1e-12);
  EXPECT_NEAR(alone[1].z(), w * 0.01 / 0.8 + (1.0 - w) * 0.01, 1e-12);
  EXPECT_DOUBLE_EQ(p[1].x(), 0.0);
  EXPECT_DOUBLE_EQ(p[1].y(), -0.4);  // across the camera plane: as measured
  // A clear measurement wins over the previous frame.
  std::vector<Vec3> clear = {Vec3::Zero(), Vec3(0.0, -0.4, 0.2)};
  repair_depth_frame(m, {}, {}, conf, clear, previous);
  EXPECT_GT(clear[1].z(), 0.15);
  EXPECT_LT(clear[1].z(), 0.3);
}

// The weights with a gain and a noise ratio: D² : |across|² / (gain · ratio)², the measurement
// times the gain. A bone 0.4 across, 0.5 long (D = 0.3), measured 5 cm deep.
TEST(DepthRepair, GainAndNoiseRatioSetTheWeights) {
  const DepthModel m = one_bone_model(0.5);
  const std::vector<float> conf(2, 1.0f);
  for (const TrackerDepth t : {TrackerDepth{}, TrackerDepth{.gain = 2.0}, TrackerDepth{.gain = 2.0, .noise_ratio = 1.5},
                               TrackerDepth{.gain = 1.0, .noise_ratio = 0.5}}) {
    std::vector<Vec3> p = {Vec3::Zero(), Vec3(0.0, -0.4, 0.05)};
    repair_depth_frame(m, {}, t, conf, p);
    const double s = t.gain * t.noise_ratio;
    const double w = 0.09 / (0.09 + 0.16 / (s * s));
    const double vote = t.gain * 0.05;  // below 0.8 × 0.3: the proportional part
    EXPECT_NEAR(p[1].z(), w * vote / 0.8 + (1.0 - w) * t.gain * 0.05, 1e-12) << t.gain << " " << t.noise_ratio;
  }
}

// An exact-depth tracker's noise is not amplified: a bone lying across the camera plane, measured
// with 1 cm noise on every coordinate, keeps its measured depth give or take the noise (the rule
// until 2026-12-21 gave any bone shorter than its calibration the whole depth its length asks for,
// sqrt(L² − |across|²), which 1 cm of noise along a 0.45 m bone makes ±9 cm).
TEST(DepthRepair, NoiseOnABoneAcrossTheCameraPlaneIsNotAmplified) {
  const DepthModel m = one_bone_model(0.45);
  const std::vector<float> conf(2, 1.0f);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  double measured_error = 0.0, repaired_error = 0.0, length_error = 0.0;
  std::vector<Vec3> previous;
  const int n = 2000;
  for (int f = 0; f < n; ++f) {
    const Vec3 truth(0.0, -0.45, 0.0);
    std::vector<Vec3> p = {Vec3::Zero(), truth + Vec3(noise(rng), noise(rng), noise(rng))};
    measured_error += std::abs(p[1].z());
    // The depth the length asks for (the rule before 2026-12-21 gave all of it), for scale.
    const double across2 = p[1].x() * p[1].x() + p[1].y() * p[1].y();
    length_error += std::sqrt(std::max(0.45 * 0.45, p[1].squaredNorm()) - across2);
    repair_depth_frame(m, {}, {}, conf, p, previous);
    repaired_error += std::abs(p[1].z());
    previous = p;
  }
  std::printf("[depth] 0.45 m bone across the camera plane, 1 cm noise: mean |depth error| measured %.1f mm, "
              "repaired %.1f mm (the depth its length asks for: %.1f mm)\n",
              1000 * measured_error / n, 1000 * repaired_error / n, 1000 * length_error / n);
  EXPECT_LT(repaired_error, 1.1 * measured_error);
  EXPECT_GT(length_error, 4.0 * measured_error);
}

// A bone that measures much shorter than its calibration (a flexing torso) while its depth passes
// through the camera plane: 0.4 m measured against 0.5, the measured depth sweeping from −15 to
// +15 cm over 160 frames. The length asks for ±0.3 m or more throughout and weighs about a third
// there, so the side alone (full_depth_evidence 0) jumps from one side to the other in one frame;
// the proportional part moves the depth through the plane.
TEST(DepthRepair, DepthPassesThroughTheCameraPlaneWithoutAJump) {
  const DepthModel m = one_bone_model(0.5);
  const std::vector<float> conf(2, 1.0f);
  auto sweep = [&](const DepthRepairParams& params, double& largest_step, std::vector<Vec3>& last) {
    largest_step = 0.0;
    std::vector<Vec3> previous;
    for (int f = 0; f <= 160; ++f) {
      const double d = -0.15 + 0.3 * f / 160.0;
      std::vector<Vec3> p = {Vec3::Zero(), Vec3(0.0, -std::sqrt(0.4 * 0.4 - d * d), d)};
      repair_depth_frame(m, params, {}, conf, p, previous);
      // From the third frame: the second is the first with a temporal term (a start, not a jump).
      if (f >= 2) largest_step = std::max(largest_step, std::abs(p[1].z() - previous[1].z()));
      previous = p;
    }
    last = previous;
  };
  double step = 0.0, step_old = 0.0;
  std::vector<Vec3> last, last_old;
  sweep({}, step, last);
  sweep({.full_depth_evidence = 0.0}, step_old, last_old);
  std::printf("[depth] 0.4 m bone calibrated 0.5 m, depth -15 -> +15 cm over 160 frames: largest repaired depth "
              "step %.1f mm (full_depth_evidence 0: %.1f mm)\n", 1000 * step, 1000 * step_old);
  EXPECT_LT(step, 0.01);
  EXPECT_GT(step_old, 0.15);  // the jump of the length's part from -D to +D
  // At the end, deeper than measured (the length pulls) but not as deep as the length asks for.
  EXPECT_GT(last[1].z(), 0.16);
  EXPECT_LT(last[1].z(), std::sqrt(0.25 - last[1].y() * last[1].y()));
}

TEST(DepthRepair, DepthFromVoteIsContinuousAndSaturates) {
  EXPECT_DOUBLE_EQ(depth_from_vote(0.05, 0.1, 0.4), 0.1);
  EXPECT_DOUBLE_EQ(depth_from_vote(-0.05, 0.1, 0.4), -0.1);
  EXPECT_DOUBLE_EQ(depth_from_vote(-0.039, 0.1, 0.4), -0.0975);
  EXPECT_DOUBLE_EQ(depth_from_vote(0.02, 0.1, 0.4), 0.05);
  EXPECT_DOUBLE_EQ(depth_from_vote(0.0, 0.1, 0.4), 0.0);
  EXPECT_DOUBLE_EQ(depth_from_vote(-1e-9, 0.1, 0.0), -0.1);  // evidence 0: the side alone
  // A vote that is not finite (a point missing in the previous frame) counts as the measurement.
  const Vec3 o = orthographic_depth_offset(Vec3(0.0, -0.4, -0.05), Vec3::UnitZ(), 0.5, std::nan(""), 0.4);
  EXPECT_TRUE(o.allFinite());
  EXPECT_LT(o.z(), 0.0);
}

TEST(DepthRepair, ValidateRejectsABadAxis) {
  EXPECT_TRUE(DepthRepairParams{}.validate().ok());
  EXPECT_EQ(DepthRepairParams{.depth_axis = Vec3(0.0, 0.0, 2.0)}.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(DepthRepairParams{.min_confidence = -1.0}.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(DepthRepairParams{.temporal_weight = -0.1}.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(DepthRepairParams{.full_depth_evidence = -0.1}.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(DepthRepairParams{.full_ray_evidence = std::nan("")}.validate().error().code, ErrorCode::InvalidArgument);
  // A temporal weight at or above the evidence needed would latch a depth on its side.
  EXPECT_EQ(DepthRepairParams{.temporal_weight = 0.8}.validate().error().code, ErrorCode::InvalidArgument);
  const DepthRepairParams ray_latches{.temporal_weight = 0.3, .full_depth_evidence = 0.0, .full_ray_evidence = 0.3};
  EXPECT_EQ(ray_latches.validate().error().code, ErrorCode::InvalidArgument);
  const DepthRepairParams hard_rules{.temporal_weight = 0.5, .full_depth_evidence = 0.0, .full_ray_evidence = 0.0};
  EXPECT_TRUE(hard_rules.validate().ok());
}

}  // namespace
}  // namespace keyrig::filter
