// keyrig/pipeline/bvh_rest.hpp — what a BVH file does not say about its pose: which way is up,
// and whether its rest pose is a pose at all.
//
// BVH has no up axis field: most files are Y-up, some Z-up (video2bvh). And its rest pose (every
// rotation zero) is only what the OFFSETs give: CMU's is a T-pose, but Bandai Namco's lays every
// bone along its joint's local X, so that the figure is a line and the pose lives only in the
// rotations. keyrig reads both from a humanoid's spine (hips → neck, else head; found by
// keypoints::match_humanoid's names), at rest and, when the rest spine lies down, at frame 0.
// Frames and units: the file's own (the guess runs on a clip read as +Y up); lengths do not
// matter (directions only).
#pragma once

#include <optional>
#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::pipeline {

struct BvhUpGuess {
  std::string up = "+y";  // "+y" or "+z" (io::BvhReadOptions::up)
  std::string reason;     // one line for users
};

// `raw`: the file read with up "+y". The spine's file axis: "+z" when the spine rises along +Z
// (its direction's z > 0.5) at rest, or at frame 0 when the rest spine is neither along Y nor Z;
// else "+y" (also for a skeleton without hips and a neck or head, said in `reason`).
BvhUpGuess guess_bvh_up(const io::BvhClip& raw);

// A BVH clip's skeleton made fit to be a rig: when it has humanoid core bones
// (HumanoidMatch::has_core_bones) whose rest pose is not upright, the skeleton with the
// rotations of its most standing frame on its OFFSETs as its rest pose (skeleton::with_rest_pose).
// Most standing: of the first 2000 frames, the one with the largest spine-up component (≥ 0.5)
// times the straightness of the bent-most leg (hip-to-ankle distance over thigh plus shin); the
// rig's leg measure (its hip height at rest) needs straight legs. The frame's translations are
// not taken: they carry the root's travel. The clip's animation keeps its meaning: local
// transforms of the same joints. `*note` (when given) then says so. Otherwise
// the clip's skeleton unchanged. Errors: those of with_rest_pose.
Result<skeleton::Skeleton> bvh_rig_skeleton(const io::BvhClip& clip, std::string* note = nullptr);

}  // namespace keyrig::pipeline
