// filter/balance.hpp: the direction from the feet to the centre of mass of a subject standing on
// straight legs, and the floor fit's use of it (filter/ground.hpp).
#include "keyrig/filter/balance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "keyrig/filter/ground.hpp"
#include "keyrig/keypoints/layouts.hpp"

namespace keyrig {
namespace {

using keypoints::KeypointClip;
using math::Vec3;

constexpr double kDeg = std::numbers::pi / 180.0;

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

// One frame of a subject standing upright at the origin, facing +Z (its left at +X), Human3.6M-17
// or MediaPipe-33 names; points the layout has but this leaves out get confidence 0.
KeypointClip standing(keypoints::Layout layout, int frames = 1) {
  KeypointClip c;
  c.layout = std::string(keypoints::layout_id(layout));
  c.names = keypoints::layout_name_strings(layout);
  const std::pair<const char*, Vec3> body[] = {
      {"pelvis", {0.0, 0.95, 0.0}},          {"left_hip", {0.1, 0.95, 0.0}},
      {"right_hip", {-0.1, 0.95, 0.0}},      {"left_knee", {0.1, 0.52, 0.02}},
      {"right_knee", {-0.1, 0.52, 0.02}},    {"left_ankle", {0.1, 0.08, -0.03}},
      {"right_ankle", {-0.1, 0.08, -0.03}},  {"left_heel", {0.1, 0.02, -0.08}},
      {"right_heel", {-0.1, 0.02, -0.08}},   {"left_foot_index", {0.12, 0.02, 0.14}},
      {"right_foot_index", {-0.12, 0.02, 0.14}}, {"spine", {0.0, 1.15, 0.0}},
      {"thorax", {0.0, 1.4, 0.0}},           {"neck", {0.0, 1.5, 0.0}},
      {"head_top", {0.0, 1.72, 0.02}},       {"left_ear", {0.08, 1.62, 0.0}},
      {"right_ear", {-0.08, 1.62, 0.0}},     {"nose", {0.0, 1.6, 0.1}},
      {"left_shoulder", {0.18, 1.42, 0.0}},  {"right_shoulder", {-0.18, 1.42, 0.0}},
      {"left_elbow", {0.2, 1.12, 0.0}},      {"right_elbow", {-0.2, 1.12, 0.0}},
      {"left_wrist", {0.21, 0.85, 0.03}},    {"right_wrist", {-0.21, 0.85, 0.03}}};
  for (int f = 0; f < frames; ++f) {
    c.times_s.push_back(f / 30.0);
    for (const std::string& name : c.names) {
      Vec3 x = Vec3::Zero();
      float conf = 0.0F;
      for (const auto& [n, p] : body)
        if (name == n) {
          x = p;
          conf = 1.0F;
        }
      c.positions.push_back(x);
      c.confidence.push_back(conf);
    }
  }
  return c;
}

Vec3 direction(const KeypointClip& c) { return filter::balance_directions(c).front(); }

void set(KeypointClip& c, const char* name, const Vec3& p) { c.positions[static_cast<size_t>(c.find(name))] = p; }

TEST(Balance, AnUprightSubjectBalancesAlongUpOnEitherLayout) {
  for (const keypoints::Layout layout : {keypoints::Layout::H36M17, keypoints::Layout::MediaPipe33}) {
    const Vec3 up = direction(standing(layout));
    ASSERT_TRUE(up.allFinite()) << keypoints::layout_id(layout);
    EXPECT_NEAR(up.norm(), 1.0, 1e-12);
    EXPECT_LT(angle_deg(up, Vec3::UnitY()), 3.0) << keypoints::layout_id(layout);
    EXPECT_NEAR(up.x(), 0.0, 1e-12);  // left/right symmetric body
  }
}

// The direction turns with the camera, by a rotation that is not its own transpose.
TEST(Balance, TurnsWithTheCamera) {
  const math::Quat turn = math::Quat(Eigen::AngleAxisd(10.0 * kDeg, Vec3::UnitX())) *
                          math::Quat(Eigen::AngleAxisd(6.0 * kDeg, Vec3::UnitZ()));
  for (const keypoints::Layout layout : {keypoints::Layout::H36M17, keypoints::Layout::MediaPipe33}) {
    const KeypointClip upright = standing(layout);
    KeypointClip seen = upright;
    for (Vec3& p : seen.positions) p = turn * p;
    const Vec3 a = direction(upright), b = direction(seen);
    ASSERT_TRUE(a.allFinite() && b.allFinite());
    EXPECT_LT((b - turn * a).norm(), 1e-9) << keypoints::layout_id(layout);
    EXPECT_GT(angle_deg(b, Vec3::UnitY()), 9.0);
  }
}

// Its centre of mass moves with the body: leaning the upper body forward moves it forward.
TEST(Balance, FollowsTheCentreOfMass) {
  KeypointClip c = standing(keypoints::Layout::H36M17);
  const Vec3 before = direction(c);
  for (const char* name : {"spine", "thorax", "neck", "head_top", "left_shoulder", "right_shoulder", "left_elbow",
                           "right_elbow", "left_wrist", "right_wrist"})
    c.positions[static_cast<size_t>(c.find(name))] += Vec3(0.0, 0.0, 0.1);
  const Vec3 after = direction(c);
  ASSERT_TRUE(after.allFinite());
  EXPECT_GT(after.z(), before.z() + 0.02);
}

TEST(Balance, OnlyStraightLegsHangingAlongItShowABalance) {
  {  // a knee bent 45°
    KeypointClip c = standing(keypoints::Layout::H36M17);
    set(c, "left_ankle", Vec3(0.1, 0.52 - 0.44 * std::cos(45 * kDeg), 0.02 - 0.44 * std::sin(45 * kDeg)));
    EXPECT_FALSE(direction(c).allFinite());
  }
  {  // seated on the floor, legs stretched out in front: straight, but not under the body
    KeypointClip c = standing(keypoints::Layout::H36M17);
    for (const char* side : {"left_", "right_"}) {
      const double x = side[0] == 'l' ? 0.1 : -0.1;
      set(c, (std::string(side) + "knee").c_str(), Vec3(x, 0.95, 0.43));
      set(c, (std::string(side) + "ankle").c_str(), Vec3(x, 0.95, 0.87));
    }
    EXPECT_FALSE(direction(c).allFinite());
  }
  {  // a knee not seen
    KeypointClip c = standing(keypoints::Layout::H36M17);
    c.confidence[static_cast<size_t>(c.find("right_knee"))] = 0.1F;
    EXPECT_FALSE(direction(c).allFinite());
  }
  {  // arms not seen: left out of the centre of mass, still a balance
    KeypointClip c = standing(keypoints::Layout::H36M17);
    for (const char* name : {"left_wrist", "right_wrist", "left_elbow"})
      c.confidence[static_cast<size_t>(c.find(name))] = 0.0F;
    EXPECT_TRUE(direction(c).allFinite());
  }
  {  // a layout without legs
    KeypointClip c;
    c.names = {"nose", "left_shoulder", "right_shoulder"};
    c.times_s = {0.0};
    c.positions.assign(3, Vec3::Zero());
    c.confidence.assign(3, 1.0F);
    EXPECT_FALSE(direction(c).allFinite());
  }
}

// A subject who stands still under a pitched camera: its feet cover no area, so the floor fit
// alone keeps level; with the balance, it finds the pitch (as it finds it on the upright subject
// plus the camera's turn).
TEST(Balance, LevelsTheFloorUnderASubjectWhoStands) {
  KeypointClip upright = standing(keypoints::Layout::MediaPipe33, 60);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.005);
  for (Vec3& p : upright.positions) p += Vec3(noise(rng), noise(rng), noise(rng));
  const math::Quat pitch(Eigen::AngleAxisd(10.0 * kDeg, Vec3::UnitX()));
  KeypointClip seen = upright;
  for (Vec3& p : seen.positions) p = pitch * p;
  const std::vector<int> feet = filter::layout_foot_points(seen);
  const filter::Ground without = filter::estimate_ground(seen, feet);
  const filter::Ground level = filter::estimate_ground(upright, feet, {}, filter::balance_directions(upright));
  const filter::Ground with = filter::estimate_ground(seen, feet, {}, filter::balance_directions(seen));
  EXPECT_LT(angle_deg(without.normal, Vec3::UnitY()), 0.5);
  EXPECT_EQ(without.balance_frames, 0);
  EXPECT_GE(with.balance_frames, 55);
  EXPECT_TRUE(with.tilt_fitted);
  // The upright body's own balance reads 0.8°, inside the 1° not believed: level stays level,
  // and the pitched floor is found to within that.
  EXPECT_LT(angle_deg(level.normal, Vec3::UnitY()), 1e-6);
  EXPECT_LT(angle_deg(with.normal, pitch * Vec3::UnitY()), 1.0);
  EXPECT_GT(angle_deg(with.normal, Vec3::UnitY()), 8.0);
  // Level applied, the subject stands upright again (its balance as on the upright clip).
  const KeypointClip levelled = filter::level_ground(seen, with);
  EXPECT_LT(angle_deg(filter::balance_directions(levelled).front(), Vec3::UnitY()), 1.5);
  EXPECT_EQ(level.balance_frames, with.balance_frames);
}

}  // namespace
}  // namespace keyrig
