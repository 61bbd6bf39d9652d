// A BVH clip's skeleton as the rig (`keyrig pose CLIP.bvh KEYPOINTS -o OUT.bvh`): every real BVH
// in the shared data, whatever its units, up axis and rest pose, takes MediaPipe-33 and
// Human3.6M-17 keypoints through the built-in maps, with no flag. Before, none did: CMU's hands
// and head end in zero-length bones (children and End Sites at the joint's own origin),
// Bandai Namco's rest pose lays every bone along X, video2bvh's solve is Z-up.
#include <gtest/gtest.h>

#include <cstdio>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/pipeline/evaluate.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "support/data_dir.hpp"

using namespace keyrig;

namespace {

class BvhRig : public ::testing::TestWithParam<std::string> {};

double median_error_deg(const skeleton::Skeleton& rig, const keypoints::KeypointClip& clip, double* worst_deg,
                        std::string* worst) {
  const pipeline::PoseOptions solver_only{.filter = filter::FilterMode::None,
                                          .depth = pipeline::DepthMode::None,
                                          .feet = pipeline::FeetMode::Free};
  auto posed = pipeline::pose_clip(rig, clip, {}, {}, {}, solver_only);
  EXPECT_TRUE(posed) << posed.error().to_string();
  if (!posed) return 1e9;
  std::vector<skeleton::Pose> poses(static_cast<size_t>(clip.frame_count()));
  for (size_t f = 0; f < poses.size(); ++f) solve::pose_at(rig, posed->solved, static_cast<int>(f), poses[f]);
  auto rep = pipeline::evaluate(rig, poses, clip, {});
  EXPECT_TRUE(rep) << rep.error().to_string();
  if (!rep) return 1e9;
  EXPECT_GE(rep->references.size(), 10u);
  *worst_deg = 0.0;
  for (const auto& r : rep->references)
    if (r.error_deg.median > *worst_deg) *worst_deg = r.error_deg.median, *worst = r.label;
  return rep->per_reference_median_deg.median;
}

TEST_P(BvhRig, TakesMediaPipeAndH36mKeypointsWithNoFlag) {
  std::string note;
  auto bvh = pipeline::read_bvh_rig(test::require_data_file(GetParam()), "", "", &note);
  ASSERT_TRUE(bvh) << bvh.error().to_string();
  const skeleton::Skeleton& rig = bvh->skeleton;
  // Standing, about a person's height, in metres and +Y up, whatever the file's units and axes.
  const auto match = keypoints::match_humanoid(rig);
  ASSERT_TRUE(match.is_humanoid()) << note;
  EXPECT_EQ(match.found_count(), GetParam().find("cxk") != std::string::npos ? 19 : 21) << note;
  double top = -1e9, bottom = 1e9;
  for (const auto& w : rig.rest_world()) {
    top = std::max(top, math::translation_of(w).y());
    bottom = std::min(bottom, math::translation_of(w).y());
  }
  EXPECT_GT(top - bottom, 1.2) << note;
  EXPECT_LT(top - bottom, 2.2) << note;
  // No bone of zero length left for a map to aim.
  for (int j = 0; j < rig.joint_count(); ++j) EXPECT_GT(rig.tail_local(j).norm(), 1e-5) << rig.name(j) << " " << rig.tail_local(j).transpose();

  auto mediapipe = demo::synthesize_mediapipe_clip();
  pipeline::KeypointSourceOptions lifter{.layout = "h36m17", .units = "mm", .up = "+z"};
  auto h36m = pipeline::read_keypoint_source(test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy"), lifter, rig);
  ASSERT_TRUE(h36m) << h36m.error().to_string();
  // The demo character on the same clips: what the keypoints themselves allow (the lifter's
  // hip line is not square to its spine: every rig's Hips reference 0 is 6.5° off).
  auto demo_rig = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(demo_rig);
  for (const keypoints::KeypointClip* clip : {&mediapipe, &*h36m}) {
    double worst = 0.0, demo_worst = 0.0;
    std::string worst_label, demo_label;
    const double median = median_error_deg(rig, *clip, &worst, &worst_label);
    median_error_deg(*demo_rig, *clip, &demo_worst, &demo_label);
    std::printf("[bvh rig] %-48s %-12s median %.3f deg, worst reference %s %.2f deg (demo character: %s %.2f)\n",
                GetParam().c_str(), clip->layout.c_str(), median, worst_label.c_str(), worst, demo_label.c_str(),
                demo_worst);
    EXPECT_LE(median, 2.0) << clip->layout;
    EXPECT_LE(worst, std::max(5.0, demo_worst + 0.5)) << clip->layout << ": " << worst_label;
  }
}

INSTANTIATE_TEST_SUITE_P(RealFiles, BvhRig,
                         ::testing::Values("bvh/cmu/02_01.bvh", "bvh/cmu/05_06.bvh", "bvh/cmu/131_01.bvh",
                                           "bvh/cmu/131_02.bvh", "bvh/bandai_namco/dataset-1_walk_normal_001.bvh",
                                           "bvh/bandai_namco/dataset-1_bow_normal_001.bvh",
                                           "keypoints/video2bvh_cxk/cxk.bvh"),
                         [](const auto& param_info) {
                           std::string n = param_info.param.substr(param_info.param.rfind('/') + 1);
                           n = n.substr(0, n.find('.'));
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

}  // namespace
