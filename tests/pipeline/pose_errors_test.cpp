// pose_clip's refusals of clips it cannot pose: every keypoint missing or unconfident used to give
// a rest-pose animation and exit 0 (found by a bad-input audit).
#include <gtest/gtest.h>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig {
namespace {

TEST(PoseErrors, AClipWithNoConfidentPointIsOneClearError) {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(skel);
  keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.duration_s = 2.0, .fps = 30.0});
  clip.source = "unseen.json";
  for (const filter::FilterMode mode : {filter::FilterMode::None, filter::FilterMode::Offline, filter::FilterMode::Stream}) {
    SCOPED_TRACE(static_cast<int>(mode));
    // As posed: fine.
    ASSERT_TRUE(pipeline::pose_clip(*skel, clip, {}, {}, {}, {.filter = mode}));
    // Below the threshold everywhere (a tracker's visibility 0.3 against --confidence 0.5).
    keypoints::KeypointClip dim = clip;
    for (float& c : dim.confidence) c = 0.3f;
    auto r = pipeline::pose_clip(*skel, dim, {}, {}, {}, {.filter = mode});
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::NotFound);
    EXPECT_EQ(r.error().where, "unseen.json");
    EXPECT_NE(r.error().message.find("confidence threshold 0.5"), std::string::npos) << r.error().to_string();
    // The same clip with the threshold under its confidence poses.
    EXPECT_TRUE(pipeline::pose_clip(*skel, dim, {.min_confidence = 0.2}, {}, {}, {.filter = mode}));
    // One confident frame is enough: the rest are held from it.
    keypoints::KeypointClip one = dim;
    const size_t np = static_cast<size_t>(one.point_count());
    for (size_t p = 0; p < np; ++p) one.confidence[10 * np + p] = 1.0f;
    EXPECT_TRUE(pipeline::pose_clip(*skel, one, {}, {}, {}, {.filter = mode}));
  }
}

}  // namespace
}  // namespace keyrig
