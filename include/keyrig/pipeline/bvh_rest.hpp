// keyrig/pipeline/bvh_rest.hpp — what a BVH file does not say about its pose: which way is up,
// and whether its rest pose is a pose at all.
//
// BVH has no up axis field: most files are Y-up, some Z-up (video2bvh). And its rest pose (every
// rotation zero) is only what the OFFSETs give: CMU's is a T-pose, but Bandai Namco's lays every
// bone along its joint's local X, so that the figure is a line and the pose lives only in the
// rotations. keyrig reads both from a humanoid (keypoints::match_humanoid's names): the up axis
// from its spine (hips → neck, else head) and legs at rest, else in frame 0; a rest pose from its
// most standing frame.
#pragma once

#include <optional>
#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::pipeline {

struct BvhUpGuess {
  std::string up = "+y";   // "+y" or "+z" (io::BvhReadOptions::up)
  bool from_rest = false;  // read from the rest pose (else from frame 0, or the default)
  std::string reason;      // one line for users
};

// `raw`: the file read with up "+y" (file axes; lengths do not matter, directions only). An
// axis, +Y or +Z, is up when the spine rises along it (its direction's component > 0.5) and the
// legs (upper leg → foot, else lower leg), when found, hang against it (< −0.5: a quadruped's
// spine runs level); both: the larger rise. Read at rest (from_rest), else in frame 0, else "+y"
// (said in `reason`, as for a skeleton without hips and a neck or head).
BvhUpGuess guess_bvh_up(const io::BvhClip& raw);

// A BVH clip's skeleton made fit to be a rig (keyrig's frame: metres, +Y up, as read): when it
// has humanoid core bones (HumanoidMatch::has_core_bones) whose rest pose is not upright, the
// skeleton with the rotations of its most standing frame on its OFFSETs as its rest pose
// (skeleton::with_rest_pose), its roots turned about +Y so that it faces +Z. Most standing: of
// the first 2000 frames, the one with the largest spine-up component (≥ 0.5) times the
// straightness of the bent-most leg (hip-to-ankle distance over thigh plus shin); the rig's leg
// measure (its hip height at rest) needs straight legs. The frame's translations are not taken:
// they carry the root's travel. The clip's animation keeps its meaning: local transforms of the
// same joints. `*note` (when given) says what was done, or that no frame stands (then the
// skeleton is returned unchanged). Otherwise the clip's skeleton unchanged, no note. Errors:
// those of with_rest_pose.
Result<skeleton::Skeleton> bvh_rig_skeleton(const io::BvhClip& clip, std::string* note = nullptr);

}  // namespace keyrig::pipeline
