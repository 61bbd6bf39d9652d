// The whole-clip filter stages give the same result on any thread count (bit for bit), the
// in-place depth and ground functions equal their copying forms, and the nth_element quantiles of
// the bone-length calibration equal the sorted-order ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/filter/bone_lengths.hpp"
#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/filter/ground.hpp"
#include "keyrig/filter/rotation_filter.hpp"
#include "keyrig/filter/zero_phase.hpp"
#include "keyrig/keypoints/layouts.hpp"
#include "keyrig/keypoints/point_tree.hpp"

namespace keyrig {
namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// A noisy H36M-17 clip: a standing figure with random wobble, some points missing. Seeded.
keypoints::KeypointClip noisy_h36m(int frames, unsigned seed) {
  keypoints::KeypointClip c;
  c.layout = "h36m17";
  for (std::string_view n : keypoints::layout_names(keypoints::Layout::H36M17)) c.names.emplace_back(n);
  const auto np = static_cast<size_t>(c.point_count());
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<math::Vec3> base(np);
  for (size_t k = 0; k < np; ++k) base[k] = math::Vec3(0.1 * std::sin(double(k)), 0.1 * double(k), 0.05 * std::cos(double(k)));
  for (int f = 0; f < frames; ++f) {
    c.times_s.push_back(f / 30.0);
    for (size_t k = 0; k < np; ++k) {
      const double t = f / 30.0;
      c.positions.push_back(base[k] + math::Vec3(0.2 * std::sin(t + double(k)), 0.05 * std::sin(2 * t), 0.1 * std::cos(t)) +
                            math::Vec3(noise(rng), noise(rng), noise(rng)));
      c.confidence.push_back(u(rng) < 0.05 ? 0.1f : 1.0f);
    }
  }
  return c;
}

TEST(ParallelStages, ZeroPhaseSmoothingIsTheSameOnAnyThreadCount) {
  const keypoints::KeypointClip clip = noisy_h36m(3000, 1);
  keypoints::KeypointClip one = clip;
  ASSERT_TRUE(filter::smooth_clip_zero_phase(one, {}));
  EXPECT_FALSE(same_bits(one.positions, clip.positions));  // it filtered something
  for (int threads : {2, 5, 0}) {
    keypoints::KeypointClip many = clip;
    filter::ZeroPhaseParams p;
    p.threads = threads;
    ASSERT_TRUE(filter::smooth_clip_zero_phase(many, p));
    EXPECT_TRUE(same_bits(one.positions, many.positions)) << "threads " << threads;
  }
}

TEST(ParallelStages, FiltfiltWithScratchEqualsTheAllocatingCall) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> scratch;
  for (size_t len : {2u, 5u, 100u, 1000u}) {
    std::vector<double> a(len);
    for (double& v : a) v = n(rng);
    std::vector<double> b = a;
    filter::filtfilt_lowpass(a, 4.0, 30.0);
    filter::filtfilt_lowpass(b, 4.0, 30.0, scratch);  // scratch reused across lengths
    EXPECT_TRUE(same_bits(a, b)) << len;
  }
}

TEST(ParallelStages, RotationSmoothingIsTheSameOnAnyThreadCount) {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(skel);
  std::vector<int> joints;
  for (int j = 0; j < skel->joint_count(); ++j) joints.push_back(j);
  const size_t frames = 2000;
  std::vector<double> times;
  std::vector<math::Quat> rotations;
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.05);
  for (size_t f = 0; f < frames; ++f) {
    times.push_back(static_cast<double>(f) / 60.0);
    for (size_t k = 0; k < joints.size(); ++k) {
      const double a = 0.8 * std::sin(0.01 * static_cast<double>(f * (k + 1))) + n(rng);
      math::Quat q(Eigen::AngleAxisd(a, math::Vec3(1.0, 0.3 * static_cast<double>(k), 0.2).normalized()));
      if ((f + k) % 7 == 0) q.coeffs() = -q.coeffs();  // sign flips for the continuity step
      rotations.push_back(q);
    }
  }
  std::vector<math::Quat> one = rotations;
  ASSERT_TRUE(filter::smooth_rotations_zero_phase(*skel, joints, times, one, {}));
  EXPECT_FALSE(same_bits(one, rotations));
  for (int threads : {2, 4, 0}) {
    std::vector<math::Quat> many = rotations;
    filter::RotationFilterParams p;
    p.threads = threads;
    ASSERT_TRUE(filter::smooth_rotations_zero_phase(*skel, joints, times, many, p));
    EXPECT_TRUE(same_bits(one, many)) << "threads " << threads;
  }
}

// The definition: sort, then interpolate between neighbouring order statistics.
double sorted_quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  const double t = pos - static_cast<double>(lo);
  return v[lo] * (1.0 - t) + v[hi] * t;
}

TEST(ParallelStages, BoneLengthsEqualTheSortedOrderDefinitionOnAnyThreadCount) {
  const keypoints::KeypointClip clip = noisy_h36m(1001, 2);
  const auto bones = keypoints::point_tree_bones(keypoints::layout_point_parents(keypoints::Layout::H36M17));
  for (double q : {0.5, 0.6, 0.0, 1.0, 0.37}) {
    filter::BoneLengthParams p;
    p.quantile = q;
    const filter::BoneLengths one = filter::calibrate_bone_lengths(clip, bones, p);
    ASSERT_EQ(one.length_m.size(), bones.size());
    for (size_t i = 0; i < bones.size(); ++i) {
      // The oracle, as the calibration is documented.
      std::vector<double> l;
      const auto [a, b] = bones[i];
      for (int f = 0; f < clip.frame_count(); ++f)
        if (clip.conf(f, a) >= p.min_confidence && clip.conf(f, b) >= p.min_confidence)
          l.push_back((clip.position(f, b) - clip.position(f, a)).norm());
      const double median = sorted_quantile(l, 0.5);
      std::vector<double> dev;
      for (double x : l) dev.push_back(std::abs(x - median));
      const double limit = p.mad_k * 1.4826 * sorted_quantile(dev, 0.5);
      std::erase_if(l, [&](double x) { return std::abs(x - median) > limit; });
      EXPECT_EQ(one.length_m[i], sorted_quantile(l, q)) << "bone " << i << ", quantile " << q;
      EXPECT_EQ(one.samples[i], static_cast<int>(l.size()));
    }
    for (int threads : {2, 3, 0}) {
      p.threads = threads;
      const filter::BoneLengths many = filter::calibrate_bone_lengths(clip, bones, p);
      EXPECT_TRUE(same_bits(one.length_m, many.length_m)) << "threads " << threads;
      EXPECT_EQ(one.samples, many.samples);
    }
  }
}

TEST(ParallelStages, InPlaceDepthRepairAndLevellingEqualTheCopyingForms) {
  keypoints::KeypointClip clip = noisy_h36m(600, 4);
  const std::vector<int> parents = keypoints::layout_point_parents(keypoints::Layout::H36M17);
  auto copied = filter::repair_depth(clip, parents);
  ASSERT_TRUE(copied);
  keypoints::KeypointClip in_place = clip;
  ASSERT_TRUE(filter::repair_depth_in_place(in_place, parents));
  EXPECT_TRUE(same_bits(copied->positions, in_place.positions));
  EXPECT_FALSE(same_bits(clip.positions, in_place.positions));
  filter::Ground g;
  g.normal = math::Vec3(0.1, 1.0, -0.05).normalized();
  g.height_m = 0.02;
  g.tilt_fitted = true;
  const keypoints::KeypointClip levelled = filter::level_ground(in_place, g);
  filter::level_ground_in_place(in_place, g);
  EXPECT_TRUE(same_bits(levelled.positions, in_place.positions));
  // A bad tree leaves the clip as it was.
  keypoints::KeypointClip untouched = clip;
  EXPECT_FALSE(filter::repair_depth_in_place(untouched, {-1, 0}));
  EXPECT_TRUE(same_bits(untouched.positions, clip.positions));
}

TEST(ParallelStages, NegativeThreadCountsAreRejected) {
  filter::ZeroPhaseParams z;
  z.threads = -1;
  EXPECT_FALSE(z.validate());
  filter::RotationFilterParams r;
  r.threads = -1;
  EXPECT_FALSE(r.validate());
  filter::BoneLengthParams b;
  b.threads = -1;
  EXPECT_FALSE(b.validate());
}

}  // namespace
}  // namespace keyrig
