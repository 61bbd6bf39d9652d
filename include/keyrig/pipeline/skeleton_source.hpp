// keyrig/pipeline/skeleton_source.hpp — a posed skeleton (a BVH clip, another rig's animation)
// as a keypoint source.
// Frames and units: world, metres, +Y up (the skeleton's own FK).
#pragma once

#include <span>
#include <vector>

#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::pipeline {

// (Joints named after themselves, for the identity map: io::bvh_to_keypoints.)

// A humanoid skeleton's motion as Human3.6M-17 keypoints, so that any recognised humanoid rig
// takes it through the built-in h36m17 map: pelvis = the midpoint of the upper legs, hips, knees,
// ankles = upper legs, lower legs, feet; spine = spine (or the hips-chest midpoint); thorax = the
// neck joint; neck = the head joint; head_top = the head bone's end; shoulders, elbows, wrists =
// upper arms, lower arms, hands. Points a skeleton lacks get confidence 0. Requires
// match.has_core_bones() (asserted); the rest pose need not be upright (Bandai's lies flat).
keypoints::KeypointClip humanoid_as_h36m(const skeleton::Skeleton& skel, const keypoints::HumanoidMatch& match,
                                         std::span<const skeleton::Pose> poses, double frame_time_s);

}  // namespace keyrig::pipeline
