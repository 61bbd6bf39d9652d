// Issue 4, "Root motion and ground": a mocap clip retargeted onto another rig stands on the rig's
// floor. CMU 02_01 and the Bandai Namco walk as `keyrig pose MODEL CLIP.bvh` reads them (depth
// none, feet locked, offline), posed with --ground keep (the subject's root height, scaled: the
// behaviour before) and the default (place). Measured per rig foot joint against its standing
// height (filter::standing_foot_height): the lowest it gets over the clip, and its mean over the
// subject's contact frames (eval::contact_frames on the keypoints' ankles). The printed numbers
// are the ones in docs/feet-and-depth.md ("Ground placement").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <span>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/eval/motion_metrics.hpp"
#include "keyrig/filter/ground.hpp"
#include "keyrig/filter/ground_placement.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/pipeline/rig_file.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/skin/lowest_vertex.hpp"
#include "support/data_dir.hpp"

namespace keyrig {
namespace {

using math::Vec3;

struct FeetHeights {
  double sole_q10_m = 0.0;             // 10th percentile over frames of the mesh's lowest vertex (y)
  double sole_min_m = 0.0;             // its minimum
  double lowest_m = 1e9;               // min over frames and feet of (foot y − standing height)
  double foot_mean_m[2] = {0.0, 0.0};  // mean of it over the subject's contact frames, per foot
  double lock_mean_m[2] = {0.0, 0.0};  // mean of it over the frames the lock held the foot
  std::vector<std::vector<double>> height;  // [leg][frame]
};

FeetHeights measure(const skeleton::Skeleton& skel, std::optional<double> sole, const keypoints::KeypointClip& clip,
                    const pipeline::PoseResult& r, std::span<const skin::SkinnedMesh> meshes = {}) {
  FeetHeights out;
  const std::vector<filter::LegChain> legs = filter::humanoid_legs(skel, r.map.match);
  EXPECT_EQ(legs.size(), 2u);
  const double standing = filter::standing_foot_height(skel, legs, sole);
  out.height.assign(legs.size(), {});
  std::vector<double> soles;
  // The feet's vertices only: those whose largest weight is on a leg's foot or below it (the robot's
  // arms are longer than its legs, so its hands reach below its soles whatever the root height).
  const std::vector<bool> feet = filter::foot_joints(skel, legs);
  skeleton::Pose pose;
  for (size_t f = 0; f < r.solved.times_s.size(); ++f) {
    solve::pose_at(skel, r.solved, static_cast<int>(f), pose);
    const std::vector<math::Mat4> world = skeleton::compute_world(skel, pose);
    if (!meshes.empty()) soles.push_back(skin::lowest_vertex_height(skel, meshes, world, feet).value_or(1e9));
    for (size_t k = 0; k < legs.size(); ++k) {
      const double h = math::translation_of(world[static_cast<size_t>(legs[k].foot)]).y() - standing;
      out.height[k].push_back(h);
      out.lowest_m = std::min(out.lowest_m, h);
    }
  }
  if (!soles.empty()) {
    std::sort(soles.begin(), soles.end());
    out.sole_min_m = soles.front();
    out.sole_q10_m = soles[soles.size() / 10];
  }
  for (size_t k = 0; k < legs.size() && k < 2; ++k) {
    const std::vector<bool> c = eval::contact_frames(clip, clip.find(k == 0 ? "left_ankle" : "right_ankle"));
    double sum = 0.0;
    long n = 0;
    for (size_t f = 0; f < c.size(); ++f)
      if (c[f]) sum += out.height[k][f], ++n;
    out.foot_mean_m[k] = n > 0 ? sum / static_cast<double>(n) : std::nan("");
    sum = 0.0, n = 0;
    for (size_t f = 0; k < r.contact.size() && f < r.contact[k].size(); ++f)
      if (r.contact[k][f]) sum += out.height[k][f], ++n;
    out.lock_mean_m[k] = n > 0 ? sum / static_cast<double>(n) : std::nan("");
  }
  return out;
}

struct Clip {
  const char* path;
  const char* units;
};
constexpr Clip kWalk{"bvh/cmu/02_01.bvh", "0.056444"};
constexpr Clip kBandai{"bvh/bandai_namco/dataset-1_walk_normal_001.bvh", "cm"};

keypoints::KeypointClip read_clip(const Clip& c, const skeleton::Skeleton& rig) {
  pipeline::KeypointSourceOptions ko;
  ko.units = c.units;
  auto clip = pipeline::read_keypoint_source(test::require_data_file(c.path), ko, rig);
  EXPECT_TRUE(clip) << clip.error().to_string();
  return std::move(*clip);
}

struct Rig {
  skeleton::Skeleton skel;
  std::vector<skin::SkinnedMesh> meshes;
  std::optional<double> sole;  // the meshes' lowest vertex at rest, as the CLI passes it
};

Rig read_rig(const std::string& model) {
  auto rig = pipeline::read_rig_file(test::require_data_file("models/" + model));
  EXPECT_TRUE(rig) << rig.error().to_string();
  if (!rig) return {};
  const auto sole = pipeline::rest_sole_height(rig->skeleton, rig->meshes);
  return {rig->skeleton, rig->meshes, sole};
}

// The built-in demo character (`keyrig demo`), with its sole height.
Rig demo_rig() {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  EXPECT_TRUE(skel);
  if (!skel) return {};
  std::vector<skin::SkinnedMesh> meshes{demo::build_humanoid_mesh()};
  const auto sole = pipeline::rest_sole_height(*skel, meshes);
  EXPECT_TRUE(sole);
  return {std::move(*skel), std::move(meshes), sole};
}

// Median over the frames in [t0, t1) of the lowest foot joint's world height (the legs' foot
// joints and the joints below them).
double lowest_foot_median(const skeleton::Skeleton& skel, const pipeline::PoseResult& r, double t0, double t1) {
  const std::vector<bool> feet = filter::foot_joints(skel, filter::humanoid_legs(skel, r.map.match));
  std::vector<double> h;
  skeleton::Pose pose;
  for (size_t f = 0; f < r.solved.times_s.size(); ++f) {
    if (r.solved.times_s[f] < t0 || r.solved.times_s[f] >= t1) continue;
    solve::pose_at(skel, r.solved, static_cast<int>(f), pose);
    const std::vector<math::Mat4> world = skeleton::compute_world(skel, pose);
    double lowest = 1e9;
    for (size_t j = 0; j < feet.size(); ++j)
      if (feet[j]) lowest = std::min(lowest, math::translation_of(world[j]).y());
    h.push_back(lowest);
  }
  std::sort(h.begin(), h.end());
  return h[h.size() / 2];
}

// As `keyrig pose MODEL CLIP.bvh`: mocap, no depth repair, offline, feet locked by default.
pipeline::PoseOptions options(const Rig& rig, pipeline::GroundMode ground) {
  return {.depth = pipeline::DepthMode::None, .ground = ground, .rest_sole_height_m = rig.sole};
}

// A rig's standing foot height is its lowest foot joint's height above its mesh's lowest point, in
// the rest pose. girl.glb's rest pose is mid-run (right foot joint 0.372 m up): its left foot,
// on the ground, counts. The robot's mesh reaches 2 cm below y = 0 at rest: its soles, 4.5 cm
// under its foot joints, go on the floor. Without a mesh the foot joints stand on y = 0.
TEST(GroundPlacement, StandingFootHeightIsTheAnkleAboveTheSole) {
  const struct {
    const char* model;
    double expected_m;
  } cases[] = {{"gltf/girl.glb", 0.038}, {"gltf/CesiumMan.glb", 0.086}, {"gltf/robot_quaternius.glb", 0.045}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.model);
    const Rig rig = read_rig(c.model);
    const auto legs = filter::humanoid_legs(rig.skel, keypoints::match_humanoid(rig.skel));
    ASSERT_EQ(legs.size(), 2u);
    ASSERT_TRUE(rig.sole.has_value());
    std::printf("[ground] %s: lowest rest vertex %+.4f m, standing foot height %.4f m\n", c.model, *rig.sole,
                filter::standing_foot_height(rig.skel, legs, rig.sole));
    EXPECT_NEAR(filter::standing_foot_height(rig.skel, legs, rig.sole), c.expected_m, 0.002);
    EXPECT_EQ(filter::standing_foot_height(rig.skel, legs, std::nullopt), 0.0);
  }
  const Rig girl = read_rig("gltf/girl.glb");
  const auto legs = filter::humanoid_legs(girl.skel, keypoints::match_humanoid(girl.skel));
  EXPECT_NEAR(math::translation_of(girl.skel.rest_world()[static_cast<size_t>(legs[1].foot)]).y(), 0.372, 0.002);
  EXPECT_TRUE(std::isnan(filter::standing_foot_height(girl.skel, {}, girl.sole)));
}

// A source held in 3D, per frame: the rig's lowest foot goes to the standing height plus the
// scaled lift of the subject's ankle; a frame without a finite foot or lift keeps the previous
// offset. ankle_lift: the lowest confident ankle above its 10th percentile over frames.
TEST(GroundPlacement, HeldOffsetsPutTheLowestFootAtTheSubjectsLift) {
  std::vector<std::vector<Vec3>> tracks(2, std::vector<Vec3>(4));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double left[] = {0.30, 0.25, nan, 0.40}, right[] = {0.35, 0.20, nan, 0.50};
  for (size_t f = 0; f < 4; ++f) tracks[0][f] = Vec3(0.0, left[f], 0.0), tracks[1][f] = Vec3(0.0, right[f], 0.0);
  const std::vector<double> lift = {0.0, 0.1, 0.0, nan};
  const std::vector<double> o = filter::held_ground_offsets(tracks, 0.1, lift, 2.0);
  ASSERT_EQ(o.size(), 4u);
  EXPECT_NEAR(o[0], 0.1 - 0.30, 1e-12);
  EXPECT_NEAR(o[1], 0.1 + 2.0 * 0.1 - 0.20, 1e-12);
  EXPECT_NEAR(o[2], o[1], 1e-12);  // no foot: held
  EXPECT_NEAR(o[3], o[1], 1e-12);  // no lift: held
  // Leading frames without a foot take the first offset found; none at all: empty.
  tracks[0][0].y() = tracks[1][0].y() = nan;
  EXPECT_NEAR(filter::held_ground_offsets(tracks, 0.1, lift, 2.0)[0], 0.1 + 2.0 * 0.1 - 0.20, 1e-12);
  for (auto& t : tracks)
    for (Vec3& p : t) p.y() = nan;
  EXPECT_TRUE(filter::held_ground_offsets(tracks, 0.1, lift, 2.0).empty());
  keypoints::KeypointClip clip;
  clip.names = {"left_ankle", "right_ankle"};
  for (int f = 0; f < 20; ++f) {
    clip.times_s.push_back(f / 30.0);
    clip.positions.push_back(Vec3(0.0, 0.10 + 0.01 * f, 0.0));
    clip.positions.push_back(Vec3(0.0, 0.50, 0.0));
    clip.confidence.push_back(f == 7 ? 0.0f : 1.0f);
    clip.confidence.push_back(f == 7 ? 0.0f : 1.0f);
  }
  const std::vector<double> l = filter::ankle_lift(clip, 0.5);
  ASSERT_EQ(l.size(), 20u);
  EXPECT_NEAR(l[19], 0.01 * 19 - 0.01, 1e-12);  // the 10th percentile of the 19 seen: the 2nd lowest, 0.11
  EXPECT_TRUE(std::isnan(l[7]));
  clip.names = {"a", "b"};
  EXPECT_TRUE(filter::ankle_lift(clip, 0.5).empty());
}

// The offset: the `quantile` of the per-frame lowest foot, so a foot in the air (the other one
// standing, or both in a jump) does not move it, and a lone glitch below the floor does not set it.
TEST(GroundPlacement, OffsetIsTheLowQuantileOfThePerFrameLowestFoot) {
  std::vector<std::vector<Vec3>> tracks(2);
  for (int f = 0; f < 100; ++f) {
    const double stance = 0.30 + 0.001 * (f % 10);  // 0.300 … 0.309 m
    const double swing = 0.30 + 0.2 * std::sin(std::numbers::pi * (f % 20) / 20.0);
    const bool jump = f >= 60 && f < 80;  // both feet 0.5 m up
    tracks[f % 40 < 20 ? 0 : 1].push_back(Vec3(0.0, jump ? 0.8 : stance, 0.01 * f));
    tracks[f % 40 < 20 ? 1 : 0].push_back(Vec3(0.0, jump ? 0.9 : swing + 0.001, 0.0));
  }
  tracks[0][5].y() = -1.0;  // one glitch
  // Standing at 0.1 m: the stance foot 0.2 m up, so the rig goes down by about 0.2 m.
  const double offset = filter::ground_offset(tracks, 0.1, {.quantile = 0.2});
  EXPECT_NEAR(offset, -0.202, 0.0015);
  // The minimum is the glitch's.
  EXPECT_NEAR(filter::ground_offset(tracks, 0.1, {.quantile = 0.0}), 1.1, 1e-12);
  EXPECT_EQ(filter::ground_offset({}, 0.1), 0.0);
  EXPECT_FALSE(filter::GroundPlacementParams{.quantile = 1.5}.validate());
  // A shift in the parent's frame: a root under a 90° Z-up node with scale 2.
  math::Mat4 world_from_parent = math::Mat4::Identity();
  world_from_parent.block<3, 3>(0, 0) = 2.0 * math::Mat3(Eigen::AngleAxisd(-std::numbers::pi / 2, Vec3::UnitX()));
  const Vec3 local = filter::local_shift(world_from_parent, Vec3(0.0, 0.3, 0.0));
  EXPECT_LT((world_from_parent.block<3, 3>(0, 0) * local - Vec3(0.0, 0.3, 0.0)).norm(), 1e-12);
  EXPECT_NEAR(local.z(), 0.15, 1e-12);  // Z up in the parent, halved by its scale
}

class GroundMeasure : public ::testing::TestWithParam<std::string> {};

TEST_P(GroundMeasure, MocapWalksStandOnTheRigsFloor) {
  const Rig rig_skel = read_rig(GetParam());
  const skeleton::Skeleton& skel = rig_skel.skel;
  const bool robot = GetParam() == "gltf/robot_quaternius.glb";
  const auto legs = filter::humanoid_legs(skel, keypoints::match_humanoid(skel));
  // Tolerances scale with the rig as the contact thresholds do (FootLockParams::for_rig): the
  // robot's legs are 1.9 times a person's, and so are its steps.
  const double size = std::max(1.0, filter::leg_length(skel, legs) / filter::kReferenceLegLengthM);
  for (const Clip& c : {kWalk, kBandai}) {
    SCOPED_TRACE(c.path);
    const keypoints::KeypointClip clip = read_clip(c, skel);
    auto keep = pipeline::pose_clip(skel, clip, {}, {}, {}, options(rig_skel, pipeline::GroundMode::Keep));
    auto placed = pipeline::pose_clip(skel, clip, {}, {}, {}, options(rig_skel, pipeline::GroundMode::Default));
    ASSERT_TRUE(keep && placed);
    EXPECT_EQ(keep->ground, pipeline::GroundMode::Keep);
    EXPECT_EQ(keep->ground_offset_m, 0.0);
    EXPECT_EQ(placed->ground, pipeline::GroundMode::Place);
    EXPECT_EQ(placed->feet, pipeline::FeetMode::Lock);
    const FeetHeights k = measure(skel, rig_skel.sole, clip, *keep, rig_skel.meshes),
                      p = measure(skel, rig_skel.sole, clip, *placed, rig_skel.meshes);
    long contacts = 0;
    for (const auto& leg : placed->contact)
      for (bool in : leg) contacts += in ? 1 : 0;
    std::printf("[ground] %-26s %-46s lowest foot keep %+.3f m, placed %+.3f m; mean in the subject's contact "
                "frames keep %+.3f / %+.3f, placed %+.3f / %+.3f m (left / right), in the locked frames placed "
                "%+.3f / %+.3f m; root offset %+.3f m; rig "
                "contact foot-frames %ld of %d (size x%.2f); mesh's lowest vertex keep %+.3f (min %+.3f), placed "
                "%+.3f (min %+.3f) m (10th percentile over frames)\n",
                GetParam().c_str(), c.path, k.lowest_m, p.lowest_m, k.foot_mean_m[0], k.foot_mean_m[1],
                p.foot_mean_m[0], p.foot_mean_m[1], p.lock_mean_m[0], p.lock_mean_m[1], placed->ground_offset_m, contacts, 2 * clip.frame_count(), size,
                k.sole_q10_m, k.sole_min_m, p.sole_q10_m, p.sole_min_m);
    // What a viewer shows, the foot meshes' lowest vertex: within 2 cm of y = 0 on 90% of the
    // frames, never more than 3 cm through (per rig size). Feet with no keypoints of their own are
    // kept level under the lock (filter/foot_level.hpp); pitched with the shin, the robot's 30 cm
    // feet put a toe or heel 0.2–0.4 m through the floor, CesiumMan's 2.5 cm.
    EXPECT_NEAR(p.sole_q10_m, 0.0, 0.02 * size);
    EXPECT_GT(p.sole_min_m, -0.03 * size);
    EXPECT_GT(k.sole_q10_m, 0.04);  // before: the soles floated 4–15 cm
    // Feet on the floor: the lowest foot at most 2 cm through it, each standing foot on average
    // within [-1, +3] cm of its standing height (heel strike and heel rise lift the ankle), both
    // scaled with the rig.
    EXPECT_GT(p.lowest_m, -0.02 * size);
    EXPECT_LT(p.lowest_m, 0.02 * size);
    for (int foot = 0; foot < 2; ++foot) {
      EXPECT_GT(p.foot_mean_m[foot], -0.01 * size) << foot;
      EXPECT_LT(p.foot_mean_m[foot], 0.03 * size) << foot;
    }
    // Both feet stand on one floor while locked (FootLocker::set_floor): on average within 1 cm of
    // each other per rig size. With each foot held where its contact began, the robot's right foot
    // stood 3.4 cm above its left on 02_01 (+5.0 vs +1.6 cm); now 1.5 cm (+1.3 vs −0.2).
    EXPECT_LT(std::abs(p.lock_mean_m[0] - p.lock_mean_m[1]), 0.01 * size);
    // The lock holds the feet for a good part of a walk (a foot stands about 60% of a gait cycle;
    // with the human thresholds the robot's lock found 50 of 686 foot-frames on 02_01).
    EXPECT_GT(contacts, 2 * clip.frame_count() / 4);
    if (robot) {
      EXPECT_GT(k.lowest_m, 0.1);  // before: the robot floated
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Humanoids, GroundMeasure,
                         ::testing::Values("gltf/robot_quaternius.glb", "gltf/CesiumMan.glb", "gltf/girl.glb"),
                         [](const auto& param_info) {
                           std::string n = param_info.param.substr(5);
                           return n.substr(0, n.find('.'));
                         });

// The offset is vertical and the same on every frame: the rig's motion is otherwise the one solved
// (with the feet free every joint moves by exactly the offset or not at all), and the robot's
// IK-target feet, which are not below its hips, come along.
TEST(GroundPlacement, OffsetMovesTheWholeRigStraightUp) {
  const Rig rig_skel = read_rig("gltf/robot_quaternius.glb");
  const skeleton::Skeleton& skel = rig_skel.skel;
  const keypoints::KeypointClip clip = read_clip(kWalk, skel);
  pipeline::PoseOptions keep = options(rig_skel, pipeline::GroundMode::Keep);
  keep.feet = pipeline::FeetMode::Free;
  pipeline::PoseOptions place = keep;
  place.ground = pipeline::GroundMode::Place;
  auto a = pipeline::pose_clip(skel, clip, {}, {}, {}, keep);
  auto b = pipeline::pose_clip(skel, clip, {}, {}, {}, place);
  ASSERT_TRUE(a && b);
  EXPECT_LT(b->ground_offset_m, -0.1);  // the robot floated 0.14 m
  EXPECT_TRUE(b->contact.empty());      // feet free: no lock
  const Vec3 up(0.0, b->ground_offset_m, 0.0);
  double worst = 0.0;
  int moved = 0;
  skeleton::Pose pa, pb;
  for (int f = 0; f < clip.frame_count(); f += 7) {
    solve::pose_at(skel, a->solved, f, pa);
    solve::pose_at(skel, b->solved, f, pb);
    const auto ja = skeleton::joint_positions(skel, pa), jb = skeleton::joint_positions(skel, pb);
    moved = 0;
    for (size_t j = 0; j < ja.size(); ++j) {
      const Vec3 d = jb[j] - ja[j];
      worst = std::max(worst, std::min(d.norm(), (d - up).norm()));
      moved += (d - up).norm() < 1e-9 ? 1 : 0;
    }
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GE(moved, skel.joint_count() - 4);
  for (const char* foot : {"Foot.L", "Foot.R"}) {
    const int j = skel.find(foot);
    ASSERT_GE(j, 0) << foot;
    solve::pose_at(skel, a->solved, 100, pa);
    solve::pose_at(skel, b->solved, 100, pb);
    EXPECT_NEAR(skeleton::joint_positions(skel, pb)[static_cast<size_t>(j)].y() -
                    skeleton::joint_positions(skel, pa)[static_cast<size_t>(j)].y(),
                b->ground_offset_m, 1e-9);
  }
}

// A jump leaves the ground: the offset does not follow the feet up, offline nor in a stream (its
// running offset; the jump comes after 1.25 s, when the offset is settling).
TEST(GroundPlacement, JumpsStillLeaveTheGround) {
  const Rig rig_skel = read_rig("gltf/CesiumMan.glb");
  const skeleton::Skeleton& skel = rig_skel.skel;
  const keypoints::KeypointClip walk = read_clip(kWalk, skel);
  for (auto mode : {filter::FilterMode::Offline, filter::FilterMode::Stream}) {
    SCOPED_TRACE(mode == filter::FilterMode::Stream ? "stream" : "offline");
    keypoints::KeypointClip clip = walk;
    pipeline::PoseOptions o = options(rig_skel, pipeline::GroundMode::Place);
    o.filter = mode;
    auto flat = pipeline::pose_clip(skel, clip, {}, {}, {}, o);
    const int a = 150, n = 60;  // frames 150–209 (0.5 s at 120 fps) lifted by up to 30 cm
    for (int f = a; f < a + n; ++f) {
      const double lift = 0.30 * std::sin(std::numbers::pi * (f - a) / n);
      for (int p = 0; p < clip.point_count(); ++p)
        clip.positions[static_cast<size_t>(f * clip.point_count() + p)].y() += lift;
    }
    auto r = pipeline::pose_clip(skel, clip, {}, {}, {}, o);
    ASSERT_TRUE(flat && r) << r.error().to_string();
    EXPECT_EQ(r->ground, pipeline::GroundMode::Place);
    EXPECT_NEAR(r->ground_offset_m, flat->ground_offset_m, 0.01);
    const FeetHeights h = measure(skel, rig_skel.sole, clip, *r);
    for (size_t k = 0; k < 2; ++k) {
      EXPECT_FALSE(r->contact[k][static_cast<size_t>(a + n / 2)]) << k;
      EXPECT_GT(h.height[k][static_cast<size_t>(a + n / 2)], 0.15) << "foot " << k;
    }
    // Offline over the whole walk; the stream from 1 s on (before, it still stands at the
    // subject's root height, the robot's and CesiumMan's up to 5 cm off).
    double lowest = 1e9;
    for (size_t k = 0; k < 2; ++k)
      for (size_t f = mode == filter::FilterMode::Stream ? 120 : 0; f < h.height[k].size(); ++f)
        lowest = std::min(lowest, h.height[k][f]);
    std::printf("[ground] CesiumMan <- CMU 02_01 with a 30 cm jump, %s: offset %+.3f m (without the jump %+.3f), lowest foot %+.3f m\n",
                mode == filter::FilterMode::Stream ? "stream" : "offline", r->ground_offset_m, flat->ground_offset_m, lowest);
    EXPECT_GT(lowest, -0.02);
  }
}

// A live stream that runs for a long time and then sees its floor move for good (a re-levelled
// tracker, a step onto a stage: here every point 20 cm up after 9 minutes) puts the rig back on
// its floor within seconds, without a jump: the running estimates look back
// StreamPoseConfig::memory_s (20 s), and the floor's refit is approached, not jumped to. Before,
// the estimates held every frame since the start: a minute of the new floor was 10% of the 0.1
// quantile's samples and the ground fit was not due again until frame 32,768, so the rig floated
// 20 cm for good (the unbounded memory below).
TEST(GroundPlacement, LongStreamFollowsAFloorThatMoves) {
  const Rig demo = demo_rig();
  ASSERT_TRUE(demo.sole);
  constexpr double kRaiseAt = 540.0, kEnd = 600.0;
  keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.duration_s = kEnd, .fps = 30.0});
  for (size_t f = 0; f < clip.times_s.size(); ++f)
    if (clip.times_s[f] >= kRaiseAt)
      for (int p = 0; p < clip.point_count(); ++p) clip.positions[f * static_cast<size_t>(clip.point_count()) + static_cast<size_t>(p)].y() += 0.20;
  for (double memory : {20.0, std::numeric_limits<double>::infinity()}) {
    pipeline::PoseOptions o{.filter = filter::FilterMode::Stream, .rest_sole_height_m = demo.sole};
    o.stream_memory_s = memory;
    auto r = pipeline::pose_clip(demo.skel, clip, {}, {}, {}, o);
    ASSERT_TRUE(r) << r.error().to_string();
    const double before = lowest_foot_median(demo.skel, *r, kRaiseAt - 30.0, kRaiseAt), after = lowest_foot_median(demo.skel, *r, kEnd - 15.0, kEnd + 1.0);
    std::printf("[ground] demo character <- MediaPipe demo streamed %.0f s, every point +0.20 m from %.0f s, memory %.0f s: "
                "lowest foot joint median %+.4f m before, %+.4f m over the last 15 s; offset %+.3f m\n",
                kEnd, kRaiseAt, memory, before, after, r->ground_offset_m);
    // Without a jump: the floor's refit is approached at 5 cm/s (StreamPoseConfig::level_speed_mps;
    // × the root scale, 1.1, on the rig), so the 1 s medians after the raise never move by more
    // than 8 cm from one second to the next (it dropped 22 cm in one frame before).
    double largest_change = 0.0;
    for (double t = kRaiseAt + 1.0; t + 2.0 <= kEnd; t += 1.0)
      largest_change = std::max(largest_change, std::abs(lowest_foot_median(demo.skel, *r, t + 1.0, t + 2.0) - lowest_foot_median(demo.skel, *r, t, t + 1.0)));
    std::printf("  largest change of the 1 s medians after the raise: %.4f m\n", largest_change);
    EXPECT_LT(largest_change, 0.08);
    if (std::isfinite(memory)) EXPECT_NEAR(after, before, 0.02);
    else EXPECT_GT(after - before, 0.15);  // what the unbounded estimates do
  }
}

// With a bounded memory a refit can find no tilt: 40 s without a foot standing still (running,
// feet badly tracked) leave the 20 s window without a standing sample. The levelling then keeps the last
// fitted floor. It used to slide back to none (here a 0.9 m shift: the clip is moved down as
// MediaPipe's hip-centred world landmarks are), which the placement made up for, so when the feet
// came back the level climbed back and the rig stood a metre above its floor.
TEST(GroundPlacement, LevellingSurvivesAWindowWithoutStandingFeet) {
  const Rig demo = demo_rig();
  ASSERT_TRUE(demo.sole);
  keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.duration_s = 120.0, .fps = 30.0});
  for (math::Vec3& p : clip.positions) p.y() -= 0.9;
  const std::vector<int> feet_points = filter::layout_foot_points(clip);
  ASSERT_FALSE(feet_points.empty());
  // 40–80 s: foot points shaking by 8 cm per axis, so that none stands still (slower than
  // GroundParams::max_speed_mps) even after the stream's smoothing.
  std::mt19937 rng(3);
  std::normal_distribution<double> shake(0.0, 0.08);
  for (size_t f = 0; f < clip.times_s.size(); ++f)
    if (clip.times_s[f] >= 40.0 && clip.times_s[f] < 80.0)
      for (int p : feet_points)
        clip.positions[f * static_cast<size_t>(clip.point_count()) + static_cast<size_t>(p)] += math::Vec3(shake(rng), shake(rng), shake(rng));
  pipeline::PoseOptions o{.filter = filter::FilterMode::Stream, .rest_sole_height_m = demo.sole};
  auto r = pipeline::pose_clip(demo.skel, clip, {}, {}, {}, o);
  ASSERT_TRUE(r) << r.error().to_string();
  const double before = lowest_foot_median(demo.skel, *r, 25.0, 40.0), after = lowest_foot_median(demo.skel, *r, 105.0, 120.5);
  std::printf("[ground] demo character <- MediaPipe demo 0.9 m down, feet shaking at 40-80 s, stream: lowest foot "
              "joint median %+.4f m at 25-40 s, %+.4f m at 105-120 s\n", before, after);
  EXPECT_NEAR(after, before, 0.03);
}

// A refit that turns the floor is approached with the lever arm counted: a tilt about the
// tracker's origin moves a subject standing 4 m out by about angle × 4 m, so shift and tilt
// together may move the foot points by at most StreamPoseConfig::level_speed_mps (5 cm/s). The
// demo subject stands on a 3 × 3 grid of spots 1 m apart, 3 s on each (the floor fit needs
// standing feet spread over the floor), 4 m in front of the tracker; after 60 s the camera is
// pitched 8° more (every point turned about the tracker's origin). The input jumps there; the
// levelling then turns its floor over the next refits. Counting the shift alone (no lever arm),
// the feet moved up to 3.9 mm per frame, 2.3 × the limit.
TEST(GroundPlacement, StreamLevelRefitMovesTheFeetAtMostLevelSpeed) {
  const Rig demo = demo_rig();
  ASSERT_TRUE(demo.sole);
  constexpr double kFps = 30.0, kPitchAt = 60.0, kEnd = 120.0, kDwell = 3.0;
  keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.duration_s = kEnd, .fps = kFps});
  const math::Quat pitch(Eigen::AngleAxisd(8.0 * std::numbers::pi / 180.0, Vec3::UnitX()));
  const size_t np = static_cast<size_t>(clip.point_count());
  auto settled = [&](double t) { return std::fmod(t, kDwell) >= 1.0 && (t < kPitchAt || t >= kPitchAt + 1.0); };
  for (size_t f = 0; f < clip.times_s.size(); ++f) {
    const int spot = static_cast<int>(clip.times_s[f] / kDwell) % 9;
    const Vec3 at(spot % 3 - 1.0, 0.0, spot / 3 - 1.0 - 4.0);
    for (size_t p = 0; p < np; ++p) {
      Vec3& x = clip.positions[f * np + p];
      x += at;
      if (clip.times_s[f] >= kPitchAt) x = pitch * x;
    }
  }
  const std::vector<int> feet = filter::layout_foot_points(clip);
  ASSERT_FALSE(feet.empty());
  pipeline::PoseOptions o{.filter = filter::FilterMode::Stream, .rest_sole_height_m = demo.sole};
  auto r = pipeline::pose_clip(demo.skel, clip, {}, {}, {}, o);
  ASSERT_TRUE(r) << r.error().to_string();
  // The levelled foot points' centroid, per frame (prepared: after cleaning, depth and levelling).
  auto centroid = [&](const keypoints::KeypointClip& c, size_t f) {
    Vec3 sum = Vec3::Zero();
    for (int p : feet) sum += c.positions[f * np + static_cast<size_t>(p)];
    return Vec3(sum / static_cast<double>(feet.size()));
  };
  // Per frame, how far the prepared centroid moved beyond the input's own motion, over the frames
  // that stand still (not the first second on a new spot: the cleaning's catch-up after a 1 m
  // move still steps 3–4 mm at 0.6 s; nor the second after the pitch).
  double largest = 0.0, levelling_moved = 0.0;
  for (size_t f = 1; f < clip.times_s.size(); ++f) {
    if (!settled(clip.times_s[f]) || !settled(clip.times_s[f - 1])) continue;
    const double own = (centroid(clip, f) - centroid(clip, f - 1)).norm();
    const double step = (centroid(r->prepared, f) - centroid(r->prepared, f - 1)).norm();
    largest = std::max(largest, step - own);
    if (clip.times_s[f] >= kPitchAt) levelling_moved += step;
  }
  const double cap = 0.05 / kFps;
  std::printf("[ground] demo character standing 4 m out, camera pitched 8 deg more at 60 s, stream: the levelling "
              "moved the feet %.3f m after the pitch, largest step beyond the input's %.2f mm/frame (level speed %.2f)\n",
              levelling_moved, 1000.0 * largest, 1000.0 * cap);
  EXPECT_GT(levelling_moved, 0.1);  // the refits turned the floor: the limit was in play
  EXPECT_LT(largest, 1.2 * cap);
}

// Defaults: keypoints and mocap through a built-in map are placed on a rig with a mesh, offline,
// in streams and with depth auto; rigs without a sole height keep the root height.
TEST(GroundPlacement, DefaultsByInput) {
  const Rig rig_skel = read_rig("gltf/CesiumMan.glb");
  const skeleton::Skeleton& skel = rig_skel.skel;
  const keypoints::KeypointClip clip = read_clip(kWalk, skel);
  // Depth auto (monocular trackers) is placed too: the gravity prior puts the subject on its
  // floor, not the rig on its own (MonocularKeypointsStandOnTheRigsFloor).
  pipeline::PoseOptions automatic = options(rig_skel, pipeline::GroundMode::Default);
  automatic.depth = pipeline::DepthMode::Auto;
  auto a = pipeline::pose_clip(skel, clip, {}, {}, {}, automatic);
  ASSERT_TRUE(a) << a.error().to_string();
  EXPECT_EQ(a->ground, pipeline::GroundMode::Place);
  // Streams too, by a running offset (StreamPlacementSettlesWithoutAJump).
  pipeline::PoseOptions stream = options(rig_skel, pipeline::GroundMode::Default);
  stream.filter = filter::FilterMode::Stream;
  auto s = pipeline::pose_clip(skel, clip, {}, {}, {}, stream);
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->ground, pipeline::GroundMode::Place);
  EXPECT_LT(s->ground_offset_m, -0.03);  // CesiumMan floats on this walk (offline: −0.053 m)
  stream.ground = pipeline::GroundMode::Keep;
  auto sk = pipeline::pose_clip(skel, clip, {}, {}, {}, stream);
  ASSERT_TRUE(sk) << sk.error().to_string();
  EXPECT_EQ(sk->ground, pipeline::GroundMode::Keep);
  EXPECT_EQ(sk->ground_offset_m, 0.0);
  // Without a sole height (a rig without a mesh, or a caller that does not pass it) the default
  // keeps the root: putting the foot joints on y = 0 would sink a mesh by its ankle height.
  pipeline::PoseOptions no_sole = options(rig_skel, pipeline::GroundMode::Default);
  no_sole.rest_sole_height_m.reset();
  auto n = pipeline::pose_clip(skel, clip, {}, {}, {}, no_sole);
  ASSERT_TRUE(n) << n.error().to_string();
  EXPECT_EQ(n->ground, pipeline::GroundMode::Keep);
  auto with_sole = pipeline::pose_clip(skel, clip, {}, {}, {}, options(rig_skel, pipeline::GroundMode::Default));
  ASSERT_TRUE(with_sole) << with_sole.error().to_string();
  EXPECT_EQ(with_sole->ground, pipeline::GroundMode::Place);
}

// Monocular keypoints (depth auto: MediaPipe-33, Human3.6M-17) are placed by default as mocap is.
// Until 2026-12-20 they kept the subject's root height, scaled: the gravity prior puts the subject
// on its own floor, but the root scale (the rig's hip height above its floor against the subject's
// hip → knee → ankle) scales the subject's ankle height on top, and a lifter's floor is at its
// ankle points. The built-in MediaPipe demo (heels and toes on y = 0, feet planted throughout)
// then stood the demo character's soles 6.7 cm up; video2bvh's dance (H36M-17, no heel points)
// sank CesiumMan's 3.9 cm (10th percentile over frames).
TEST(GroundPlacement, MonocularKeypointsStandOnTheRigsFloor) {
  // Soles: the feet meshes' lowest vertex above the rest pose's, per frame, sorted.
  auto soles_of = [](const skeleton::Skeleton& skel, std::span<const skin::SkinnedMesh> meshes, double rest_sole,
                     const pipeline::PoseResult& r) {
    const std::vector<bool> feet = filter::foot_joints(skel, filter::humanoid_legs(skel, r.map.match));
    std::vector<double> soles;
    skeleton::Pose pose;
    for (size_t f = 0; f < r.solved.times_s.size(); ++f) {
      solve::pose_at(skel, r.solved, static_cast<int>(f), pose);
      soles.push_back(skin::lowest_vertex_height(skel, meshes, skeleton::compute_world(skel, pose), feet).value_or(1e9) -
                      rest_sole);
    }
    std::sort(soles.begin(), soles.end());
    return soles;
  };
  {
    const Rig demo = demo_rig();
    ASSERT_TRUE(demo.sole);
    const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({});
    for (auto ground : {pipeline::GroundMode::Keep, pipeline::GroundMode::Default}) {
      auto r = pipeline::pose_clip(demo.skel, clip, {}, {}, {}, {.ground = ground, .rest_sole_height_m = demo.sole});
      ASSERT_TRUE(r) << r.error().to_string();
      const std::vector<double> s = soles_of(demo.skel, demo.meshes, *demo.sole, *r);
      const double median = s[s.size() / 2];
      std::printf("[ground] demo character <- MediaPipe demo, %s: soles median %+.4f m (min %+.4f, max %+.4f), offset %+.3f\n",
                  ground == pipeline::GroundMode::Keep ? "keep" : "default", median, s.front(), s.back(), r->ground_offset_m);
      if (ground == pipeline::GroundMode::Keep) {
        EXPECT_GT(median, 0.05);  // what the default did before
      } else {
        EXPECT_EQ(r->ground, pipeline::GroundMode::Place);
        EXPECT_LT(std::abs(median), 0.01);
        EXPECT_GT(s.front(), -0.01);
      }
    }
  }
  {
    const Rig rig = read_rig("gltf/CesiumMan.glb");
    pipeline::KeypointSourceOptions ko;
    ko.units = "mm";
    ko.up = "+z";
    auto clip = pipeline::read_keypoint_source(test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy"), ko, rig.skel);
    ASSERT_TRUE(clip) << clip.error().to_string();
    // The dance's pelvis is held in 3D, so the rig is placed per frame (filter::held_ground_offsets):
    // soles 10th / 50th / 90th percentile offline −0.0 / −0.0 / +2.5 cm, streamed −0.0 / 0.0 /
    // +12.0 cm (one offset for the clip, before the height from the feet: −0.5 / +1.6 / +13.0 and
    // −2.0 / +4.8 / +23.1 cm).
    for (const filter::FilterMode mode : {filter::FilterMode::Offline, filter::FilterMode::Stream})
      for (auto ground : {pipeline::GroundMode::Keep, pipeline::GroundMode::Default}) {
        if (mode == filter::FilterMode::Stream && ground == pipeline::GroundMode::Keep) continue;
        auto r = pipeline::pose_clip(rig.skel, *clip, {}, {}, {},
                                     {.filter = mode, .ground = ground, .rest_sole_height_m = rig.sole});
        ASSERT_TRUE(r) << r.error().to_string();
        EXPECT_EQ(r->depth, pipeline::DepthMode::Auto);
        const std::vector<double> s = soles_of(rig.skel, rig.meshes, rig.sole.value_or(0.0), *r);
        const double q10 = s[s.size() / 10], median = s[s.size() / 2], q90 = s[s.size() * 9 / 10];
        std::printf("[ground] CesiumMan <- video2bvh dance (H36M-17), %s, %s: soles 10th percentile %+.4f m, median %+.4f, "
                    "90th percentile %+.4f, offset %+.3f\n",
                    mode == filter::FilterMode::Stream ? "stream" : "offline", ground == pipeline::GroundMode::Keep ? "keep" : "default",
                    q10, median, q90, r->ground_offset_m);
        if (ground == pipeline::GroundMode::Keep) {
          EXPECT_LT(q10, -0.03);  // sunk, before
        } else {
          EXPECT_LT(std::abs(q10), 0.01);
          EXPECT_LT(std::abs(median), 0.01);
          EXPECT_LT(q90, mode == filter::FilterMode::Stream ? 0.15 : 0.05);
        }
      }
  }
}

// Which feet are kept level: those the map does not drive that stand in the rest pose. The girl's
// right foot (up and pointing down in her mid-run rest pose) is not; a MediaPipe clip's heel and
// toe points drive the feet, so none is.
TEST(GroundPlacement, FeetToLevel) {
  const Rig girl = read_rig("gltf/girl.glb");
  const auto legs = filter::humanoid_legs(girl.skel, keypoints::match_humanoid(girl.skel));
  const keypoints::KeypointClip walk = read_clip(kWalk, girl.skel);
  auto h36m = pipeline::plan_pose(girl.skel, walk, {}, 0.5, {});
  ASSERT_TRUE(h36m) << h36m.error().to_string();
  EXPECT_EQ(pipeline::feet_to_level(girl.skel, legs, h36m->plan), (std::vector<bool>{true, false}));
  const keypoints::KeypointClip mp = demo::synthesize_mediapipe_clip();
  auto mediapipe = pipeline::plan_pose(girl.skel, mp, {}, 0.5, {});
  ASSERT_TRUE(mediapipe) << mediapipe.error().to_string();
  EXPECT_EQ(pipeline::feet_to_level(girl.skel, legs, mediapipe->plan), (std::vector<bool>{false, false}));
  const Rig cesium = read_rig("gltf/CesiumMan.glb");
  const auto cesium_legs = filter::humanoid_legs(cesium.skel, keypoints::match_humanoid(cesium.skel));
  auto c = pipeline::plan_pose(cesium.skel, read_clip(kWalk, cesium.skel), {}, 0.5, {});
  ASSERT_TRUE(c) << c.error().to_string();
  EXPECT_EQ(pipeline::feet_to_level(cesium.skel, cesium_legs, c->plan), (std::vector<bool>{true, true}));
}

// The stream levels feet as offline does: the robot's soles stay near the floor in a stream too
// (its root kept with --ground keep, so measured against the foot joints).
TEST(GroundPlacement, StreamKeepsFeetLevelToo) {
  const Rig rig = read_rig("gltf/robot_quaternius.glb");
  const keypoints::KeypointClip clip = read_clip(kWalk, rig.skel);
  pipeline::PoseOptions stream = options(rig, pipeline::GroundMode::Keep);
  stream.filter = filter::FilterMode::Stream;
  auto r = pipeline::pose_clip(rig.skel, clip, {}, {}, {}, stream);
  ASSERT_TRUE(r) << r.error().to_string();
  const FeetHeights h = measure(rig.skel, rig.sole, clip, *r, rig.meshes);
  // Level feet: the soles sit at the foot joints' height (within 2 cm per rig size), not 0.2–0.4 m
  // below them as a foot pitched with the shin put them.
  std::printf("[ground] robot stream: lowest foot joint %+.3f m, soles 10th percentile %+.3f (min %+.3f) m\n",
              h.lowest_m, h.sole_q10_m, h.sole_min_m);
  EXPECT_GT(h.sole_min_m, h.lowest_m - 0.04);
}

// A stream is placed by a running offset (StreamPoseConfig::place_feet): minus the running 0.1
// quantile of the lowest foot's height above standing height, used from 0.5 s on, approached at
// 5 cm/s at most (× the rig's leg scale). The built-in MediaPipe demo (8 s at 30 fps, feet
// planted) floated its character 6.5–7.4 cm in a stream before. The root never moves by more than
// the cap per frame on top of the motion. CMU 02_01 onto the robot: its IK-target feet move too.
TEST(GroundPlacement, StreamPlacementSettlesWithoutAJump) {
  const Rig demo = demo_rig();
  ASSERT_TRUE(demo.sole);
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.duration_s = 8.0, .fps = 30.0});
  pipeline::PoseOptions o{.filter = filter::FilterMode::Stream, .ground = pipeline::GroundMode::Keep, .rest_sole_height_m = demo.sole};
  auto keep = pipeline::pose_clip(demo.skel, clip, {}, {}, {}, o);
  o.ground = pipeline::GroundMode::Default;
  auto placed = pipeline::pose_clip(demo.skel, clip, {}, {}, {}, o);
  ASSERT_TRUE(keep && placed);
  EXPECT_EQ(placed->ground, pipeline::GroundMode::Place);
  const std::vector<bool> feet = filter::foot_joints(demo.skel, filter::humanoid_legs(demo.skel, placed->map.match));
  auto soles_after = [&](const pipeline::PoseResult& r, double t0) {
    std::vector<double> s;
    skeleton::Pose pose;
    for (size_t f = 0; f < r.solved.times_s.size(); ++f) {
      if (r.solved.times_s[f] < t0) continue;
      solve::pose_at(demo.skel, r.solved, static_cast<int>(f), pose);
      s.push_back(skin::lowest_vertex_height(demo.skel, demo.meshes, skeleton::compute_world(demo.skel, pose), feet).value_or(1e9) - *demo.sole);
    }
    std::sort(s.begin(), s.end());
    return s[s.size() / 2];
  };
  const double before = soles_after(*keep, 2.0), after = soles_after(*placed, 2.0);
  // How much the placement moved the root from one frame to the next (the motion itself is the same).
  double largest_step = 0.0;
  for (size_t f = 1; f < placed->solved.root_translations.size(); ++f) {
    const double d = (placed->solved.root_translations[f] - keep->solved.root_translations[f]).y() -
                     (placed->solved.root_translations[f - 1] - keep->solved.root_translations[f - 1]).y();
    largest_step = std::max(largest_step, std::abs(d));
  }
  std::printf("[ground] demo character <- MediaPipe demo, stream: soles median from 2 s on keep %+.4f m, placed %+.4f m; "
              "offset %+.3f m, largest step of it %.2f mm/frame\n",
              before, after, placed->ground_offset_m, largest_step * 1e3);
  EXPECT_GT(before, 0.05);
  EXPECT_LT(std::abs(after), 0.01);
  const auto legs = filter::humanoid_legs(demo.skel, placed->map.match);
  const double leg_scale =  // 1.05 for the demo character: its legs are longer than 0.8 m
      filter::FootLockParams::for_rig(demo.skel, legs).max_release_speed_mps / filter::FootLockParams{}.max_release_speed_mps;
  EXPECT_LE(largest_step, leg_scale * 0.05 / 30.0 + 1e-9);
  EXPECT_GT(largest_step, 0.0);

  // A live stream often starts before the subject is in view: nothing confident for the first
  // second, the rig held at its rest height. Those frames do not count (they used to: 30 of the
  // 241 samples at 0 pulled the running 0.1 quantile, and the offset, to 0).
  keypoints::KeypointClip late = clip;
  for (size_t i = 0; i < static_cast<size_t>(30 * late.point_count()); ++i) late.confidence[i] = 0.0f;
  auto late_placed = pipeline::pose_clip(demo.skel, late, {}, {}, {}, o);
  ASSERT_TRUE(late_placed) << late_placed.error().to_string();
  std::printf("[ground] same, nothing seen for the first second: offset %+.3f m (seen throughout %+.3f m)\n",
              late_placed->ground_offset_m, placed->ground_offset_m);
  EXPECT_NEAR(late_placed->ground_offset_m, placed->ground_offset_m, 0.005);

  // The robot's feet are IK targets under the armature, not under the hips: they move with the
  // offset too (or they would float 12 cm, as with --ground keep).
  const Rig robot = read_rig("gltf/robot_quaternius.glb");
  const keypoints::KeypointClip walk = read_clip(kWalk, robot.skel);
  for (auto ground : {pipeline::GroundMode::Keep, pipeline::GroundMode::Default}) {
    pipeline::PoseOptions ro = options(robot, ground);
    ro.filter = filter::FilterMode::Stream;
    auto r = pipeline::pose_clip(robot.skel, walk, {}, {}, {}, ro);
    ASSERT_TRUE(r) << r.error().to_string();
    const FeetHeights h = measure(robot.skel, robot.sole, walk, *r);
    std::vector<double> lowest;  // per frame from 1.5 s on, the lower foot joint above standing height
    for (size_t f = 180; f < h.height[0].size(); ++f) lowest.push_back(std::min(h.height[0][f], h.height[1][f]));
    std::sort(lowest.begin(), lowest.end());
    const double q10 = lowest[lowest.size() / 10];
    std::printf("[ground] robot <- CMU 02_01, stream, %s: lowest foot joint 10th percentile from 1.5 s on %+.3f m, offset %+.3f m\n",
                ground == pipeline::GroundMode::Keep ? "keep" : "default", q10, r->ground_offset_m);
    if (ground == pipeline::GroundMode::Keep) EXPECT_GT(q10, 0.08);
    else EXPECT_LT(std::abs(q10), 0.02 * 1.92);  // × the robot's size, as GroundMeasure
  }
}


// MediaPipe's world landmarks are about the hips: the floor is about 0.9 m below y = 0. A live
// stream used to keep that until its first floor fit (32 frames), then jump every point 0.9 m up
// at once; the running estimates after the levelling (the placement's quantile, the foot lock's
// floors) still held the frames from before, so the demo character floated up to 0.59 m above
// its floor and no foot contact was found for the first 20 s. When the feet did not stand still
// at the start (here they shake for 30 s), the rig stood 0.84 m deep, was placed up slowly, and
// jumped 0.96 m up when the floor was first found (at 40 s), floating for 30 s more. Now the
// frames are shifted by a provisional floor (each frame's lowest foot point, median) until then,
// and a first floor found late is approached, not jumped to.
TEST(GroundPlacement, StreamFromHipCentredLandmarksStandsFromTheStart) {
  const Rig demo = demo_rig();
  ASSERT_TRUE(demo.sole);
  for (double shake_until : {0.0, 30.0}) {
    keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.duration_s = 90.0, .fps = 30.0});
    for (math::Vec3& p : clip.positions) p.y() -= 0.9;
    const std::vector<int> feet_points = filter::layout_foot_points(clip);
    ASSERT_FALSE(feet_points.empty());
    std::mt19937 rng(3);
    std::normal_distribution<double> shake(0.0, 0.08);  // as LevellingSurvivesAWindowWithoutStandingFeet
    for (size_t f = 0; f < clip.times_s.size(); ++f)
      if (clip.times_s[f] < shake_until)
        for (int p : feet_points)
          clip.positions[f * static_cast<size_t>(clip.point_count()) + static_cast<size_t>(p)] += math::Vec3(shake(rng), shake(rng), shake(rng));
    pipeline::PoseOptions o{.filter = filter::FilterMode::Stream, .rest_sole_height_m = demo.sole};
    // Feet shaking by 8 cm per frame would be taken for steps by the root motion from the feet
    // (the demo's hips stay in place across the floor until it squats): this measures the height.
    o.root_motion = pipeline::RootMotion::Keep;
    auto r = pipeline::pose_clip(demo.skel, clip, {}, {}, {}, o);
    ASSERT_TRUE(r) << r.error().to_string();
    const double settled = lowest_foot_median(demo.skel, *r, 80.0, 90.5);
    double worst = 0.0, least_contact = 1.0;
    for (double t = 2.0; t + 2.0 <= 90.0; t += 2.0) {
      worst = std::max(worst, std::abs(lowest_foot_median(demo.skel, *r, t, t + 2.0) - settled));
      if (t < shake_until + 2.0) continue;
      int in_contact = 0, frames = 0;
      for (size_t f = 0; f < clip.times_s.size(); ++f)
        if (clip.times_s[f] >= t && clip.times_s[f] < t + 2.0) {
          ++frames;
          in_contact += r->contact[0][f] + r->contact[1][f];
        }
      least_contact = std::min(least_contact, in_contact / (2.0 * frames));
    }
    std::printf("[ground] demo character <- MediaPipe demo 0.9 m down (hip-centred), feet shaking for the first %.0f s, stream: "
                "2 s medians of the lowest foot joint from 2 s on within %.3f m of the last 10 s' (%+.3f m); feet in contact "
                "%.0f%% of the frames at least, from %.0f s on\n",
                shake_until, worst, settled, 100.0 * least_contact, shake_until + 2.0);
    EXPECT_LT(worst, 0.05);
    EXPECT_GT(least_contact, 0.9);  // the demo stands throughout
  }
}

}  // namespace
}  // namespace keyrig

namespace keyrig {

// A rig without a mesh (a BVH skeleton) stands on its toes' joints; a foot without toes 8% of its
// leg above the floor (before 2026-12-21 there was no sole at all: the root height was kept and
// the feet of BVH rigs floated 0.19-0.28 m).
TEST(GroundPlacement, AMeshlessRigStandsOnItsToesElseItsAnklesEightPercentOfTheLegUp) {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(skel);
  auto y = [&](const skeleton::Skeleton& s, const char* name) {
    return math::translation_of(s.rest_world()[static_cast<size_t>(s.find(name))]).y();
  };
  const auto with_toes = pipeline::rest_sole_height(*skel, {});
  ASSERT_TRUE(with_toes);
  EXPECT_DOUBLE_EQ(*with_toes, std::min(y(*skel, "LeftToes"), y(*skel, "RightToes")));

  const skeleton::SkeletonDesc full = demo::build_humanoid_desc();
  skeleton::SkeletonDesc desc;
  std::vector<int> index(full.joints.size(), -1);
  for (size_t i = 0; i < full.joints.size(); ++i) {
    if (full.joints[i].name.find("Toes") != std::string::npos) continue;  // leaves: nothing hangs below
    index[i] = static_cast<int>(desc.joints.size());
    desc.joints.push_back(full.joints[i]);
    if (full.joints[i].parent >= 0) desc.joints.back().parent = index[static_cast<size_t>(full.joints[i].parent)];
  }
  auto no_toes = skeleton::build_skeleton(desc);
  ASSERT_TRUE(no_toes) << no_toes.error().to_string();
  const auto ankles = pipeline::rest_sole_height(*no_toes, {});
  ASSERT_TRUE(ankles);
  double expected = 1e9;
  for (const char* side : {"Left", "Right"}) {
    const double foot = y(*no_toes, (std::string(side) + "Foot").c_str());
    expected = std::min(expected, foot - 0.08 * (y(*no_toes, (std::string(side) + "UpperLeg").c_str()) - foot));
  }
  EXPECT_DOUBLE_EQ(*ankles, expected);
  EXPECT_LT(*ankles, *with_toes);  // the demo's toe joints sit 3.5 cm up; ankles 8% of 0.8 m
}

}  // namespace keyrig
