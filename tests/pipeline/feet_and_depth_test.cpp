// End-to-end measurements of issue 4 (part 2) on real mocap: the CMU walk 02_01 as Human3.6M-17
// keypoints (the clean reference), corrupted the way a monocular tracker corrupts it, posed onto
// CesiumMan. The numbers printed here are the ones in docs/feet-and-depth.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/eval/motion_metrics.hpp"
#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/filter/foot_lock.hpp"
#include "keyrig/filter/ground.hpp"
#include "keyrig/filter/joint_limits.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/keypoints/point_tree.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/pipeline/skeleton_source.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "support/cmu_walk.hpp"
#include "support/data_dir.hpp"

namespace keyrig {
namespace {

using keypoints::HumanBone;
using keypoints::KeypointClip;
using math::Vec3;

using test::cmu_walk_h36m;

const std::vector<int>& h36m_parents() {
  static const std::vector<int> p = keypoints::layout_point_parents(keypoints::Layout::H36M17);
  return p;
}

// Monocular corruption: depth (keyrig Z) about the pelvis scaled by `scale`, then Gaussian noise
// of `depth_sigma_m` on depth and `sigma_m` on every coordinate. Seeded.
KeypointClip corrupt(const KeypointClip& clean, double scale, double depth_sigma_m, double sigma_m, unsigned seed) {
  KeypointClip c = *filter::scale_depth(clean, h36m_parents(), scale);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (Vec3& p : c.positions) p += Vec3(sigma_m * n(rng), sigma_m * n(rng), sigma_m * n(rng) + depth_sigma_m * n(rng));
  return c;
}

std::vector<std::pair<int, int>> h36m_bones() { return keypoints::point_tree_bones(h36m_parents()); }

// Rig joint world positions per frame of a solved clip.
std::vector<std::vector<Vec3>> rig_positions(const skeleton::Skeleton& rig, const solve::SolvedClip& s) {
  std::vector<std::vector<Vec3>> out;
  skeleton::Pose pose;
  for (size_t f = 0; f < s.times_s.size(); ++f) {
    solve::pose_at(rig, s, static_cast<int>(f), pose);
    out.push_back(skeleton::joint_positions(rig, pose));
  }
  return out;
}

// The rig's two foot joints (left, right) as a two-point keypoint clip, for eval::foot_skating.
KeypointClip rig_feet(const skeleton::Skeleton& rig, const pipeline::PoseResult& r) {
  KeypointClip c;
  c.names = {"left_foot", "right_foot"};
  c.times_s = r.solved.times_s;
  const int lf = r.map.match[HumanBone::LeftFoot], rf = r.map.match[HumanBone::RightFoot];
  for (const auto& p : rig_positions(rig, r.solved)) {
    c.positions.push_back(p[static_cast<size_t>(lf)]);
    c.positions.push_back(p[static_cast<size_t>(rf)]);
    c.confidence.push_back(1.0f);
    c.confidence.push_back(1.0f);
  }
  return c;
}

struct SkatingResult {
  double mean_m = 0, max_m = 0;
};
// `from_frame` > 0: only the contact segments that begin at or after that frame (a stream's
// start-up, while its running estimates settle, is left out).
SkatingResult skating(const KeypointClip& feet, const KeypointClip& clean, int from_frame = 0) {
  SkatingResult out;
  int n = 0;
  for (const auto& [foot, ankle] : {std::pair{0, "left_ankle"}, std::pair{1, "right_ankle"}}) {
    const std::vector<bool> all = eval::contact_frames(clean, clean.find(ankle));
    std::vector<bool> contact = all;
    bool early = false;  // inside a segment that began before from_frame
    for (size_t f = 0; f < all.size(); ++f) {
      if (all[f] && (f == 0 || !all[f - 1])) early = static_cast<int>(f) < from_frame;
      if (early) contact[f] = false;
    }
    auto s = eval::foot_skating(feet, foot, contact);
    EXPECT_TRUE(s.ok());
    EXPECT_GT(s->mean_drift.count, 1) << "the walk must have contact segments";
    out.mean_m += s->mean_drift.value;
    out.max_m = std::max(out.max_m, s->max_drift);
    ++n;
  }
  out.mean_m /= n;
  return out;
}

// Release smoothness: the largest per-frame step of a foot from 2 frames before to 8 frames after
// each release of its lock (metres per frame), for the locked result and for the free solve over
// the same frames. A pop shows as a locked step well above the free one.
struct ReleaseSteps {
  double locked_m = 0, free_m = 0;
  int releases = 0;
};
ReleaseSteps release_steps(const KeypointClip& locked, const KeypointClip& free_feet,
                           const std::vector<std::vector<bool>>& contact) {
  ReleaseSteps out;
  for (int foot = 0; foot < 2; ++foot) {
    const std::vector<bool>& c = contact[static_cast<size_t>(foot)];
    for (int f = 1; f < locked.frame_count(); ++f) {
      if (!(c[static_cast<size_t>(f - 1)] && !c[static_cast<size_t>(f)])) continue;
      ++out.releases;
      for (int g = std::max(1, f - 2); g < std::min(locked.frame_count(), f + 9); ++g) {
        out.locked_m = std::max(out.locked_m, (locked.position(g, foot) - locked.position(g - 1, foot)).norm());
        out.free_m = std::max(out.free_m, (free_feet.position(g, foot) - free_feet.position(g - 1, foot)).norm());
      }
    }
  }
  return out;
}

io::GltfModel cesium() {
  auto m = io::load_gltf(test::require_data_file("models/gltf/CesiumMan.glb"));
  EXPECT_TRUE(m.ok());
  return std::move(*m);
}

TEST(FeetAndDepth, DepthRepairBeatsRawOnDepthCorruptedWalk) {
  const KeypointClip clean = cmu_walk_h36m();
  const KeypointClip raw = corrupt(clean, 0.4, 0.02, 0.0, 7);
  auto repaired = filter::repair_depth(raw, h36m_parents());
  ASSERT_TRUE(repaired.ok());
  const auto bones = h36m_bones();
  const double mpjpe_raw = eval::mpjpe(raw, clean)->value, mpjpe_fixed = eval::mpjpe(*repaired, clean)->value;
  const double drift_raw = eval::bone_length_drift(raw, bones).value;
  const double drift_fixed = eval::bone_length_drift(*repaired, bones).value;
  const double drift_clean = eval::bone_length_drift(clean, bones).value;
  std::printf("[depth] CMU 02_01, depth x0.4 + 2 cm depth noise: MPJPE raw %.1f mm, repaired %.1f mm; "
              "bone-length drift raw %.3f, repaired %.3f (clean %.3f)\n",
              1000 * mpjpe_raw, 1000 * mpjpe_fixed, drift_raw, drift_fixed, drift_clean);
  EXPECT_LT(mpjpe_fixed, 0.8 * mpjpe_raw);  // the root keeps its noisy depth: ~16 mm of the rest
  // Bones near the camera plane keep most of their measured depth (their length's depth is
  // mostly noise there, filter/depth_repair.hpp) and stay short, so the lengths spread more than
  // when every bone got its length's depth (0.061, 0.048 with the hard sign rule before that).
  EXPECT_LT(drift_fixed, 0.8 * drift_raw);  // 0.76 measured
}

// Through the whole pipeline: the rig's joints (relative to its root joint) posed from the
// corrupted clip, against the rig posed from the clean clip.
TEST(FeetAndDepth, DepthAutoBringsTheRigCloserToTheCleanSolve) {
  const KeypointClip clean = cmu_walk_h36m();
  const KeypointClip raw = corrupt(clean, 0.4, 0.02, 0.0, 7);
  const io::GltfModel rig = cesium();
  const pipeline::PoseOptions base{.depth = pipeline::DepthMode::None, .feet = pipeline::FeetMode::Free,
                                   .joint_limits = pipeline::JointLimitMode::Off};
  pipeline::PoseOptions autod = base;
  autod.depth = pipeline::DepthMode::Auto;
  auto ref = pipeline::pose_clip(rig.skeleton, clean, {}, {}, {}, base);
  auto r_raw = pipeline::pose_clip(rig.skeleton, raw, {}, {}, {}, base);
  auto r_auto = pipeline::pose_clip(rig.skeleton, raw, {}, {}, {}, autod);
  ASSERT_TRUE(ref.ok() && r_raw.ok() && r_auto.ok());
  EXPECT_EQ(r_auto->depth, pipeline::DepthMode::Auto);
  const auto p_ref = rig_positions(rig.skeleton, ref->solved);
  auto error = [&](const pipeline::PoseResult& r) {
    const auto p = rig_positions(rig.skeleton, r.solved);
    const size_t root = static_cast<size_t>(r.solved.root_joint);
    double sum = 0;
    long n = 0;
    for (size_t f = 0; f < p.size(); ++f)
      for (size_t j = 0; j < p[f].size(); ++j, ++n)
        sum += ((p[f][j] - p[f][root]) - (p_ref[f][j] - p_ref[f][root])).norm();
    return sum / static_cast<double>(n);
  };
  const double e_raw = error(*r_raw), e_auto = error(*r_auto);
  std::printf("[depth] CesiumMan posed from the corrupted walk: root-relative joint error vs the clean solve: "
              "--depth none %.1f mm, --depth auto %.1f mm\n", 1000 * e_raw, 1000 * e_auto);
  EXPECT_LT(e_auto, 0.95 * e_raw);  // noise, not depth, dominates what is left (see docs)
}

// The torso of the built-in MediaPipe motion (exact depth) leans forward and back again; its hip →
// shoulder segments then measure shorter than their calibrated 0.6-quantile lengths while their
// depth passes through the camera plane. The hard sign rule (full_depth_evidence 0) gave them the
// whole phantom depth on one side and then, in one frame, on the other: the torso of the repaired
// points jumped by 4.4 deg in one frame (4 s demo; 4.1 deg on a 120 s one, whose input changes by
// 0.03 deg per frame). The proportional zone (vote / 0.4) then moved the depth through the plane
// at up to 6.7 × the measured depth's rate: 2.2 and 0.13 deg per frame. Since the blend of
// 2026-12-21 these bones, across the camera plane, keep their measured depth: 1.00 and 0.03, as
// the input.
TEST(FeetAndDepth, DepthAutoLeansTheTorsoWithoutAJump) {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(skel);
  for (double duration : {4.0, 120.0}) {
    const KeypointClip clip = demo::synthesize_mediapipe_clip({.duration_s = duration, .fps = 30.0});
    const pipeline::PoseOptions o{.depth = pipeline::DepthMode::Auto, .feet = pipeline::FeetMode::Free};
    auto r = pipeline::pose_clip(*skel, clip, {}, {}, {}, o);
    ASSERT_TRUE(r) << r.error().to_string();
    const size_t n = static_cast<size_t>(clip.point_count());
    auto lean_deg = [&](const KeypointClip& c, size_t f) {  // hips' mid → shoulders' mid against +Y
      const Vec3 hip = 0.5 * (c.positions[f * n + 23] + c.positions[f * n + 24]);
      const Vec3 shoulder = 0.5 * (c.positions[f * n + 11] + c.positions[f * n + 12]);
      return std::acos(std::clamp((shoulder - hip).normalized().y(), -1.0, 1.0)) * 180.0 / std::numbers::pi;
    };
    double input_step = 0.0, repaired_step = 0.0, largest_lean = 0.0;
    for (size_t f = 1; f < clip.times_s.size(); ++f) {
      input_step = std::max(input_step, std::abs(lean_deg(clip, f) - lean_deg(clip, f - 1)));
      repaired_step = std::max(repaired_step, std::abs(lean_deg(r->prepared, f) - lean_deg(r->prepared, f - 1)));
      largest_lean = std::max(largest_lean, lean_deg(clip, f));
    }
    std::printf("[depth] built-in MediaPipe motion, %.0f s, --depth auto: torso lean up to %.1f deg, largest "
                "per-frame change input %.2f deg, repaired %.2f deg\n", duration, largest_lean, input_step, repaired_step);
    EXPECT_GT(largest_lean, 10.0);  // it does lean
    EXPECT_LT(repaired_step, 1.5 * input_step + 0.1);  // 2.2° against 1.0° before the blend, 4.4° before that
  }
}

// `walk` with its pelvis held where it starts across the floor (`in_3d`: in height too, as
// MediaPipe's world landmarks and root-relative lifters hold it); `path`: the distance the pelvis
// travelled across the floor.
KeypointClip on_the_spot(const KeypointClip& walk, double& path, bool in_3d = false) {
  KeypointClip spot = walk;
  const int pelvis = walk.find("pelvis");
  path = 0.0;
  for (int f = 0; f < walk.frame_count(); ++f) {
    Vec3 shift = walk.position(0, pelvis) - walk.position(f, pelvis);
    if (!in_3d) shift.y() = 0.0;
    for (int p = 0; p < walk.point_count(); ++p) spot.positions[static_cast<size_t>(f * walk.point_count() + p)] += shift;
    if (f > 0) path += std::hypot(walk.position(f, pelvis).x() - walk.position(f - 1, pelvis).x(),
                                  walk.position(f, pelvis).z() - walk.position(f - 1, pelvis).z());
  }
  return spot;
}

// MediaPipe's world landmarks and root-relative lifters keep the hips in place: CMU 02_01 with its
// pelvis held in place across the floor walks on the spot, its standing foot sliding backwards
// at walking speed. The default root motion (PoseOptions::root_motion, filter/root_from_feet.hpp)
// moves it by its feet again. Foot skating of CesiumMan's feet during the clean walk's contacts
// (feet free: the solve itself; locked: as delivered), offline and streamed.
TEST(FeetAndDepth, AWalkOnTheSpotWalksAgain) {
  const KeypointClip clean = cmu_walk_h36m();
  double path = 0.0;
  const KeypointClip spot = on_the_spot(clean, path);
  const io::GltfModel rig = cesium();
  for (const filter::FilterMode mode : {filter::FilterMode::Offline, filter::FilterMode::Stream})
    for (const pipeline::FeetMode feet : {pipeline::FeetMode::Free, pipeline::FeetMode::Lock}) {
      double skate[2] = {0.0, 0.0}, travel = 0.0;
      for (const pipeline::RootMotion root : {pipeline::RootMotion::Keep, pipeline::RootMotion::Default}) {
        pipeline::PoseOptions o{.filter = mode, .feet = feet};
        o.root_motion = root;
        auto r = pipeline::pose_clip(rig.skeleton, spot, {}, {}, {}, o);
        ASSERT_TRUE(r.ok()) << r.error().to_string();
        skate[root == pipeline::RootMotion::Default] = skating(rig_feet(rig.skeleton, *r), clean).mean_m;
        if (root == pipeline::RootMotion::Default) travel = r->root_travel_m;
        else EXPECT_EQ(r->root_travel_m, 0.0);
      }
      std::printf("[root] CMU 02_01 walked on the spot -> CesiumMan, %s, feet %s: moved %.2f m by its feet (pelvis path "
                  "%.2f m); foot skating in contact %.1f mm kept, %.1f mm moved\n",
                  mode == filter::FilterMode::Stream ? "stream" : "offline", feet == pipeline::FeetMode::Lock ? "locked" : "free",
                  travel, path, 1000 * skate[0], 1000 * skate[1]);
      EXPECT_GT(travel, 0.7 * path);  // ankle points only: 20 % short (RootFromFeet.PutsAWalkOnTheSpotBackOnItsPath)
      EXPECT_LT(travel, 1.1 * path);
      EXPECT_LT(skate[1], 0.3 * skate[0]);
    }
  // The walk with its own root motion is left as it is.
  auto walk = pipeline::pose_clip(rig.skeleton, clean, {}, {}, {}, {});
  ASSERT_TRUE(walk.ok());
  EXPECT_EQ(walk->root_travel_m, 0.0);
  // The default is for the monocular layouts only: mocap markers and custom layouts (a walk loop
  // kept in place is meant to stay there) keep their root.
  EXPECT_EQ(pipeline::resolve_root_motion(pipeline::RootMotion::Default, "mediapipe33"), pipeline::RootMotion::Default);
  EXPECT_EQ(pipeline::resolve_root_motion(pipeline::RootMotion::Default, "h36m17"), pipeline::RootMotion::Default);
  EXPECT_EQ(pipeline::resolve_root_motion(pipeline::RootMotion::Default, ""), pipeline::RootMotion::Keep);
  EXPECT_EQ(pipeline::resolve_root_motion(pipeline::RootMotion::Feet, ""), pipeline::RootMotion::Feet);
}

// The walk turned to come straight at the camera (along keyrig Z, the depth axis), held in place,
// its depth compressed to 0.4 about the pelvis as a monocular tracker gives it: the feet's steps
// are then mostly depth. They are measured before the depth repair, so the clip's depth gain
// (filter/depth_gain.hpp) undoes the compression in them. Without it the walk came back a third
// of the way: 1.00 / 1.02 m (offline / stream) of the 2.88 / 2.92 m the uncompressed walk gets;
// with it 2.79 / 2.54 m (the stream's gain is measured as it goes).
TEST(FeetAndDepth, AWalkTowardsTheCameraComesBackWhole) {
  KeypointClip walk = cmu_walk_h36m();
  const int pelvis = walk.find("pelvis");
  const Vec3 along = walk.position(walk.frame_count() - 1, pelvis) - walk.position(0, pelvis);
  const math::Quat turn(Eigen::AngleAxisd(std::atan2(along.x(), along.z()), Vec3::UnitY()));
  const Vec3 start = walk.position(0, pelvis);
  for (Vec3& p : walk.positions) p = start + turn.inverse() * (p - start);  // towards +Z now
  double path = 0.0;
  const KeypointClip spot = on_the_spot(walk, path);
  const KeypointClip compressed = *filter::scale_depth(spot, h36m_parents(), 0.4);
  const io::GltfModel rig = cesium();
  for (const filter::FilterMode mode : {filter::FilterMode::Offline, filter::FilterMode::Stream}) {
    auto exact = pipeline::pose_clip(rig.skeleton, spot, {}, {}, {}, {.filter = mode});
    auto seen = pipeline::pose_clip(rig.skeleton, compressed, {}, {}, {}, {.filter = mode});
    ASSERT_TRUE(exact.ok() && seen.ok());
    std::printf("[root] CMU 02_01 towards the camera, on the spot, %s: moved %.2f m by its feet (pelvis path %.2f m), "
                "depth x0.4: %.2f m\n", mode == filter::FilterMode::Stream ? "stream" : "offline", exact->root_travel_m,
                path, seen->root_travel_m);
    EXPECT_GT(exact->root_travel_m, 0.7 * path);
    EXPECT_GT(seen->root_travel_m, 0.8 * exact->root_travel_m);
    EXPECT_LT(seen->root_travel_m, 1.2 * exact->root_travel_m);
  }
}

// A camera pitched by ±10° sees the floor tilted by as much, and the whole body leaning. CMU 02_01
// held in place in 3D (as MediaPipe's hips and root-relative lifters are) and seen so: the steps
// rise along the floor's slope (filter/root_from_feet.hpp), so the floor fit finds the tilt and
// levels it. Trunk (pelvis → thorax) direction error against the clean walk, mean over frames.
// Measured offline: +10° 0.3°, −10° 2.5° (horizontal steps before: 10.0° / 10.1°, the floor fit
// found no tilt); moved 2.87 / 2.91 m (2.34 / 2.67). The stream's slope starts level and its
// levelling settles over the walk (StreamPoseConfig::level_settle_s): per second 9.9 / 7.8 / 3.9°
// at +10°, 10.1 / 9.0 / 3.6° at −10° (9.9 / 9.7 / 9.3° and 10.1 / 10.0 / 9.2° when refits came at
// each doubling and were approached at 5 cm/s from the start).
TEST(FeetAndDepth, AWalkOnTheSpotUnderAPitchedCameraIsLevelled) {
  const KeypointClip clean = cmu_walk_h36m();
  double path = 0.0;
  const KeypointClip spot = on_the_spot(clean, path, true);
  const io::GltfModel rig = cesium();
  const int pelvis = clean.find("pelvis"), thorax = clean.find("thorax");
  for (const double degrees : {10.0, -10.0}) {
    KeypointClip pitched = spot;
    const math::Quat pitch(Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, Vec3::UnitX()));
    const Vec3 o = spot.position(0, pelvis);
    for (Vec3& p : pitched.positions) p = o + pitch * (p - o);
    for (const filter::FilterMode mode : {filter::FilterMode::Offline, filter::FilterMode::Stream}) {
      auto r = pipeline::pose_clip(rig.skeleton, pitched, {}, {}, {}, {.filter = mode});
      ASSERT_TRUE(r.ok()) << r.error().to_string();
      // Mean over frames [from, to).
      auto lean_deg = [&](int from, int to) {
        double sum = 0.0;
        for (int f = from; f < to; ++f) {
          const Vec3 a = (r->prepared.position(f, thorax) - r->prepared.position(f, pelvis)).normalized();
          const Vec3 b = (clean.position(f, thorax) - clean.position(f, pelvis)).normalized();
          sum += std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / std::numbers::pi;
        }
        return sum / (to - from);
      };
      const int frames = clean.frame_count(), last_second = frames - static_cast<int>(clean.fps);
      ASSERT_GT(last_second, 0);
      const bool stream = mode == filter::FilterMode::Stream;
      std::printf("[root] CMU 02_01 on the spot, camera pitched %+.0f deg, %s: trunk lean error %.1f deg (last second "
                  "%.1f), moved %.2f m (pelvis path %.2f m)\n", degrees, stream ? "stream" : "offline",
                  lean_deg(0, frames), lean_deg(last_second, frames), r->root_travel_m, path);
      EXPECT_GT(r->root_travel_m, 0.75 * path);
      if (stream) {
        EXPECT_LT(lean_deg(last_second, frames), 5.0);  // levelled as it walks
      } else {
        EXPECT_LT(lean_deg(0, frames), 3.5);
      }
    }
  }
}

// MediaPipe's world landmarks and root-relative lifters hold the body's centre in 3D, so a squat
// lifts the feet towards the hips and a lifter's knee bends float its feet. The root motion gives
// such a source its height from the feet too (filter::HeldCentre::Full): the lowest foot point
// stays on the floor. Measured: the built-in MediaPipe motion (it squats) with its hips at the
// origin and a level camera leaned 5.7° offline against the motion as made (the floor fit read
// the feet rising in the squat as a tilt), 0.0° now (stream 0.0–4.3°, now 0.0–0.1° per second);
// video2bvh's dance: the lowest ankle between its 10th and 90th percentile over frames spanned
// 27.5 cm (−4.8 to +22.7 cm), 0.3 cm now, and the floor fit found an 11° tilt on 199 standing
// samples, 1.9° on 552 now.
TEST(FeetAndDepth, AHeldCentreGetsItsHeightFromTheFeet) {
  {
    const io::GltfModel rig = cesium();
    KeypointClip made = demo::synthesize_mediapipe_clip({.duration_s = 10.0, .fps = 30.0});
    KeypointClip held = made;
    const int l = made.find("left_hip"), r = made.find("right_hip"), ls = made.find("left_shoulder"),
              rs = made.find("right_shoulder");
    for (int f = 0; f < made.frame_count(); ++f) {
      const Vec3 c = 0.5 * (made.position(f, l) + made.position(f, r));
      for (int p = 0; p < made.point_count(); ++p) held.positions[static_cast<size_t>(f * made.point_count() + p)] -= c;
    }
    auto trunk = [&](const KeypointClip& c, int f) {
      return Vec3(0.5 * (c.position(f, ls) + c.position(f, rs)) - 0.5 * (c.position(f, l) + c.position(f, r))).normalized();
    };
    for (const filter::FilterMode mode : {filter::FilterMode::Offline, filter::FilterMode::Stream}) {
      auto posed = pipeline::pose_clip(rig.skeleton, held, {}, {}, {}, {.filter = mode});
      ASSERT_TRUE(posed.ok()) << posed.error().to_string();
      double worst_deg = 0.0;
      for (int f = 0; f < made.frame_count(); ++f)
        worst_deg = std::max(worst_deg, std::acos(std::clamp(trunk(posed->prepared, f).dot(trunk(made, f)), -1.0, 1.0)) *
                                            180.0 / std::numbers::pi);
      std::printf("[root] built-in MediaPipe motion, hips at the origin, level camera, %s: trunk lean error at most %.2f deg\n",
                  mode == filter::FilterMode::Stream ? "stream" : "offline", worst_deg);
      EXPECT_LT(worst_deg, 1.0);
    }
  }
  {
    const io::GltfModel rig = cesium();
    pipeline::KeypointSourceOptions ko;
    ko.units = "mm";
    ko.up = "+z";
    auto clip = pipeline::read_keypoint_source(test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy"), ko, rig.skeleton);
    ASSERT_TRUE(clip.ok()) << clip.error().to_string();
    auto posed = pipeline::pose_clip(rig.skeleton, *clip, {}, {}, {}, {});
    ASSERT_TRUE(posed.ok()) << posed.error().to_string();
    const KeypointClip& p = posed->prepared;
    std::vector<double> lowest;
    for (int f = 0; f < p.frame_count(); ++f)
      lowest.push_back(std::min(p.position(f, p.find("left_ankle")).y(), p.position(f, p.find("right_ankle")).y()));
    std::sort(lowest.begin(), lowest.end());
    const double p10 = lowest[lowest.size() / 10], p90 = lowest[lowest.size() * 9 / 10];
    std::printf("[root] video2bvh dance: the lowest ankle from %+.3f to %+.3f m (10th to 90th percentile over frames)\n", p10, p90);
    EXPECT_LT(p90 - p10, 0.02);
  }
}

// A subject who stands (the built-in MediaPipe motion: it squats and waves, its feet stay put)
// seen as MediaPipe gives it, hips at the origin, with 1 cm of tracker noise on every point: the
// root motion from the feet must not make it wander (noise is not a step). Measured: 6 mm moved
// offline, 14 mm streamed (9 / 25 mm with the depth compressed to 0.4). With the stage after the
// depth repair of the time, whose proportional depth amplified noise near the camera plane, it
// was 0.49 m and 4.1 m, the streamed root ending 0.92 m from where it started: the stage runs
// before it.
TEST(FeetAndDepth, AStandingSubjectWithoutRootMotionDoesNotWander) {
  const io::GltfModel rig = cesium();
  const auto parents = keypoints::layout_point_parents(keypoints::Layout::MediaPipe33);
  // Also with its depth compressed to 0.4 (before the noise): the depth gain (2.5) then scales the
  // depth noise in the feet's steps too.
  for (const double compression : {1.0, 0.4}) {
    KeypointClip clip = demo::synthesize_mediapipe_clip({.duration_s = 60.0, .fps = 30.0});
    if (compression != 1.0) clip = *filter::scale_depth(clip, parents, compression);
    const int l = clip.find("left_hip"), r = clip.find("right_hip");
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.01);
    for (int f = 0; f < clip.frame_count(); ++f) {
      const Vec3 c = 0.5 * (clip.position(f, l) + clip.position(f, r));
      for (int p = 0; p < clip.point_count(); ++p) {
        Vec3& x = clip.positions[static_cast<size_t>(f * clip.point_count() + p)];
        x -= Vec3(c.x(), 0.0, c.z());
        if (p != l && p != r) x += Vec3(noise(rng), noise(rng), noise(rng));
      }
    }
    for (const filter::FilterMode mode : {filter::FilterMode::Offline, filter::FilterMode::Stream}) {
      auto res = pipeline::pose_clip(rig.skeleton, clip, {}, {}, {}, {.filter = mode});
      ASSERT_TRUE(res.ok()) << res.error().to_string();
      const Vec3 a = res->solved.root_translations.front(), b = res->solved.root_translations.back();
      std::printf("[root] built-in MediaPipe motion, hips at the origin, depth x%.1f, 1 cm noise, 60 s, %s: moved %.3f m "
                  "by its feet (depth gain %.2f), root %.3f m from where it started\n", compression,
                  mode == filter::FilterMode::Stream ? "stream" : "offline", res->root_travel_m, res->tracker_depth.gain,
                  std::hypot(b.x() - a.x(), b.z() - a.z()));
      EXPECT_LT(res->root_travel_m, 0.05);
    }
  }
}

// A subject who stands (the built-in MediaPipe motion: it squats and waves, its feet stay put),
// hips at the origin as MediaPipe gives them, 1 cm of tracker noise, seen by a camera pitched by
// ±10° (and one also rolled by 5°): standing feet cover no area of the floor, so the floor fit
// saw no tilt and the whole body kept the camera's lean. The balance (filter/balance.hpp: the
// centre of mass above the feet on straight-legged frames) shows it. Trunk (hips → shoulders)
// direction error against the motion as made, mean over frames (stream: over the second half).
TEST(FeetAndDepth, AStandingSubjectUnderAPitchedCameraIsLevelled) {
  const io::GltfModel rig = cesium();
  const KeypointClip made = demo::synthesize_mediapipe_clip({.duration_s = 20.0, .fps = 30.0});
  const int l = made.find("left_hip"), r = made.find("right_hip"), ls = made.find("left_shoulder"),
            rs = made.find("right_shoulder");
  KeypointClip held = made;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int f = 0; f < made.frame_count(); ++f) {
    const Vec3 c = 0.5 * (made.position(f, l) + made.position(f, r));
    for (int p = 0; p < made.point_count(); ++p)
      held.positions[static_cast<size_t>(f * made.point_count() + p)] += Vec3(noise(rng), noise(rng), noise(rng)) - c;
  }
  auto trunk = [&](const KeypointClip& c, int f) {
    return Vec3(0.5 * (c.position(f, ls) + c.position(f, rs)) - 0.5 * (c.position(f, l) + c.position(f, r))).normalized();
  };
  const struct {
    double pitch_deg, roll_deg;
  } cameras[] = {{10.0, 0.0}, {-10.0, 0.0}, {10.0, 5.0}, {0.0, 0.0}};
  for (const auto& cam : cameras) {
    const math::Quat turn = math::Quat(Eigen::AngleAxisd(cam.pitch_deg * std::numbers::pi / 180.0, Vec3::UnitX())) *
                            math::Quat(Eigen::AngleAxisd(cam.roll_deg * std::numbers::pi / 180.0, Vec3::UnitZ()));
    KeypointClip seen = held;
    for (Vec3& p : seen.positions) p = turn * p;
    for (const filter::FilterMode mode : {filter::FilterMode::Offline, filter::FilterMode::Stream}) {
      auto posed = pipeline::pose_clip(rig.skeleton, seen, {}, {}, {}, {.filter = mode});
      ASSERT_TRUE(posed.ok()) << posed.error().to_string();
      const bool stream = mode == filter::FilterMode::Stream;
      const int frames = made.frame_count(), from = stream ? frames / 2 : 0;
      double sum = 0.0;
      for (int f = from; f < frames; ++f)
        sum += std::acos(std::clamp(trunk(posed->prepared, f).dot(trunk(made, f)), -1.0, 1.0)) * 180.0 / std::numbers::pi;
      const double lean = sum / (frames - from);
      std::printf("[ground] built-in MediaPipe motion, hips at the origin, 1 cm noise, camera pitched %+.0f deg, rolled "
                  "%.0f deg, %s: trunk lean error %.2f deg (mean over %s)\n", cam.pitch_deg, cam.roll_deg,
                  stream ? "stream" : "offline", lean, stream ? "the second half" : "frames");
      EXPECT_LT(lean, 2.0);
    }
  }
  // A stream that forgets (memory 5 s of the 20): the balance history is trimmed with the floor's.
  KeypointClip seen = held;
  const math::Quat pitch(Eigen::AngleAxisd(10.0 * std::numbers::pi / 180.0, Vec3::UnitX()));
  for (Vec3& p : seen.positions) p = pitch * p;
  auto posed = pipeline::pose_clip(rig.skeleton, seen, {}, {}, {}, {.filter = filter::FilterMode::Stream, .stream_memory_s = 5.0});
  ASSERT_TRUE(posed.ok()) << posed.error().to_string();
  const int frames = made.frame_count();
  double sum = 0.0;
  for (int f = frames / 2; f < frames; ++f)
    sum += std::acos(std::clamp(trunk(posed->prepared, f).dot(trunk(made, f)), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  std::printf("[ground] the same, pitched +10 deg, stream with 5 s of memory: trunk lean error %.2f deg (second half)\n",
              sum / (frames - frames / 2));
  EXPECT_LT(sum / (frames - frames / 2), 2.0);
  EXPECT_GT(posed->floor.balance_frames, 0);
}

// A tracker whose depth is right (the built-in MediaPipe motion: exact world landmarks) with 1 cm
// noise on every coordinate: --depth auto must not make it noisier or less accurate. Until
// 2026-12-21 every bone shorter than its calibration got the whole depth its length asks for, and
// 1 cm of noise along a bone lying across the camera plane makes that ±9 cm: the ankles jittered
// in depth 5.6× (offline) and 5.8× (stream) as much as with --depth none (12.3 / 24.8 against
// 2.2 / 4.3 mm per frame), and the points were 30.6 / 38.3 mm off, worse than the noisy input
// itself (19.0; none 9.3 / 13.3). Now: 2.4 / 5.2 mm per frame, 12.9 / 18.2 mm.
TEST(FeetAndDepth, AnExactDepthTrackerIsNotMadeNoisier) {
  const KeypointClip clean = demo::synthesize_mediapipe_clip({.duration_s = 60.0, .fps = 30.0});
  KeypointClip noisy = clean;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (Vec3& x : noisy.positions) x += Vec3(noise(rng), noise(rng), noise(rng));
  const int l = clean.find("left_hip"), r = clean.find("right_hip"), ankle = clean.find("left_ankle");
  // Mean per-frame change of the ankle's depth (keyrig Z), mm.
  auto depth_jitter = [&](const KeypointClip& c) {
    double sum = 0.0;
    for (int f = 1; f < c.frame_count(); ++f) sum += std::abs(c.position(f, ankle).z() - c.position(f - 1, ankle).z());
    return 1000.0 * sum / (c.frame_count() - 1);
  };
  // Error of the points relative to the hips' centre against the clean clip, mm (the prepared
  // points are levelled and moved by the feet; relative to the hips that cancels).
  auto error = [&](const KeypointClip& c) {
    double sum = 0.0;
    for (int f = 0; f < c.frame_count(); ++f) {
      const Vec3 oc = 0.5 * (c.position(f, l) + c.position(f, r));
      const Vec3 ot = 0.5 * (clean.position(f, l) + clean.position(f, r));
      for (int p = 0; p < c.point_count(); ++p) sum += ((c.position(f, p) - oc) - (clean.position(f, p) - ot)).norm();
    }
    return 1000.0 * sum / (c.frame_count() * c.point_count());
  };
  const io::GltfModel rig = cesium();
  const double input_error = error(noisy);
  for (const filter::FilterMode mode : {filter::FilterMode::Offline, filter::FilterMode::Stream}) {
    auto none = pipeline::pose_clip(rig.skeleton, noisy, {}, {}, {}, {.filter = mode, .depth = pipeline::DepthMode::None});
    auto aut = pipeline::pose_clip(rig.skeleton, noisy, {}, {}, {}, {.filter = mode, .depth = pipeline::DepthMode::Auto});
    ASSERT_TRUE(none.ok() && aut.ok());
    const char* name = mode == filter::FilterMode::Stream ? "stream" : "offline";
    std::printf("[depth] built-in MediaPipe motion (exact depth) + 1 cm noise, 60 s, %s: ankle depth jitter input %.1f, "
                "--depth none %.1f, auto %.1f mm/frame; point error input %.1f, none %.1f, auto %.1f mm\n",
                name, depth_jitter(noisy), depth_jitter(none->prepared), depth_jitter(aut->prepared), input_error,
                error(none->prepared), error(aut->prepared));
    // The noise ratio is measured on the frames as read (after the cleaning it would be the
    // motion's: 0.67 on the clean clip).
    EXPECT_NEAR(aut->tracker_depth.noise_ratio, 1.0, 0.1) << name;
    EXPECT_LT(aut->tracker_depth.gain, 1.15) << name;
    EXPECT_LT(depth_jitter(aut->prepared), 1.3 * depth_jitter(none->prepared)) << name;
    EXPECT_LT(error(aut->prepared), 1.6 * error(none->prepared)) << name;
    EXPECT_LT(error(aut->prepared), input_error) << name;
  }
}

TEST(FeetAndDepth, ManualDepthScaleUndoesAKnownFactor) {
  const KeypointClip clean = cmu_walk_h36m();
  const KeypointClip raw = corrupt(clean, 0.4, 0.0, 0.0, 7);
  auto fixed = filter::scale_depth(raw, h36m_parents(), 2.5);
  ASSERT_TRUE(fixed.ok());
  std::printf("[depth] depth x0.4, no noise: MPJPE raw %.1f mm, --depth 2.5 %.6f mm\n",
              1000 * eval::mpjpe(raw, clean)->value, 1000 * eval::mpjpe(*fixed, clean)->value);
  EXPECT_LT(eval::mpjpe(*fixed, clean)->value, 1e-9);
  EXPECT_GT(eval::mpjpe(raw, clean)->value, 0.02);
}

TEST(FeetAndDepth, GroundPriorRemovesTheLeanOfATiltedCamera) {
  const KeypointClip clean = cmu_walk_h36m();
  KeypointClip tilted = clean;
  const math::Quat pitch(Eigen::AngleAxisd(12.0 * std::numbers::pi / 180.0, Vec3::UnitX()));
  for (Vec3& p : tilted.positions) p = pitch * p;
  const auto feet = filter::layout_foot_points(clean);
  const filter::Ground g_clean = filter::estimate_ground(clean, feet);
  const filter::Ground g = filter::estimate_ground(tilted, feet);
  ASSERT_TRUE(g.tilt_fitted && g_clean.tilt_fitted);
  constexpr double kToDeg = 180.0 / std::numbers::pi;
  const double tilt_found = std::acos(g.normal.y()) * kToDeg;
  const double clean_tilt = std::acos(g_clean.normal.y()) * kToDeg;
  // The estimate turns with the camera: the tilted clip's floor normal is the pitched clean one.
  const double equivariance = std::acos(std::clamp(g.normal.dot(pitch * g_clean.normal), -1.0, 1.0)) * kToDeg;
  const KeypointClip level = filter::level_ground(tilted, g);
  const KeypointClip clean_level = filter::level_ground(clean, g_clean);
  // Trunk direction: pelvis → thorax averaged over the clip; lean error: its angle to the clean one.
  auto trunk = [](const KeypointClip& c) {
    const int a = c.find("pelvis"), b = c.find("thorax");
    Vec3 sum = Vec3::Zero();
    for (int f = 0; f < c.frame_count(); ++f) sum += (c.position(f, b) - c.position(f, a)).normalized();
    return Vec3(sum.normalized());
  };
  auto lean_error = [&](const KeypointClip& c, const KeypointClip& ref) {
    return std::acos(std::clamp(trunk(c).dot(trunk(ref)), -1.0, 1.0)) * kToDeg;
  };
  std::printf("[ground] CMU 02_01, camera pitched 12 deg: floor tilt found %.2f deg (clean clip: %.2f deg from the "
              "mocap's +Y; estimate follows the pitch within %.2f deg); trunk lean error tilted %.2f deg, levelled "
              "%.2f deg (vs the clean clip, levelled the same way %.2f deg)\n",
              tilt_found, clean_tilt, equivariance, lean_error(tilted, clean), lean_error(level, clean),
              lean_error(level, clean_level));
  EXPECT_LT(equivariance, 0.6);  // not exact: slopes are shrunk towards level
  EXPECT_LT(clean_tilt, 1.5);
  EXPECT_LT(lean_error(level, clean_level), 0.6);
  EXPECT_LT(lean_error(level, clean), 1.5);
  EXPECT_GT(lean_error(tilted, clean), 10.0);
  const filter::Ground again = filter::estimate_ground(level, feet);
  EXPECT_NEAR(again.height_m, 0.0, 0.005);
  EXPECT_GT(again.normal.y(), std::cos(0.6 / kToDeg));
}

TEST(FeetAndDepth, FootLockKeepsPlantedFeetWithinOneCentimetre) {
  const KeypointClip clean = cmu_walk_h36m();
  const KeypointClip noisy = corrupt(clean, 1.0, 0.0, 0.01, 11);  // 1 cm tracker noise, no depth loss
  const io::GltfModel rig = cesium();
  pipeline::PoseOptions free_opts{.depth = pipeline::DepthMode::None, .feet = pipeline::FeetMode::Free};
  pipeline::PoseOptions lock_opts{.depth = pipeline::DepthMode::None, .feet = pipeline::FeetMode::Lock};
  auto free_r = pipeline::pose_clip(rig.skeleton, noisy, {}, {}, {}, free_opts);
  auto lock_r = pipeline::pose_clip(rig.skeleton, noisy, {}, {}, {}, lock_opts);
  ASSERT_TRUE(free_r.ok() && lock_r.ok());
  ASSERT_EQ(lock_r->feet, pipeline::FeetMode::Lock);
  const SkatingResult s_free = skating(rig_feet(rig.skeleton, *free_r), clean);
  const SkatingResult s_lock = skating(rig_feet(rig.skeleton, *lock_r), clean);
  // Clean input too: skating that retargeting alone causes.
  auto clean_free = pipeline::pose_clip(rig.skeleton, clean, {}, {}, {}, free_opts);
  auto clean_lock = pipeline::pose_clip(rig.skeleton, clean, {}, {}, {}, lock_opts);
  ASSERT_TRUE(clean_free.ok() && clean_lock.ok());
  const SkatingResult c_free = skating(rig_feet(rig.skeleton, *clean_free), clean);
  const SkatingResult c_lock = skating(rig_feet(rig.skeleton, *clean_lock), clean);
  std::printf("[feet] CMU 02_01 on CesiumMan, foot skating during clean-clip contact (mean / worst segment): "
              "noisy 1 cm free %.1f / %.1f mm, locked %.1f / %.1f mm; clean free %.1f / %.1f mm, locked %.1f / %.1f mm\n",
              1000 * s_free.mean_m, 1000 * s_free.max_m, 1000 * s_lock.mean_m, 1000 * s_lock.max_m,
              1000 * c_free.mean_m, 1000 * c_free.max_m, 1000 * c_lock.mean_m, 1000 * c_lock.max_m);
  EXPECT_LE(s_lock.mean_m, 0.01);
  EXPECT_GT(s_free.mean_m, 2.0 * s_lock.mean_m);
  EXPECT_LE(c_lock.mean_m, 0.01);
  // The worst segment too (it was 18.5 mm while a locked foot out of the leg's reach was dragged
  // towards the hip in late stance).
  EXPECT_LE(s_lock.max_m, 0.01);
  EXPECT_LE(c_lock.max_m, 0.01);
  // No pop at release: the fade adds at most 0.5 m/s (4.2 mm per frame at 120 fps) to the foot.
  const ReleaseSteps rs = release_steps(rig_feet(rig.skeleton, *lock_r), rig_feet(rig.skeleton, *free_r),
                                        lock_r->contact);
  std::printf("[feet] release smoothness: largest foot step around %d releases: locked %.1f mm/frame, free %.1f "
              "mm/frame\n", rs.releases, 1000 * rs.locked_m, 1000 * rs.free_m);
  EXPECT_GE(rs.releases, 4);
  EXPECT_LE(rs.locked_m, rs.free_m + 0.006);
  // Stream mode (causal detection on a running floor, One Euro instead of zero-phase smoothing).
  pipeline::PoseOptions stream_lock = lock_opts, stream_free = free_opts;
  stream_lock.filter = stream_free.filter = filter::FilterMode::Stream;
  auto st_lock = pipeline::pose_clip(rig.skeleton, noisy, {}, {}, {}, stream_lock);
  auto st_free = pipeline::pose_clip(rig.skeleton, noisy, {}, {}, {}, stream_free);
  ASSERT_TRUE(st_lock.ok() && st_free.ok());
  const SkatingResult t_lock = skating(rig_feet(rig.skeleton, *st_lock), clean);
  const SkatingResult t_free = skating(rig_feet(rig.skeleton, *st_free), clean);
  const ReleaseSteps ts = release_steps(rig_feet(rig.skeleton, *st_lock), rig_feet(rig.skeleton, *st_free),
                                        st_lock->contact);
  // Without the stream's start-up (segments beginning in the first 0.25 s, while the running root
  // scale, floor and filters settle and the free foot itself slides).
  const int settled = 30;
  const SkatingResult t_lock_settled = skating(rig_feet(rig.skeleton, *st_lock), clean, settled);
  std::printf("[feet] stream mode, noisy 1 cm: free %.1f / %.1f mm, locked %.1f / %.1f mm (from frame %d: %.1f / %.1f "
              "mm); release step locked %.1f, free %.1f mm/frame\n", 1000 * t_free.mean_m, 1000 * t_free.max_m,
              1000 * t_lock.mean_m, 1000 * t_lock.max_m, settled, 1000 * t_lock_settled.mean_m,
              1000 * t_lock_settled.max_m, 1000 * ts.locked_m, 1000 * ts.free_m);
  // Issue 4's target in stream mode too: the causal detector enters on the horizontal speed over
  // a short trailing window (with the 0.1 s window of 3D speed it engaged 9–10 frames into each
  // walking contact: 8.2 mm mean; 5.8 mm and 34.5 mm worst from frame 30). The worst segment
  // overall is the start-up one (frames 12–68, left foot), where the free foot itself slides.
  EXPECT_LE(t_lock.mean_m, 0.01);
  EXPECT_LE(t_lock_settled.max_m, 0.01);
  EXPECT_LT(t_lock.mean_m, 0.5 * t_free.mean_m);
  EXPECT_LE(ts.locked_m, ts.free_m + 0.006);
}

// The Bandai Namco walk (30 fps, cm) as `keyrig pose` reads it for `rig`.
// The knee's bend (radians, 0 = straight) of `leg` from world joint transforms.
double knee_bend(const std::vector<math::Mat4>& world, const filter::LegChain& leg) {
  auto at = [&](int j) { return math::translation_of(world[static_cast<size_t>(j)]); };
  const Vec3 thigh = at(leg.lower) - at(leg.upper), shin = at(leg.foot) - at(leg.lower);
  return std::acos(std::clamp(thigh.normalized().dot(shin.normalized()), -1.0, 1.0));
}

Result<KeypointClip> bandai_walk(const skeleton::Skeleton& rig) {
  pipeline::KeypointSourceOptions ko;
  ko.units = "cm";
  return pipeline::read_keypoint_source(test::require_data_file("bvh/bandai_namco/dataset-1_walk_normal_001.bvh"), ko, rig);
}

// Stream mode at 30 fps: the Bandai Namco walk (cm) as `keyrig pose` reads it, 1 cm noise, on
// CesiumMan. One frame is 33 ms here, so a lock one frame late lets the foot slide ~1 cm.
TEST(FeetAndDepth, StreamFootLockOnA30FpsWalk) {
  const io::GltfModel rig = cesium();
  auto read = bandai_walk(rig.skeleton);
  ASSERT_TRUE(read.ok()) << read.error().to_string();
  const KeypointClip& clean = *read;
  const KeypointClip noisy = corrupt(clean, 1.0, 0.0, 0.01, 11);
  pipeline::PoseOptions free_opts{.filter = filter::FilterMode::Stream, .depth = pipeline::DepthMode::None,
                                  .feet = pipeline::FeetMode::Free};
  pipeline::PoseOptions lock_opts = free_opts, offline_opts = free_opts;
  lock_opts.feet = offline_opts.feet = pipeline::FeetMode::Lock;
  offline_opts.filter = filter::FilterMode::Offline;
  auto st_free = pipeline::pose_clip(rig.skeleton, noisy, {}, {}, {}, free_opts);
  auto st_lock = pipeline::pose_clip(rig.skeleton, noisy, {}, {}, {}, lock_opts);
  auto off_lock = pipeline::pose_clip(rig.skeleton, noisy, {}, {}, {}, offline_opts);
  ASSERT_TRUE(st_free.ok() && st_lock.ok() && off_lock.ok());
  const int settled = 8;  // 0.25 s
  const SkatingResult t_free = skating(rig_feet(rig.skeleton, *st_free), clean);
  const SkatingResult t_lock = skating(rig_feet(rig.skeleton, *st_lock), clean);
  const SkatingResult t_lock_settled = skating(rig_feet(rig.skeleton, *st_lock), clean, settled);
  const SkatingResult o_lock = skating(rig_feet(rig.skeleton, *off_lock), clean);
  const ReleaseSteps ts = release_steps(rig_feet(rig.skeleton, *st_lock), rig_feet(rig.skeleton, *st_free),
                                        st_lock->contact);
  std::printf("[feet] Bandai walk 30 fps, noisy 1 cm: stream free %.1f / %.1f mm, locked %.1f / %.1f mm (from frame %d: "
              "%.1f / %.1f mm), offline locked %.1f / %.1f mm; stream release step locked %.1f, free %.1f mm/frame\n",
              1000 * t_free.mean_m, 1000 * t_free.max_m, 1000 * t_lock.mean_m, 1000 * t_lock.max_m, settled,
              1000 * t_lock_settled.mean_m, 1000 * t_lock_settled.max_m, 1000 * o_lock.mean_m, 1000 * o_lock.max_m,
              1000 * ts.locked_m, 1000 * ts.free_m);
  EXPECT_LE(t_lock_settled.mean_m, 0.01);
  EXPECT_LT(t_lock.mean_m, 0.5 * t_free.mean_m);
  EXPECT_LE(ts.locked_m, ts.free_m + 0.006);
}

// The lock's IK bends the knee on the solved leg's plane, and a nearly straight solved leg's plane
// is noise: streamed, the Bandai walk (clean, as read) on CesiumMan swung the knee 15-18 cm about
// the hip-ankle line in single frames of the release fades (13 frames whose knee rotation changed
// by more than 40°, up to 84°, while its bend changed by 4°). The IK now leans on the last clearly
// bent frame's plane (FootLocker, solve_two_bone_ik's hint_below_sin). Measured per frame and leg:
// the change of the knee's local rotation beyond the change of its bend angle (what turns about
// the hip-ankle line, not what bends), offline and streamed.
TEST(FeetAndDepth, TheLockedKneeDoesNotSwingAboutTheLeg) {
  const io::GltfModel rig = cesium();
  auto clip = bandai_walk(rig.skeleton);
  ASSERT_TRUE(clip.ok()) << clip.error().to_string();
  const auto legs = filter::humanoid_legs(rig.skeleton, keypoints::match_humanoid(rig.skeleton));
  ASSERT_EQ(legs.size(), 2u);
  for (const filter::FilterMode mode : {filter::FilterMode::Stream, filter::FilterMode::Offline}) {
    auto r = pipeline::pose_clip(rig.skeleton, *clip, {}, {}, {}, {.filter = mode, .depth = pipeline::DepthMode::None});
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    ASSERT_EQ(r->feet, pipeline::FeetMode::Lock);
    double worst_deg = 0.0;
    skeleton::Pose pose, previous;
    double previous_bend[2] = {0.0, 0.0};
    for (size_t f = 0; f < r->solved.times_s.size(); ++f) {
      solve::pose_at(rig.skeleton, r->solved, static_cast<int>(f), pose);
      const auto world = skeleton::compute_world(rig.skeleton, pose);
      for (size_t k = 0; k < 2; ++k) {
        const double bend = knee_bend(world, legs[k]);
        if (f > 0) {
          const size_t knee = static_cast<size_t>(legs[k].lower);
          const double turned = pose.local[knee].rotation.angularDistance(previous.local[knee].rotation);
          worst_deg = std::max(worst_deg, (turned - std::abs(bend - previous_bend[k])) * 180.0 / std::numbers::pi);
        }
        previous_bend[k] = bend;
      }
      previous = pose;
    }
    std::printf("[feet] Bandai walk on CesiumMan, %s, feet locked: the knee turned at most %.1f deg beyond its bend in "
                "a frame\n", mode == filter::FilterMode::Stream ? "stream" : "offline", worst_deg);
    EXPECT_LT(worst_deg, 15.0);
  }
}

// At each release the lock hands a straight leg (held at its reach while the heel rose) back to
// the solve, whose knee is already bending for the swing. A fade of the foot's position bent the
// knee in a few frames: near straight, a centimetre of the foot's way towards the hip is 15° of
// knee (0 -> 32 -> 53° in two frames at 30 fps streamed). The knee now follows the solved bend
// less a gap that closes at a limited speed (FootLocker). Measured per release over frames [release - 1, release + 8] (or until the
// next contact's first frame): the largest change of the knee's bend in a frame, locked against
// free (the subject's own knee).
TEST(FeetAndDepth, TheKneeBendsNoFasterAtReleaseThanTheSubjects) {
  const io::GltfModel rig = cesium();
  auto bandai = bandai_walk(rig.skeleton);
  ASSERT_TRUE(bandai.ok()) << bandai.error().to_string();
  const auto legs = filter::humanoid_legs(rig.skeleton, keypoints::match_humanoid(rig.skeleton));
  ASSERT_EQ(legs.size(), 2u);
  auto bends = [&](const pipeline::PoseResult& r) {
    std::vector<std::array<double, 2>> out;
    skeleton::Pose pose;
    for (size_t f = 0; f < r.solved.times_s.size(); ++f) {
      solve::pose_at(rig.skeleton, r.solved, static_cast<int>(f), pose);
      const auto world = skeleton::compute_world(rig.skeleton, pose);
      out.push_back({knee_bend(world, legs[0]) * 180.0 / std::numbers::pi,
                     knee_bend(world, legs[1]) * 180.0 / std::numbers::pi});
    }
    return out;
  };
  const struct {
    const char* name;
    KeypointClip clip;
  } clips[] = {{"Bandai walk 30 fps", *bandai}, {"CMU 02_01 120 fps", cmu_walk_h36m()}};
  for (const auto& c : clips)
    for (const filter::FilterMode mode : {filter::FilterMode::Stream, filter::FilterMode::Offline}) {
      pipeline::PoseOptions o{.filter = mode, .depth = pipeline::DepthMode::None, .feet = pipeline::FeetMode::Lock};
      auto locked = pipeline::pose_clip(rig.skeleton, c.clip, {}, {}, {}, o);
      o.feet = pipeline::FeetMode::Free;
      auto free_r = pipeline::pose_clip(rig.skeleton, c.clip, {}, {}, {}, o);
      ASSERT_TRUE(locked.ok() && free_r.ok());
      const auto bl = bends(*locked), bf = bends(*free_r);
      const int frames = static_cast<int>(bl.size());
      double worst_locked = 0.0, worst_free = 0.0;
      int releases = 0;
      for (size_t k = 0; k < 2; ++k) {
        const std::vector<bool>& contact = locked->contact[k];
        for (int f = 1; f < frames; ++f) {
          if (!(contact[static_cast<size_t>(f - 1)] && !contact[static_cast<size_t>(f)])) continue;
          ++releases;
          // Until the next contact's first frame, if it comes sooner (from there the lock holds
          // the foot where the body leaves it: the leg straightens as fast as the body moves on).
          int end = f;
          while (end < std::min(frames - 1, f + 8) && !contact[static_cast<size_t>(end)]) ++end;
          for (int g = std::max(1, f - 1); g <= end; ++g) {
            worst_locked = std::max(worst_locked, std::abs(bl[static_cast<size_t>(g)][k] - bl[static_cast<size_t>(g - 1)][k]));
            worst_free = std::max(worst_free, std::abs(bf[static_cast<size_t>(g)][k] - bf[static_cast<size_t>(g - 1)][k]));
          }
        }
      }
      const bool stream = mode == filter::FilterMode::Stream;
      std::printf("[feet] %s on CesiumMan, %s: over %d releases the knee bent at most %.1f deg in a frame locked, "
                  "%.1f free\n", c.name, stream ? "stream" : "offline", releases, worst_locked, worst_free);
      EXPECT_GT(releases, 3);
      EXPECT_LT(worst_locked, 1.5 * worst_free + 2.0);
    }
}

TEST(FeetAndDepth, JumpsStillLeaveTheGround) {
  KeypointClip clip = cmu_walk_h36m();
  // A synthetic jump: frames 150–209 (0.5 s at 120 fps) lifted by up to 30 cm.
  const int a = 150, n = 60;
  for (int f = a; f < a + n; ++f) {
    const double lift = 0.30 * std::sin(std::numbers::pi * (f - a) / n);
    for (int p = 0; p < clip.point_count(); ++p)
      clip.positions[static_cast<size_t>(f * clip.point_count() + p)].y() += lift;
  }
  const io::GltfModel rig = cesium();
  for (const filter::FilterMode mode : {filter::FilterMode::Offline, filter::FilterMode::Stream}) {
    SCOPED_TRACE(mode == filter::FilterMode::Stream ? "stream" : "offline");
    auto locked = pipeline::pose_clip(rig.skeleton, clip, {}, {}, {}, {.filter = mode, .depth = pipeline::DepthMode::None,
                                                                .feet = pipeline::FeetMode::Lock});
    auto free_r = pipeline::pose_clip(rig.skeleton, clip, {}, {}, {}, {.filter = mode, .depth = pipeline::DepthMode::None,
                                                                .feet = pipeline::FeetMode::Free});
    ASSERT_TRUE(locked.ok() && free_r.ok());
    const KeypointClip fl = rig_feet(rig.skeleton, *locked), ff = rig_feet(rig.skeleton, *free_r);
    const int apex = a + n / 2;
    for (int foot = 0; foot < 2; ++foot) {
      EXPECT_FALSE(locked->contact[static_cast<size_t>(foot)][static_cast<size_t>(apex)]) << foot;
      // Stream: the right foot is released only at take-off (its causal exit sees the rise late),
      // held 14 cm behind and lifted by the reach; that 17 cm offset fades at 0.5 m/s, so 3.9 cm of
      // it is left at the apex. Offline it is released before and fades out in time.
      EXPECT_NEAR(fl.position(apex, foot).y(), ff.position(apex, foot).y(),
                  mode == filter::FilterMode::Stream ? 0.05 : 0.01) << "foot " << foot;
      EXPECT_GT(fl.position(apex, foot).y() - fl.position(0, foot).y(), 0.2) << "foot " << foot;
    }
  }
}

TEST(FeetAndDepth, JointLimitsHoldEveryLimitedJointOnABackwardKnee) {
  KeypointClip clip = cmu_walk_h36m();
  const int hip = clip.find("left_hip"), knee = clip.find("left_knee"), ankle = clip.find("left_ankle");
  const int rhip = clip.find("right_hip");
  // Bend the left knee 40° the wrong way on every frame: the shin continues the thigh's line
  // rotated towards the subject's front.
  for (int f = 0; f < clip.frame_count(); ++f) {
    const Vec3 left = (clip.position(f, hip) - clip.position(f, rhip)).normalized();
    const Vec3 thigh = clip.position(f, knee) - clip.position(f, hip);
    const double shin_len = (clip.position(f, ankle) - clip.position(f, knee)).norm();
    // About +left, a positive angle swings a hanging shin backwards; −40° bends it forwards.
    const Vec3 shin = math::Quat(Eigen::AngleAxisd(-40.0 * std::numbers::pi / 180.0, left)) * thigh.normalized();
    clip.positions[static_cast<size_t>(f * clip.point_count() + ankle)] = clip.position(f, knee) + shin_len * shin;
  }
  const io::GltfModel rig = cesium();
  const pipeline::PoseOptions base{
      .filter = filter::FilterMode::None, .depth = pipeline::DepthMode::None, .feet = pipeline::FeetMode::Free};
  pipeline::PoseOptions on = base, off = base;
  on.joint_limits = pipeline::JointLimitMode::All;
  off.joint_limits = pipeline::JointLimitMode::Off;
  auto r_on = pipeline::pose_clip(rig.skeleton, clip, {}, {}, {}, on);
  auto r_off = pipeline::pose_clip(rig.skeleton, clip, {}, {}, {}, off);
  auto r_default = pipeline::pose_clip(rig.skeleton, clip, {}, {}, {}, base);
  ASSERT_TRUE(r_on.ok() && r_off.ok() && r_default.ok());
  EXPECT_EQ(r_default->joint_limits, pipeline::JointLimitMode::Hinges);  // the built-in map's default
  // Knee flexion on the rig, signed: + when the shin swings behind the thigh line.
  auto worst_flexion = [&](const pipeline::PoseResult& r) {
    const auto& m = r.map.match;
    double worst = 1e9;
    for (const auto& p : rig_positions(rig.skeleton, r.solved)) {
      const Vec3 left = (p[static_cast<size_t>(m[HumanBone::LeftUpperLeg])] -
                         p[static_cast<size_t>(m[HumanBone::RightUpperLeg])]).normalized();
      const Vec3 t = p[static_cast<size_t>(m[HumanBone::LeftLowerLeg])] - p[static_cast<size_t>(m[HumanBone::LeftUpperLeg])];
      const Vec3 s = p[static_cast<size_t>(m[HumanBone::LeftFoot])] - p[static_cast<size_t>(m[HumanBone::LeftLowerLeg])];
      worst = std::min(worst, std::atan2(t.cross(s).dot(left), t.dot(s)) * 180.0 / std::numbers::pi);
    }
    return worst;
  };
  const double f_off = worst_flexion(*r_off), f_on = worst_flexion(*r_on);
  std::printf("[limits] left knee bent 40 deg backwards: worst rig knee flexion without limits %.1f deg, with %.1f deg\n",
              f_off, f_on);
  EXPECT_LT(f_off, -30.0);
  // The knee reads at most 5° past straight (its soft hyper-extension), not bent backwards: the
  // thigh keeps its twist (its bend reference is sign-checked against the rig's hinge, solve.cpp)
  // and the knee's cone stops there.
  EXPECT_GE(f_on, -5.01);
  const double f_default = worst_flexion(*r_default);  // the hinge limits alone do it, and are the default
  std::printf("[limits] same, default limits (hinges): %.1f deg\n", f_default);
  EXPECT_GE(f_default, -5.01);
  // And every limited joint stays inside its cone and twist range on every frame with them; without
  // them the backward knee itself is outside its cone.
  const filter::JointLimits presets = filter::humanoid_joint_limits(rig.skeleton, r_on->map.match, *r_on->map.body_axes);
  auto worst_outside = [&](const pipeline::PoseResult& r) {
    double worst = -1e9;
    skeleton::Pose pose = skeleton::rest_pose(rig.skeleton);
    for (int f = 0; f < static_cast<int>(r.solved.times_s.size()); ++f) {
      solve::pose_at(rig.skeleton, r.solved, f, pose);
      for (const filter::JointLimit& l : presets.limits) {
        const auto a = filter::limit_angles(l, pose.local[static_cast<size_t>(l.joint)].rotation);
        worst = std::max({worst, a.swing_from_axis_rad - l.cone_half_angle_rad, a.twist_rad - l.twist_max_rad,
                          l.twist_min_rad - a.twist_rad});
      }
    }
    return worst;
  };
  EXPECT_LE(worst_outside(*r_on), 1e-6);
  EXPECT_GT(worst_outside(*r_off), 0.5);
}

}  // namespace
}  // namespace keyrig
