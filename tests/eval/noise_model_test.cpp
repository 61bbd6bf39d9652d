#include "keyrig/eval/noise_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "keyrig/eval/motion_metrics.hpp"
#include "keyrig/keypoints/body_parts.hpp"

namespace keyrig::eval {
namespace {

using keypoints::KeypointClip;
using math::Vec3;

// A still subject: left/right points at ±x, a centre point, 200 frames at 30 fps.
KeypointClip still_clip(int frames = 200) {
  KeypointClip c;
  c.names = {"pelvis", "left_wrist", "right_wrist", "left_ankle", "right_ankle"};
  const Vec3 at[] = {{0, 1, 0}, {0.5, 1, 0.2}, {-0.5, 1, 0.2}, {0.1, 0, 0}, {-0.1, 0, 0}};
  for (int f = 0; f < frames; ++f) {
    c.times_s.push_back(f / 30.0);
    for (const Vec3& p : at) {
      c.positions.push_back(p);
      c.confidence.push_back(1.0f);
    }
  }
  return c;
}

TEST(NoiseModel, GaussianSigmaAndSeedReproducibility) {
  const KeypointClip clean = still_clip(2000);
  NoiseParams p;
  p.position_sigma_m = 0.02;
  auto a = add_noise(clean, p);
  auto b = add_noise(clean, p);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->clip.positions, b->clip.positions);
  p.seed = 2;
  auto c = add_noise(clean, p);
  ASSERT_TRUE(c);
  EXPECT_NE(a->clip.positions, c->clip.positions);
  // Per-axis σ: the mean distance of a 3D Gaussian is σ·2√(2/π).
  auto e = mpjpe(a->clip, clean);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->value, 0.02 * 2.0 * std::sqrt(2.0 / 3.14159265358979), 0.0015);
}

TEST(NoiseModel, DepthScaleActsAlongTheCameraAxisOnly) {
  const KeypointClip clean = still_clip(3);
  NoiseParams p;
  p.position_sigma_m = 0.0;
  p.depth_scale = 0.4;
  p.depth_bias_m = 0.3;
  auto n = add_noise(clean, p);
  ASSERT_TRUE(n);
  // Mean depth of a frame: (0 + 0.2 + 0.2 + 0 + 0) / 5 = 0.08.
  const Vec3 wrist = n->clip.position(1, 1);
  EXPECT_NEAR(wrist.z(), 0.08 + 0.4 * (0.2 - 0.08) + 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(wrist.x(), 0.5);
  EXPECT_DOUBLE_EQ(wrist.y(), 1.0);
}

TEST(NoiseModel, SwapsDropoutsAndTeleportsAreLogged) {
  const KeypointClip clean = still_clip(600);
  NoiseParams p;
  p.position_sigma_m = 0.0;
  p.swap_probability = 0.02;
  p.swap_frames = 4;
  p.dropout_probability = 0.01;
  p.dropout_max_frames = 5;
  p.teleport_probability = 0.01;
  auto n = add_noise(clean, p);
  ASSERT_TRUE(n);
  const NoiseLog& log = n->log;
  EXPECT_GT(log.swap_frame_count, 0);
  EXPECT_GT(log.dropout_count, 0);
  EXPECT_GT(log.teleport_count, 0);
  int dropped = 0, teleported = 0;
  for (int f = 0; f < clean.frame_count(); ++f) {
    for (int q = 0; q < clean.point_count(); ++q) {
      const size_t i = static_cast<size_t>(f * clean.point_count() + q);
      if (log.dropped[i]) {
        ++dropped;
        EXPECT_EQ(n->clip.confidence[i], 0.0f);
        EXPECT_EQ(n->clip.positions[i], Vec3::Zero());
        continue;
      }
      EXPECT_EQ(n->clip.confidence[i], 1.0f);
      if (log.teleported[i]) {
        ++teleported;
        // The teleported point moved by exactly teleport_distance_m from where it (maybe swapped) was.
        const int src = log.swapped[static_cast<size_t>(f)] && q > 0 ? (q % 2 == 1 ? q + 1 : q - 1) : q;
        EXPECT_NEAR((n->clip.positions[i] - clean.position(f, src)).norm(), 0.5, 1e-12);
      } else if (log.swapped[static_cast<size_t>(f)] && q == 1) {
        EXPECT_EQ(n->clip.positions[i], clean.position(f, 2));
      } else if (!log.swapped[static_cast<size_t>(f)]) {
        EXPECT_EQ(n->clip.positions[i], clean.position(f, q));
      }
    }
  }
  EXPECT_EQ(dropped, log.dropout_count);
  EXPECT_EQ(teleported, log.teleport_count);
}

TEST(NoiseModel, ValidateRejectsEveryBadField) {
  const KeypointClip clean = still_clip(3);
  auto bad = [&](auto edit) {
    NoiseParams p;
    edit(p);
    auto r = add_noise(clean, p);
    return !r && r.error().code == ErrorCode::InvalidArgument;
  };
  EXPECT_TRUE(bad([](NoiseParams& p) { p.position_sigma_m = -1; }));
  EXPECT_TRUE(bad([](NoiseParams& p) { p.depth_sigma_m = NAN; }));
  EXPECT_TRUE(bad([](NoiseParams& p) { p.depth_scale = 0; }));
  EXPECT_TRUE(bad([](NoiseParams& p) { p.depth_bias_m = INFINITY; }));
  EXPECT_TRUE(bad([](NoiseParams& p) { p.camera_axis = Vec3::Zero(); }));
  EXPECT_TRUE(bad([](NoiseParams& p) { p.dropout_probability = 1.5; }));
  EXPECT_TRUE(bad([](NoiseParams& p) { p.dropout_max_frames = 0; }));
  EXPECT_TRUE(bad([](NoiseParams& p) { p.swap_probability = -0.1; }));
  EXPECT_TRUE(bad([](NoiseParams& p) { p.swap_frames = 0; }));
  EXPECT_TRUE(bad([](NoiseParams& p) { p.teleport_probability = 2; }));
  EXPECT_TRUE(bad([](NoiseParams& p) { p.teleport_distance_m = -0.5; }));
  EXPECT_FALSE(bad([](NoiseParams&) {}));
}

TEST(BodyParts, MirrorPairsForLayoutsAndRigNames) {
  using keypoints::mirror_pairs;
  using Pairs = std::vector<std::pair<int, int>>;
  EXPECT_EQ(mirror_pairs({"pelvis", "left_hip", "right_hip", "mouth_left", "mouth_right"}), (Pairs{{1, 2}, {3, 4}}));
  EXPECT_EQ(mirror_pairs({"Hips", "LHipJoint", "LeftUpLeg", "RHipJoint", "RightUpLeg", "LowerBack"}),
            (Pairs{{1, 3}, {2, 4}}));
  EXPECT_EQ(mirror_pairs({"Hand_R", "Hand_L", "Spine"}), (Pairs{{1, 0}}));
  EXPECT_EQ(mirror_pairs({"hand.L", "hand.R", "Root"}), (Pairs{{0, 1}}));
  EXPECT_TRUE(mirror_pairs({"LowerBack", "Root", "Left"}).empty());
}

TEST(BodyParts, BodyPartOfNames) {
  using keypoints::BodyPart;
  using keypoints::body_part_of;
  EXPECT_EQ(body_part_of("left_foot_index"), BodyPart::Foot);
  EXPECT_EQ(body_part_of("left_index"), BodyPart::Hand);
  EXPECT_EQ(body_part_of("LeftForeArm"), BodyPart::Arm);
  EXPECT_EQ(body_part_of("UpperLeg_L"), BodyPart::Leg);
  EXPECT_EQ(body_part_of("Hips"), BodyPart::Torso);
  EXPECT_EQ(body_part_of("LHipJoint"), BodyPart::Leg);
  EXPECT_EQ(body_part_of("Neck1"), BodyPart::Head);
  EXPECT_EQ(body_part_of("Spine1"), BodyPart::Torso);
  EXPECT_EQ(body_part_of("LeftToeBase"), BodyPart::Foot);
}

}  // namespace
}  // namespace keyrig::eval
