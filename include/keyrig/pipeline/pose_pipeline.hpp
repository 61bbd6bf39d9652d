// keyrig/pipeline/pose_pipeline.hpp — the end-to-end job behind `keyrig pose`: choose a map for
// a rig and a keypoint clip, solve every frame, and turn the result into a glTF animation.
// Frames and units as in solve/solve.hpp (metres, +Y up, parent_from_joint poses).
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/keypoints/joint_map.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/solve/solve.hpp"

namespace keyrig::pipeline {

struct MapChoice {
  keypoints::JointMap map;
  keypoints::HumanoidMatch match;           // always computed
  std::optional<math::Mat3> body_axes;      // when the rig is recognised as a humanoid
  std::string description;                  // one line for users
};

// True when the keypoints look recorded from this rig: at least two joints, and at least half of
// the rig's joints or half of the points, share names.
bool names_match(const skeleton::Skeleton& skel, const std::vector<std::string>& point_names);

// Chooses the map, in this order: `map_path` when given (read from file); the identity map when
// names_match (a clip recorded from this rig); the
// built-in MediaPipe-33 humanoid map when the clip's layout is mediapipe33 and the rig is
// recognised as a humanoid. Errors: those of the map reader; NotFound when nothing applies
// (the message suggests `keyrig map` and --map).
Result<MapChoice> choose_map(const skeleton::Skeleton& skel, const keypoints::KeypointClip& clip,
                             const std::string& map_path = {});

struct PoseResult {
  MapChoice map;
  solve::SolvePlan plan;
  solve::SolvedClip solved;
};

// Chooses the map, compiles its marker clusters against the clip (keypoints/marker_cluster.hpp)
// and the map against the rig, and solves the clip. `progress(done, total)` as solve_clip.
Result<PoseResult> pose_clip(const skeleton::Skeleton& skel, const keypoints::KeypointClip& clip,
                             const solve::SolveParams& params, const std::string& map_path = {},
                             const std::function<void(int, int)>& progress = {});

// The solved clip as an animation to append: rotation channels for every driven joint and a
// translation channel for the root. Times are shifted to start at 0.
io::NewAnimation to_new_animation(const solve::SolvedClip& solved, const std::string& name);

}  // namespace keyrig::pipeline
