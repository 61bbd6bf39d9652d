// keyrig/pipeline/rig_file.hpp — a rig read from a file, whatever its format: a skinned glTF
// model (.glb/.gltf, with meshes and animations) or a BVH clip (skeleton + its one animation, no
// mesh). Used by `keyrig eval` and `keyrig render`.
// Frames and units: keyrig's internal frame (metres, +Y up); BVH lengths are scaled by
// `bvh_units` and z-up BVH files are turned upright by `bvh_up` (io/bvh.hpp); a BVH
// whose rest pose does not stand gets its most standing frame's rotations as its rest pose
// (pipeline::read_bvh_rig; pipeline/bvh_rest.hpp).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/skeleton/animation.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"
#include "keyrig/skin/lbs.hpp"

namespace keyrig::pipeline {

struct RigFile {
  std::string path;
  bool is_bvh = false;
  skeleton::Skeleton skeleton;
  std::vector<skin::SkinnedMesh> meshes;        // empty for BVH
  std::vector<skeleton::Animation> animations;  // channels that target the skeleton's joints
  std::string note;  // BVH: the guesses made (units, up axis, rest pose), '\n'-separated lines; empty when none
};

struct RigFileOptions {
  std::string bvh_units;              // as pipeline::parse_units; empty: guessed (pipeline/bvh_units.hpp)
  std::string bvh_up;                 // "+y" or "+z"; empty: guessed (pipeline/bvh_rest.hpp)
};

// Reads by extension (.bvh, else glTF). Errors: those of io::read_bvh / io::load_gltf.
Result<RigFile> read_rig_file(const std::string& path, const RigFileOptions& options = {});

// The poses of `rig` at `times_s` taken from the last animation of `animated`, sampled at
// times_s[f] − time_offset_s (pass times_s.front() for a keypoint clip: `keyrig pose` writes its
// animations from time 0).
// Joints are matched by name: every joint of `rig` must exist in `animated` (its local transforms
// are copied), so ANIMATED may be MODEL itself or a file written from it by `keyrig pose`.
// Errors (`where` = animated.path): NotFound when `animated` has no animation or lacks a joint of
// `rig`; Format when a joint's rest transform differs (rotation by > 1e-3 rad, offset by > 0.1 %
// of the rig's longest, a root's scene transform), since its local transforms would then mean
// something else. Allocates.
Result<std::vector<skeleton::Pose>> sample_last_animation(const skeleton::Skeleton& rig,
                                                          const RigFile& animated,
                                                          std::span<const double> times_s,
                                                          double time_offset_s = 0.0);

}  // namespace keyrig::pipeline
