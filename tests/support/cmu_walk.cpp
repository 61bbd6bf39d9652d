#include "support/cmu_walk.hpp"

#include <gtest/gtest.h>

#include "keyrig/io/bvh.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/pipeline/skeleton_source.hpp"
#include "support/data_dir.hpp"

namespace keyrig::test {

keypoints::KeypointClip cmu_walk_h36m() {
  auto bvh = io::read_bvh(require_data_file("bvh/cmu/02_01.bvh"), {.metres_per_unit = 0.056444});
  EXPECT_TRUE(bvh.ok());
  if (!bvh.ok()) return {};
  const auto match = keypoints::match_humanoid(bvh->skeleton);
  keypoints::KeypointClip c =
      pipeline::humanoid_as_h36m(bvh->skeleton, match, io::bvh_frame_poses(*bvh), bvh->frame_time_s);
  c.source = "02_01.bvh";
  return c;
}

}  // namespace keyrig::test
