// Test helper: CMU 02_01 (../shared/data/bvh/cmu, 120 fps, 0.056444 m per unit) as Human3.6M-17
// keypoints (pipeline::humanoid_as_h36m), keyrig frame, metres. Fails the test when the file is
// missing.
#pragma once

#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::test {

keypoints::KeypointClip cmu_walk_h36m();

}  // namespace keyrig::test
