// keyrig/pipeline/evaluate.hpp — the job behind `keyrig eval`: compare an animated rig with the
// keypoint clip it was (or should have been) posed from, to tell tracker problems (jitter, bone
// length drift, low confidence in the input) from solver problems (direction error, output
// jitter, foot skating in the output).
// Frames and units: keyrig's internal frame (metres, +Y up); see eval/evaluation_report.hpp.
#pragma once

#include <optional>
#include <span>
#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/eval/evaluation_report.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"
#include "keyrig/solve/solve.hpp"

namespace keyrig::pipeline {

struct EvaluateOptions {
  solve::SolveParams params;  // min_confidence (samples below it are not counted) and root_scale
  std::string map_path;       // as `keyrig pose --map`; empty: the map `keyrig pose` would choose
  // Keypoints without root motion of their own (filter/root_from_feet.hpp) are moved by their
  // feet first, as `keyrig pose --root-motion` moves them, so that positions compare. Default: as
  // pose's default, but only when the animation's root joint moves across the floor (more than
  // 1 cm from where it starts; an animation that kept the root in place, as video2bvh's own
  // solve does, is measured against the keypoints as given); Feet: always; Keep: never. (From the
  // keypoints as read: a pose made from cleaned or depth-repaired keypoints was moved a little
  // differently, which counts as error.)
  RootMotion root_motion = RootMotion::Default;
  // The depth mode the pose was made with (PoseOptions::depth, depth_scale): the feet's steps along
  // the depth axis are scaled as pose_clip scales them (Auto: by the depth gain, measured here on
  // the keypoints as read; Scale: by the scale; Default: the layout's).
  DepthMode depth = DepthMode::Default;
  double depth_scale = 1.0;
};

// `poses[f]` is the rig's pose at keypoint frame f (sample_last_animation). Chooses and compiles
// the map as `keyrig pose` does, then measures everything in EvaluationReport. The root scale is
// estimated from the clip as the solver does (or params.root_scale). Positions: the world
// origin of every joint whose map entry has a `point`, against root_scale × that point.
// Errors: those of choose_map / compile_plan / params.validate(); InvalidArgument when
// poses.size() differs from the clip's frame count. Allocates.
Result<eval::EvaluationReport> evaluate(const skeleton::Skeleton& rig,
                                        std::span<const skeleton::Pose> poses,
                                        const keypoints::KeypointClip& clip,
                                        const EvaluateOptions& options);

// The keypoints as `keyrig pose` moved them by their feet (EvaluateOptions::root_motion, depth,
// depth_scale; params.min_confidence), for comparing with an animation: empty when they stay as
// given. `poses`: the animation's poses (any subset of frames: Default moves the keypoints when
// `root_joint`, else joint 0, travels more than 1 cm across the floor in them). Used by evaluate
// and `keyrig render --keypoints`. Errors: those of the depth model and add_root_from_feet.
Result<std::optional<keypoints::KeypointClip>> keypoints_as_posed(const skeleton::Skeleton& rig,
                                                                  std::span<const skeleton::Pose> poses,
                                                                  const keypoints::KeypointClip& input,
                                                                  int root_joint, const EvaluateOptions& options);

// The factor from keypoint metres to rig metres that the solver would use for this clip (the map
// chosen as by `keyrig pose`; params.root_scale when > 0), and in `*root_joint` (when given) the
// plan's root joint (-1: none). Errors: those of choose_map and compile_plan.
Result<double> keypoint_root_scale(const skeleton::Skeleton& rig,
                                   const keypoints::KeypointClip& clip,
                                   const solve::SolveParams& params,
                                   const std::string& map_path = {}, int* root_joint = nullptr);

}  // namespace keyrig::pipeline
