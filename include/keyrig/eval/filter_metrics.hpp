// keyrig/eval/filter_metrics.hpp — two measures of a filter's output against the clean clip, next
// to eval/motion_metrics.hpp: the jitter of what the filter left of the noise, and the delay read
// from positions rather than velocities.
//
// Clips as in motion_metrics.hpp (metres, +Y up, seconds; same point and frame indices in both;
// a sample counts only where both clips have confidence ≥ min_confidence).
#pragma once

#include <span>

#include "keyrig/core/result.hpp"
#include "keyrig/eval/motion_metrics.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::eval {

// Jitter (mean acceleration magnitude, m/s², as eval::jitter) of the error track estimate −
// reference. Unlike jitter(estimate) it does not include the motion's own acceleration, which at
// 30 fps is already a sixth of 1 cm tracker noise's. Errors: InvalidArgument when shapes differ.
Result<Measure> noise_jitter(const keypoints::KeypointClip& estimate, const keypoints::KeypointClip& reference,
                             double min_confidence = 0.5);

// Delay of `estimate` behind `reference`, in frames: the shift s ∈ [−max_shift, max_shift] that
// minimises the mean position error |estimate(f + s) − reference(f)| over the same reference
// frames [max_shift, n − max_shift) for every shift, refined by a parabola through the three
// errors around the best integer shift. Positive: the estimate lags. Steadier than lag_frames on
// noisy or slow clips (positions carry the motion; velocities there are mostly noise).
// Errors: InvalidArgument when shapes differ, max_shift < 1 or the clip has ≤ 2·max_shift frames.
Result<Measure> position_lag_frames(const keypoints::KeypointClip& estimate, const keypoints::KeypointClip& reference,
                                    int max_shift = 5, double min_confidence = 0.5);

}  // namespace keyrig::eval
