#include "keyrig/filter/root_from_feet.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "keyrig/demo/synthetic_clip.hpp"
#include "support/cmu_walk.hpp"

namespace keyrig::filter {
namespace {

using keypoints::KeypointClip;
using math::Vec3;

KeypointClip walk_on_its_floor() {
  KeypointClip c = test::cmu_walk_h36m();
  // On its floor (y = 0), as after the pipeline's levelling: the ankles' 5th percentile.
  std::vector<double> ankle;
  for (int f = 0; f < c.frame_count(); ++f)
    for (const char* name : {"left_ankle", "right_ankle"}) ankle.push_back(c.position(f, c.find(name)).y());
  std::nth_element(ankle.begin(), ankle.begin() + static_cast<long>(ankle.size() / 20), ankle.end());
  for (Vec3& p : c.positions) p.y() -= ankle[ankle.size() / 20];
  return c;
}

// The clip with its pelvis held at the first frame's place across the floor (x, z), as a
// root-relative lifter gives it; the pelvis height is kept.
KeypointClip on_the_spot(const KeypointClip& clip) {
  KeypointClip out = clip;
  const int pelvis = clip.find("pelvis");
  const Vec3 start = clip.position(0, pelvis);
  for (int f = 0; f < clip.frame_count(); ++f) {
    Vec3 shift = start - clip.position(f, pelvis);
    shift.y() = 0.0;
    for (int p = 0; p < clip.point_count(); ++p)
      out.positions[static_cast<size_t>(f * clip.point_count() + p)] += shift;
  }
  return out;
}

// FixedRootWatch over the whole clip: whether the centre stayed in place throughout.
bool has_fixed_root(const KeypointClip& clip) {
  FixedRootWatch watch(clip.names);
  const size_t n = static_cast<size_t>(clip.point_count());
  bool fixed = true;
  for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f)
    fixed = watch.observe(std::span(clip.positions).subspan(f * n, n), std::span(clip.confidence).subspan(f * n, n));
  return fixed;
}

TEST(RootFromFeet, FixedRootIsDetected) {
  const KeypointClip walk = walk_on_its_floor();
  EXPECT_FALSE(has_fixed_root(walk));
  KeypointClip fixed = on_the_spot(walk);
  // Fully fixed, as video2bvh's output (the pelvis exactly in place).
  const int pelvis = fixed.find("pelvis");
  for (int f = 0; f < fixed.frame_count(); ++f) {
    const Vec3 d = fixed.position(0, pelvis) - fixed.position(f, pelvis);
    for (int p = 0; p < fixed.point_count(); ++p) fixed.positions[static_cast<size_t>(f * fixed.point_count() + p)] += d;
  }
  EXPECT_TRUE(has_fixed_root(fixed));
  // MediaPipe world landmarks: the hips' midpoint at the origin.
  KeypointClip mp = demo::synthesize_mediapipe_clip({.duration_s = 2.0});
  EXPECT_FALSE(has_fixed_root(mp));  // the demo squats: its hips move
  const int l = mp.find("left_hip"), r = mp.find("right_hip");
  for (int f = 0; f < mp.frame_count(); ++f) {
    const Vec3 c = 0.5 * (mp.position(f, l) + mp.position(f, r));
    for (int p = 0; p < mp.point_count(); ++p) mp.positions[static_cast<size_t>(f * mp.point_count() + p)] -= c;
  }
  EXPECT_TRUE(has_fixed_root(mp));
  // held(): Full while the centre's height stays too, Across once only its height moves, None once
  // it moves across the floor.
  FixedRootWatch watch(mp.names);
  const size_t n = static_cast<size_t>(mp.point_count());
  std::vector<Vec3> frame(mp.positions.begin(), mp.positions.begin() + static_cast<std::ptrdiff_t>(n));
  const std::span<const float> conf(mp.confidence.data(), n);
  EXPECT_EQ(watch.held(), HeldCentre::Full);  // nothing seen yet
  watch.observe(frame, conf);
  EXPECT_EQ(watch.held(), HeldCentre::Full);
  for (Vec3& p : frame) p.y() += 0.02;
  watch.observe(frame, conf);
  EXPECT_EQ(watch.held(), HeldCentre::Across);
  for (Vec3& p : frame) p.y() -= 0.02;
  watch.observe(frame, conf);
  EXPECT_EQ(watch.held(), HeldCentre::Across);  // stays
  for (Vec3& p : frame) p.x() += 0.02;
  watch.observe(frame, conf);
  EXPECT_EQ(watch.held(), HeldCentre::None);
}

// CMU 02_01 walked on the spot (the pelvis held in place across the floor): the feet put the walk
// back. Compared with the true pelvis path: its length, and where the walk ends.
TEST(RootFromFeet, PutsAWalkOnTheSpotBackOnItsPath) {
  const KeypointClip walk = walk_on_its_floor();
  KeypointClip moved = on_the_spot(walk);
  ASSERT_TRUE(add_root_from_feet(moved).ok());
  const int pelvis = walk.find("pelvis");
  double true_length = 0.0, length = 0.0, worst = 0.0;
  for (int f = 1; f < walk.frame_count(); ++f) {
    Vec3 a = walk.position(f, pelvis) - walk.position(f - 1, pelvis), b = moved.position(f, pelvis) - moved.position(f - 1, pelvis);
    a.y() = b.y() = 0.0;
    true_length += a.norm();
    length += b.norm();
    Vec3 e = (moved.position(f, pelvis) - moved.position(0, pelvis)) - (walk.position(f, pelvis) - walk.position(0, pelvis));
    e.y() = 0.0;
    worst = std::max(worst, e.norm());
  }
  std::printf("[root] CMU 02_01 on the spot: pelvis path %.2f m (true %.2f m), largest distance from the true path %.3f m\n",
              length, true_length, worst);
  // Ankle points only (Human3.6M-17): in late stance the ankle rolls forward over the foot, and the
  // noise gate takes a little of each start, so the walk comes back 20 % short (heel and toe
  // points, as MediaPipe has, would take over in late stance).
  EXPECT_NEAR(length, true_length, 0.25 * true_length);
  EXPECT_LT(worst, 0.25 * true_length);
  // Without the foot points' speed term a swing foot coming down at 3-4 m/s counts as standing.
  KeypointClip no_speed = on_the_spot(walk);
  ASSERT_TRUE(add_root_from_feet(no_speed, {.speed_sigma_mps = 1e6}).ok());
  const int last = walk.frame_count() - 1;
  Vec3 end = no_speed.position(last, pelvis) - no_speed.position(0, pelvis), true_end = walk.position(last, pelvis) - walk.position(0, pelvis);
  end.y() = true_end.y() = 0.0;
  std::printf("[root]   without the speed term: the walk ends %.2f m from its start (true %.2f m)\n", end.norm(), true_end.norm());
  EXPECT_LT(end.norm(), 0.8 * true_end.norm());
}

// The same walk held in place in 3D and seen by a camera pitched by θ (its floor rises by tan θ
// per metre along the walk): the floor's slope is estimated from the feet and the steps rise
// along it, so the pelvis follows its true (tilted) path up or down as well as across (horizontal
// steps: a slope of 0). Measured: −0.015 / −0.169 / +0.140 per metre for 0 / +10° / −10° streamed,
// −0.018 / −0.169 / +0.133 offline (true +0.013 / −0.163 / +0.190).
TEST(RootFromFeet, StepsRiseAlongAPitchedFloor) {
  const KeypointClip walk = walk_on_its_floor();
  const int pelvis = walk.find("pelvis"), last = walk.frame_count() - 1;
  KeypointClip fixed = walk;  // the pelvis held in 3D
  for (int f = 0; f < walk.frame_count(); ++f) {
    const Vec3 d = walk.position(0, pelvis) - walk.position(f, pelvis);
    for (int p = 0; p < walk.point_count(); ++p) fixed.positions[static_cast<size_t>(f * walk.point_count() + p)] += d;
  }
  const Vec3 along = walk.position(last, pelvis) - walk.position(0, pelvis);
  for (const double degrees : {0.0, 10.0, -10.0}) {
    const math::Quat pitch(Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, Vec3::UnitX()));
    KeypointClip seen = fixed;
    for (Vec3& p : seen.positions) p = pitch * p;
    const Vec3 true_end = pitch * along;  // where the pelvis really went, in the camera's frame
    // The slope the steps use, from a stream of the frames.
    RootFromFeet root(seen.names);
    KeypointClip streamed = seen;
    const size_t n = static_cast<size_t>(seen.point_count());
    for (size_t f = 0; f < static_cast<size_t>(seen.frame_count()); ++f)
      root.push(f > 0 ? seen.times_s[f] - seen.times_s[f - 1] : 0.0, std::span(streamed.positions).subspan(f * n, n),
                std::span<const float>(seen.confidence).subspan(f * n, n), HeldCentre::Full);
    const Eigen::Vector2d heading = Eigen::Vector2d(true_end.x(), true_end.z()).normalized();
    const double slope = root.floor_slope().dot(heading), true_slope = true_end.y() / std::hypot(true_end.x(), true_end.z());
    // Offline (both passes): the moved pelvis's path, rise over run, against the true one.
    KeypointClip moved = seen;
    ASSERT_TRUE(add_root_from_feet(moved).ok());
    const Vec3 moved_end = moved.position(last, pelvis) - moved.position(0, pelvis);
    const double path_slope = moved_end.y() / std::hypot(moved_end.x(), moved_end.z());
    std::printf("[root] CMU 02_01 held in 3D, camera pitched %+.0f deg: floor slope %+.3f per metre along the walk "
                "streamed, %+.3f offline (true %+.3f)\n", degrees, slope, path_slope, true_slope);
    EXPECT_NEAR(slope, true_slope, 0.06);
    EXPECT_NEAR(path_slope, true_slope, 0.06);
  }
}

// The built-in MediaPipe motion (it squats; heels and toes planted on y = 0) as MediaPipe gives
// it, hips at the origin: held in 3D, its height comes from the feet (HeldCentre::Full), so the
// lowest foot point stays where it stood and the hips go down in the squat again. Held across
// the floor only (the height the source's own), the feet rise towards the hips instead.
TEST(RootFromFeet, AHeldSquatKeepsItsFeetOnTheFloor) {
  const KeypointClip made = demo::synthesize_mediapipe_clip({.duration_s = 10.0, .fps = 30.0});
  KeypointClip held = made;
  const int l = made.find("left_hip"), r = made.find("right_hip");
  auto hips = [&](const KeypointClip& c, int f) { return Vec3(0.5 * (c.position(f, l) + c.position(f, r))); };
  for (int f = 0; f < made.frame_count(); ++f) {
    const Vec3 c = hips(made, f);
    for (int p = 0; p < made.point_count(); ++p) held.positions[static_cast<size_t>(f * made.point_count() + p)] -= c;
  }
  EXPECT_TRUE(has_fixed_root(held));
  const std::vector<int> feet = {made.find("left_heel"), made.find("right_heel"), made.find("left_foot_index"),
                                 made.find("right_foot_index")};
  auto lowest = [&](const KeypointClip& c, int f) {
    double y = 1e9;
    for (int p : feet) y = std::min(y, c.position(f, p).y());
    return y;
  };
  for (const HeldCentre how : {HeldCentre::Full, HeldCentre::Across}) {
    KeypointClip moved = held;
    ASSERT_TRUE(add_root_from_feet(moved, {}, false, 1.0, how).ok());
    double feet_off = 0.0, hips_off = 0.0, squat = 0.0;
    for (int f = 0; f < made.frame_count(); ++f) {
      feet_off = std::max(feet_off, std::abs(lowest(moved, f) - lowest(moved, 0)));
      const double true_drop = hips(made, f).y() - hips(made, 0).y();
      squat = std::max(squat, -true_drop);
      hips_off = std::max(hips_off, std::abs((hips(moved, f).y() - hips(moved, 0).y()) - true_drop));
    }
    std::printf("[root] MediaPipe motion, hips at the origin, held %s: the feet leave their height by up to %.3f m, the "
                "hips their true height change by up to %.3f m (squat %.3f m)\n",
                how == HeldCentre::Full ? "in 3D" : "across", feet_off, hips_off, squat);
    if (how == HeldCentre::Full) {
      EXPECT_LT(feet_off, 0.005);
      EXPECT_LT(hips_off, 0.01);
    } else {
      EXPECT_GT(feet_off, 0.5 * squat);
    }
  }
}

// A clip that moves its root itself is left alone (FixedRootWatch), and `always` forces it.
TEST(RootFromFeet, LeavesASourceWithRootMotionAlone) {
  const KeypointClip walk = walk_on_its_floor();
  KeypointClip same = walk;
  ASSERT_TRUE(add_root_from_feet(same).ok());
  EXPECT_EQ(same.positions, walk.positions);
  KeypointClip forced = walk;
  ASSERT_TRUE(add_root_from_feet(forced, {}, /*always=*/true).ok());
  EXPECT_NE(forced.positions, walk.positions);
  FixedRootWatch watch(walk.names);
  const size_t n = static_cast<size_t>(walk.point_count());
  int fixed_frames = 0;
  for (size_t f = 0; f < static_cast<size_t>(walk.frame_count()); ++f)
    fixed_frames += watch.observe(std::span(walk.positions).subspan(f * n, n), std::span(walk.confidence).subspan(f * n, n));
  EXPECT_LT(fixed_frames, 5);  // walking at 1.2 m/s, 120 fps: 1 cm in one frame
  // Layouts without feet on both sides are left alone.
  RootFromFeet no_feet({"pelvis", "left_ankle"});
  EXPECT_FALSE(no_feet.usable());
  EXPECT_FALSE(RootFromFeetParams{.speed_sigma_mps = 0.0}.validate().ok());
  EXPECT_FALSE(RootFromFeetParams{.min_speed_mps = -1.0}.validate().ok());
  EXPECT_FALSE(RootFromFeetParams{.smoothing_s = std::nan("")}.validate().ok());
}

}  // namespace
}  // namespace keyrig::filter
