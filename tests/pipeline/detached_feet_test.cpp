// Issue 3's IK-target feet: the Quaternius robot's Foot.L/R are children of the armature root
// (Blender IK targets), not of LowerLeg.L/R, and its shoes are skinned to them. Retargeting the
// CMU 02_01 walk must carry the feet with the lower legs: on the solved poses, in the written glTF
// (validator clean, sampled back) and in a BVH written from the robot (Foot joints get 6 channels).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "keyrig/filter/foot_lock.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/pipeline/rig_file.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "support/data_dir.hpp"
#include "support/gltf_validator.hpp"
#include "support/run_cli.hpp"

using namespace keyrig;
using math::Mat4;
using math::Vec3;

namespace {

struct Robot {
  pipeline::RigFile rig;
  keypoints::KeypointClip clip;
};

Robot load() {
  auto rig = pipeline::read_rig_file(test::require_data_file("models/gltf/robot_quaternius.glb"));
  EXPECT_TRUE(rig) << rig.error().to_string();
  pipeline::KeypointSourceOptions ko;
  ko.units = "0.056444";
  auto clip = pipeline::read_keypoint_source(test::require_data_file("bvh/cmu/02_01.bvh"), ko, rig->skeleton);
  EXPECT_TRUE(clip) << clip.error().to_string();
  return {std::move(*rig), std::move(*clip)};
}

struct FootTrack {
  double max_off_rigid_m = 0.0;      // foot origin vs a foot rigidly attached to the lower leg
  double travel_m = 0.0;             // first to last frame
  double ankle_gap_spread_m = 0.0;   // max − min distance from foot origin to the (scaled) ankle point
};

FootTrack track(const skeleton::Skeleton& skel, const std::vector<skeleton::Pose>& poses, int foot, int lower,
                const keypoints::KeypointClip& clip, int ankle_point, double root_scale) {
  FootTrack t;
  const auto& rest = skel.rest_world();
  const Mat4 lower_from_foot = rest[static_cast<size_t>(lower)].inverse() * rest[static_cast<size_t>(foot)];
  Vec3 first = Vec3::Zero(), last = Vec3::Zero();
  double gap_lo = 1e9, gap_hi = -1e9;
  for (size_t f = 0; f < poses.size(); ++f) {
    const std::vector<Mat4> world = skeleton::compute_world(skel, poses[f]);
    const Vec3 p = math::translation_of(world[static_cast<size_t>(foot)]);
    const Vec3 rigid = math::translation_of(Mat4(world[static_cast<size_t>(lower)] * lower_from_foot));
    t.max_off_rigid_m = std::max(t.max_off_rigid_m, (p - rigid).norm());
    if (f == 0) first = p;
    last = p;
    const double gap = (p - root_scale * clip.position(static_cast<int>(f), ankle_point)).norm();
    gap_lo = std::min(gap_lo, gap);
    gap_hi = std::max(gap_hi, gap);
  }
  t.travel_m = (last - first).norm();
  t.ankle_gap_spread_m = gap_hi - gap_lo;
  return t;
}

int point_index(const keypoints::KeypointClip& clip, const std::string& name) {
  const auto it = std::find(clip.names.begin(), clip.names.end(), name);
  return it == clip.names.end() ? -1 : static_cast<int>(it - clip.names.begin());
}

}  // namespace

TEST(DetachedFeet, RobotFeetAreFoundAsDetachedFromTheLowerLegs) {
  auto rig = pipeline::read_rig_file(test::require_data_file("models/gltf/robot_quaternius.glb"));
  ASSERT_TRUE(rig) << rig.error().to_string();
  const skeleton::Skeleton& s = rig->skeleton;
  const keypoints::HumanoidMatch m = keypoints::match_humanoid(s);
  EXPECT_EQ(m[keypoints::HumanBone::LeftLowerLeg], s.find("LowerLeg.L"));
  EXPECT_EQ(m[keypoints::HumanBone::LeftFoot], s.find("Foot.L"));
  EXPECT_EQ(m[keypoints::HumanBone::RightFoot], s.find("Foot.R"));
  const std::vector<keypoints::DetachedBone> d = keypoints::detached_leg_bones(s, m);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].joint, s.find("Foot.L"));
  EXPECT_EQ(d[0].follows, s.find("LowerLeg.L"));
  EXPECT_EQ(d[1].joint, s.find("Foot.R"));
  EXPECT_EQ(d[1].follows, s.find("LowerLeg.R"));
  // The foot lock sees both legs now (it needs a foot on each).
  const std::vector<filter::LegChain> legs = filter::humanoid_legs(s, m);
  ASSERT_EQ(legs.size(), 2u);
  EXPECT_TRUE(legs[0].foot_detached);
}

TEST(DetachedFeet, CmuWalkCarriesTheRobotFeetWithTheLowerLegs) {
  Robot r = load();
  const skeleton::Skeleton& skel = r.rig.skeleton;
  const int ankle_l = point_index(r.clip, "left_ankle"), ankle_r = point_index(r.clip, "right_ankle");
  ASSERT_GE(ankle_l, 0);
  ASSERT_GE(ankle_r, 0);
  const pipeline::PoseOptions solver_only{.filter = filter::FilterMode::None,
                                          .depth = pipeline::DepthMode::None,
                                          .feet = pipeline::FeetMode::Free};
  const pipeline::PoseOptions stream{.filter = filter::FilterMode::Stream};
  for (const int mode : {0, 1, 2}) {
    const bool defaults = mode > 0;
    const char* name = mode == 0 ? "solver" : mode == 1 ? "defaults" : "stream";
    SCOPED_TRACE(mode == 0   ? "solver only"
                 : mode == 1 ? "default options (offline cleaning, rotation filter, foot lock)"
                             : "--filter stream (causal cleaning, rotation filter, foot lock)");
    auto posed = pipeline::pose_clip(skel, r.clip, {}, {}, {},
                                     mode == 0 ? solver_only : mode == 1 ? pipeline::PoseOptions{} : stream);
    ASSERT_TRUE(posed) << posed.error().to_string();
    if (defaults) {
      EXPECT_EQ(posed->feet, pipeline::FeetMode::Lock);
    }
    std::vector<skeleton::Pose> poses(r.clip.times_s.size());
    for (size_t f = 0; f < poses.size(); ++f) solve::pose_at(skel, posed->solved, static_cast<int>(f), poses[f]);
    for (const auto& [foot, lower, ankle] : {std::tuple{"Foot.L", "LowerLeg.L", ankle_l},
                                             std::tuple{"Foot.R", "LowerLeg.R", ankle_r}}) {
      const FootTrack t = track(skel, poses, skel.find(foot), skel.find(lower), posed->prepared, ankle,
                                posed->solved.root_scale);
      std::printf("[detached feet] %s %s: off rigid max %.2e m, travel %.3f m, ankle gap spread %.3f m\n",
                  name, foot, t.max_off_rigid_m, t.travel_m, t.ankle_gap_spread_m);
      // After the rotation filter and the foot lock moved the legs, the feet are put back on them.
      EXPECT_LT(t.max_off_rigid_m, 1e-6) << foot;
      EXPECT_GT(t.travel_m, 0.5) << foot;
      // Moving with the ankle: the foot origin (at the robot's sole, 0.5 m outside the subject's
      // narrower stance) keeps its distance to the ankle point within 15 cm over the whole walk (the
      // shin's twist swings it), where a foot left at rest drifts metres away. Solver only: with
      // the defaults the foot lock moves the legs too (measured 0.14 / 0.16 m); the rotation filter
      // no longer swings them (rotation_filter_rig_test.cpp).
      if (!defaults) {
        EXPECT_LT(t.ankle_gap_spread_m, 0.15) << foot;
      }
    }
  }
}

TEST(DetachedFeet, WrittenGltfIsValidAndMovesTheFeet) {
  Robot r = load();
  const skeleton::Skeleton& skel = r.rig.skeleton;
  auto posed = pipeline::pose_clip(skel, r.clip, {});
  ASSERT_TRUE(posed) << posed.error().to_string();
  const io::NewAnimation anim = pipeline::to_new_animation(posed->solved, "walk");
  for (const char* foot : {"Foot.L", "Foot.R"})
    EXPECT_NE(std::find(anim.translation_joints.begin(), anim.translation_joints.end(), skel.find(foot)),
              anim.translation_joints.end());
  ASSERT_EQ(anim.translations.size(), anim.translation_joints.size() * anim.times_s.size());
  auto model = io::load_gltf(test::require_data_file("models/gltf/robot_quaternius.glb"));
  ASSERT_TRUE(model) << model.error().to_string();
  const std::string out = test::scratch_dir("detached_feet") + "/robot_walk.glb";
  ASSERT_TRUE(io::export_gltf_with_animation(*model, anim, out));
  const test::ValidatorReport v = test::run_gltf_validator(out);
  ASSERT_TRUE(v.ran) << v.messages;
  EXPECT_EQ(v.errors, 0) << v.messages;
  // Read back: the animation moves the feet where pose_at put them.
  auto back = pipeline::read_rig_file(out);
  ASSERT_TRUE(back) << back.error().to_string();
  auto sampled = pipeline::sample_last_animation(skel, *back, r.clip.times_s, r.clip.times_s.front());
  ASSERT_TRUE(sampled) << sampled.error().to_string();
  const int foot = skel.find("Foot.L");
  for (size_t f = 0; f < sampled->size(); f += 37) {
    skeleton::Pose p;
    solve::pose_at(skel, posed->solved, static_cast<int>(f), p);
    const Vec3 want = skeleton::joint_positions(skel, p)[static_cast<size_t>(foot)];
    const Vec3 got = skeleton::joint_positions(skel, (*sampled)[f])[static_cast<size_t>(foot)];
    EXPECT_LT((want - got).norm(), 1e-4) << f;
  }
}

TEST(DetachedFeet, BvhWrittenFromTheRobotGivesTheFeetPositionChannels) {
  Robot r = load();
  const skeleton::Skeleton& skel = r.rig.skeleton;
  auto posed = pipeline::pose_clip(skel, r.clip, {});
  ASSERT_TRUE(posed) << posed.error().to_string();
  const size_t frames = posed->solved.times_s.size();
  ASSERT_GE(frames, 300u);
  std::vector<skeleton::Pose> poses(60);  // every 5th frame of the walk
  for (size_t f = 0; f < poses.size(); ++f) solve::pose_at(skel, posed->solved, static_cast<int>(f * 5), poses[f]);
  io::BvhWriteOptions wo;
  wo.metres_per_unit = 0.01;
  auto text = io::format_bvh(skel, 1.0 / 12.0, poses, wo);
  ASSERT_TRUE(text) << text.error().to_string();
  for (const char* foot : {"Foot.L", "Foot.R"}) {
    const size_t at = text->find(std::string("JOINT ") + foot);
    ASSERT_NE(at, std::string::npos) << foot;
    const size_t ch = text->find("CHANNELS", at);
    EXPECT_EQ(text->substr(ch, 12), "CHANNELS 6 X") << foot;
  }
  const auto* bytes = reinterpret_cast<const std::byte*>(text->data());
  auto back = io::read_bvh_from_memory(std::span<const std::byte>(bytes, text->size()), "robot.bvh",
                                       {.metres_per_unit = 0.01});
  ASSERT_TRUE(back) << back.error().to_string();
  const std::vector<skeleton::Pose> read_poses = io::bvh_frame_poses(*back);
  ASSERT_EQ(read_poses.size(), poses.size());
  for (const char* foot : {"Foot.L", "Foot.R"})
    for (size_t f = 0; f < poses.size(); ++f) {
      const Vec3 want = skeleton::joint_positions(skel, poses[f])[static_cast<size_t>(skel.find(foot))];
      const Vec3 got =
          skeleton::joint_positions(back->skeleton, read_poses[f])[static_cast<size_t>(back->skeleton.find(foot))];
      EXPECT_LT((want - got).norm(), 1e-5) << foot << " frame " << f;
    }
}

TEST(DetachedFeet, CliPosesTheRobotFromABvhClipWithMovingFeet) {
  const std::string robot = test::require_data_file("models/gltf/robot_quaternius.glb");
  const test::CliResult info = test::run_cli({"info", robot});
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("Foot.L is not below LowerLeg.L"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("leftFoot       Foot.L"), std::string::npos) << info.output;
  const std::string out = test::scratch_dir("detached_feet") + "/cli_walk.bvh";
  const test::CliResult pose = test::run_cli({"pose", robot, test::require_data_file("bvh/cmu/02_01.bvh"), "-o", out});
  ASSERT_EQ(pose.exit_code, 0) << pose.output;
  auto bvh = io::read_bvh(out);
  ASSERT_TRUE(bvh) << bvh.error().to_string();
  const int foot = bvh->skeleton.find("Foot.L");
  ASSERT_GE(foot, 0);
  const std::vector<skeleton::Pose> poses = io::bvh_frame_poses(*bvh);
  const Vec3 first = skeleton::joint_positions(bvh->skeleton, poses.front())[static_cast<size_t>(foot)];
  const Vec3 last = skeleton::joint_positions(bvh->skeleton, poses.back())[static_cast<size_t>(foot)];
  EXPECT_GT((last - first).norm(), 0.5);
}
