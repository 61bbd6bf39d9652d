// keyrig/demo/synthetic_rig.hpp — procedural rigs of a chosen size, each with a clip recorded
// from itself, for benchmarks (bench/) and solver tests.
//
// Frames and units: keyrig's (math/conventions.hpp): metres, right-handed, +Y up; the rig stands
// on y = 0 facing +Z with its own left side at +X. The rig is a humanoid-like tree: hips (the
// root), a chest with a head, two three-joint arms and legs, then (as the joint count allows)
// five two-joint fingers per hand and toes per foot, a tail chain and one extra leaf that take
// the remainder. Every joint whose only child has children of its own also gets a "<name>_marker"
// leaf 5 cm to the side (a roll/helper bone, or a mocap marker on the segment), so that every
// joint's rotation is observable from the joint positions: the rig's own clip determines every
// joint's world position exactly (tested). Every joint's rest frame is rotated by a
// deterministic, joint-dependent rotation (arbitrary rest rotations) and chains bend at rest.
// The clip: one point per joint, named like the joint (layout "custom", confidence 1), at the
// joint's world origin while every joint swings by up to ±0.35 rad about its own fixed axis and
// the root sways (sinusoids of different frequencies): what a mocap recording of the rig gives.
#pragma once

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/joint_map.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::demo {

inline constexpr int kSyntheticRigMinJoints = 19;
inline constexpr int kSyntheticRigMaxJoints = 1000;

struct SyntheticRig {
  skeleton::Skeleton skeleton;
  // The identity map (keypoints::identity_map): joints with two or more children get full
  // orientation (weighted Wahba: swing and twist), joints with one (leaf) child a swing, the hips
  // the root translation; leaves are not driven (they follow their parent).
  keypoints::JointMap map;
  keypoints::KeypointClip clip;
};

// `joint_count` in [kSyntheticRigMinJoints, kSyntheticRigMaxJoints], `frames` in [1, 10^7],
// `fps` > 0 and finite; otherwise InvalidArgument naming the parameter. Deterministic.
// Allocates (clip: frames × joint_count points).
Result<SyntheticRig> make_synthetic_rig(int joint_count, int frames, double fps = 60.0);

}  // namespace keyrig::demo
