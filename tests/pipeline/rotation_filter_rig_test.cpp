// The rotation filter after the solve on a rig with large rest local rotations: the Quaternius
// robot's legs hang from Body with a 170° rest rotation. Posed from the CMU 02_01 walk, the
// distance from the shin's end to the ankle keypoint barely changes over the walk when the
// solver alone runs; the rotation filter must keep it so (before the swing/twist split was taken
// relative to rest, it swung the legs sideways: a spread of 0.65 m (left) / 0.32 m (right)
// offline and 0.17 / 0.85 m streamed, against 0.07 / 0.07 m for the solver alone).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "keyrig/pipeline/keypoint_source.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/pipeline/rig_file.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "support/data_dir.hpp"

using namespace keyrig;

namespace {

// max − min over the clip of |shin end − root_scale · ankle keypoint| (metres, world frame).
double shin_to_ankle_spread(const skeleton::Skeleton& skel, const pipeline::PoseResult& posed, const char* lower,
                            const char* ankle) {
  const keypoints::KeypointClip& clip = posed.prepared;
  const auto it = std::find(clip.names.begin(), clip.names.end(), ankle);
  EXPECT_NE(it, clip.names.end()) << ankle;
  const int point = static_cast<int>(it - clip.names.begin());
  const int joint = skel.find(lower);
  EXPECT_GE(joint, 0) << lower;
  const math::Vec3& tail = skel.tail_local(joint);
  double lo = 1e9, hi = -1e9;
  for (int f = 0; f < clip.frame_count(); ++f) {
    skeleton::Pose pose;
    solve::pose_at(skel, posed.solved, f, pose);
    const std::vector<math::Mat4> world = skeleton::compute_world(skel, pose);
    const math::Vec4 end = world[static_cast<size_t>(joint)] * math::Vec4(tail.x(), tail.y(), tail.z(), 1.0);
    const double d = (end.head<3>() - posed.solved.root_scale * clip.position(f, point)).norm();
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return hi - lo;
}

}  // namespace

TEST(RotationFilterRig, RobotLegsFollowTheAnklesThroughTheFilter) {
  auto rig = pipeline::read_rig_file(test::require_data_file("models/gltf/robot_quaternius.glb"));
  ASSERT_TRUE(rig) << rig.error().to_string();
  const skeleton::Skeleton& skel = rig->skeleton;
  pipeline::KeypointSourceOptions ko;
  ko.units = "0.056444";
  auto clip = pipeline::read_keypoint_source(test::require_data_file("bvh/cmu/02_01.bvh"), ko, skel);
  ASSERT_TRUE(clip) << clip.error().to_string();
  // Feet free: the foot lock moves the legs on purpose; here only the filter is looked at.
  const pipeline::PoseOptions solver_only{.filter = filter::FilterMode::None,
                                          .depth = pipeline::DepthMode::None,
                                          .feet = pipeline::FeetMode::Free};
  pipeline::PoseOptions offline{.feet = pipeline::FeetMode::Free};
  pipeline::PoseOptions stream{.filter = filter::FilterMode::Stream, .feet = pipeline::FeetMode::Free};
  auto base = pipeline::pose_clip(skel, *clip, {}, {}, {}, solver_only);
  auto off = pipeline::pose_clip(skel, *clip, {}, {}, {}, offline);
  auto str = pipeline::pose_clip(skel, *clip, {}, {}, {}, stream);
  ASSERT_TRUE(base && off && str);
  for (const auto& [lower, ankle] : {std::pair{"LowerLeg.L", "left_ankle"}, std::pair{"LowerLeg.R", "right_ankle"}}) {
    const double b = shin_to_ankle_spread(skel, *base, lower, ankle);
    const double o = shin_to_ankle_spread(skel, *off, lower, ankle);
    const double s = shin_to_ankle_spread(skel, *str, lower, ankle);
    std::printf("[rotation filter rig] robot %s shin end to ankle spread: solver %.3f m, offline %.3f m, stream %.3f m\n",
                lower, b, o, s);
    EXPECT_LT(b, 0.1) << lower;
    EXPECT_LT(o, b + 0.05) << lower;  // measured +0.03 / +0.00 m
    EXPECT_LT(s, b + 0.1) << lower;   // causal lag: measured +0.06 / +0.04 m
  }
}
