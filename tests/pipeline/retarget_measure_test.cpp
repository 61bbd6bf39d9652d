// Issue 3: cross-rig retargeting, measured. CMU and Bandai Namco BVH clips become Human3.6M-17
// keypoints (as `keyrig pose` reads a .bvh keypoint source), are posed onto each humanoid model,
// and the median bone-direction error over the map's references (the median of each reference's
// per-frame median) must be at most 2°; no single reference's median may exceed 5°.
#include <gtest/gtest.h>

#include <cstdio>

#include "keyrig/pipeline/evaluate.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/pipeline/rig_file.hpp"
#include "support/data_dir.hpp"

using namespace keyrig;

namespace {

struct ClipFile {
  const char* path;
  const char* units;  // metres per unit: CMU units, or centimetres
};

constexpr ClipFile kClips[] = {
    {"bvh/cmu/02_01.bvh", "0.056444"},
    {"bvh/cmu/131_01.bvh", "0.056444"},
    {"bvh/bandai_namco/dataset-1_walk_normal_001.bvh", "cm"},
    {"bvh/bandai_namco/dataset-1_punch_normal_001.bvh", "cm"},
};

}  // namespace

class RetargetMeasure : public ::testing::TestWithParam<std::string> {};

TEST_P(RetargetMeasure, MedianBoneDirectionErrorAtMostTwoDegrees) {
  auto rig = pipeline::read_rig_file(test::require_data_file("models/" + GetParam()));
  ASSERT_TRUE(rig) << rig.error().to_string();
  for (const ClipFile& c : kClips) {
    SCOPED_TRACE(c.path);
    pipeline::KeypointSourceOptions ko;
    ko.units = c.units;
    auto clip = pipeline::read_keypoint_source(test::require_data_file(c.path), ko, rig->skeleton);
    ASSERT_TRUE(clip) << clip.error().to_string();
    ASSERT_EQ(clip->layout, "h36m17");
    // The solver alone: clean mocap, no cleaning, depth repair or foot lock.
    const pipeline::PoseOptions solver_only{.filter = filter::FilterMode::None,
                                            .depth = pipeline::DepthMode::None,
                                            .feet = pipeline::FeetMode::Free};
    auto posed = pipeline::pose_clip(rig->skeleton, *clip, {}, {}, {}, solver_only);
    ASSERT_TRUE(posed) << posed.error().to_string();
    std::vector<skeleton::Pose> poses(static_cast<size_t>(clip->frame_count()));
    for (size_t f = 0; f < poses.size(); ++f)
      solve::pose_at(rig->skeleton, posed->solved, static_cast<int>(f), poses[f]);
    auto rep = pipeline::evaluate(rig->skeleton, poses, *clip, {});
    ASSERT_TRUE(rep) << rep.error().to_string();
    ASSERT_GE(rep->references.size(), 8u);
    const double median = rep->per_reference_median_deg.median;
    std::string worst;
    double worst_deg = 0.0;
    for (const auto& r : rep->references)
      if (r.error_deg.median > worst_deg) worst_deg = r.error_deg.median, worst = r.label;
    std::printf(
        "[retarget] %-28s %-48s median %.3f deg over %zu references (all samples: median %.3f, p95 "
        "%.2f); "
        "worst reference %s %.2f deg\n",
        GetParam().c_str(), c.path, median, rep->references.size(), rep->direction_deg.median,
        rep->direction_deg.p95, worst.c_str(), worst_deg);
    EXPECT_LE(median, 2.0) << GetParam() << " on " << c.path;
    // No reference is systematically off either: before the root's automatic references started
    // at the rig's hip centre (root_point_on_rig), the hip references of rigs whose root joint
    // sits above the legs were off by 7° (girl) to 60° (greenman) on every frame.
    EXPECT_LE(worst_deg, 5.0) << GetParam() << " on " << c.path << ": " << worst;
  }
}

INSTANTIATE_TEST_SUITE_P(Humanoids, RetargetMeasure,
                         ::testing::Values("gltf/CesiumMan.glb", "gltf/RiggedFigure.glb",
                                           "gltf/robot_quaternius.glb", "gltf/girl.glb",
                                           "gltf/greenman.glb"),
                         [](const auto& param_info) {
                           std::string n = param_info.param.substr(5);
                           return n.substr(0, n.find('.'));
                         });
