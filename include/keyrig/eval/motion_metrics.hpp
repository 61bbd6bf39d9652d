// keyrig/eval/motion_metrics.hpp — numbers that say how good a motion is: jitter, lag, joint
// position error (MPJPE, Procrustes-aligned MPJPE), bone-length drift and foot skating.
//
// All functions compare or measure keypoints::KeypointClip tracks (keyrig's frame: metres, +Y up,
// times in seconds). Two clips are compared point by point (same index = same point) and frame by
// frame (same index = same instant). A sample counts only where every point involved has
// confidence ≥ `min_confidence` in every clip involved, so dropouts do not masquerade as error.
// `points` selects point indices; empty means all points.
// Each result carries the number of samples it averages (`count`); `value` is NaN when count is 0.
#pragma once

#include <span>
#include <utility>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::eval {

struct Measure {
  double value = 0.0;  // NaN when count == 0
  long count = 0;      // samples averaged
};

// Jitter: mean magnitude of the acceleration (m/s²), from second differences over the clip's own
// times (non-uniform steps allowed), over frames 1 … n−2 and the selected points.
Measure jitter(const keypoints::KeypointClip& clip, std::span<const int> points = {},
               double min_confidence = 0.5);

// Mean per-joint position error (metres) of `estimate` against `reference`.
// Errors: InvalidArgument when point or frame counts differ.
Result<Measure> mpjpe(const keypoints::KeypointClip& estimate, const keypoints::KeypointClip& reference,
                      std::span<const int> points = {}, double min_confidence = 0.5);

// MPJPE after aligning each frame of `estimate` to `reference` by the best similarity transform
// (rotation, translation, uniform scale; Umeyama) over that frame's counted points (≥ 3 needed).
Result<Measure> procrustes_mpjpe(const keypoints::KeypointClip& estimate,
                                 const keypoints::KeypointClip& reference, std::span<const int> points = {},
                                 double min_confidence = 0.5);

// Delay of `estimate` behind `reference`, in frames (sub-frame by parabolic refinement), as the
// shift s ∈ [−max_lag, max_lag] that maximises the normalised correlation
// Σ v_est(f + s)·v_ref(f) / √(Σ|v_est(f + s)|² Σ|v_ref(f)|²) of the selected points' velocities, summed over the same reference frames [max_lag, n − 1 − max_lag) for every
// shift. Positive: the estimate lags. Errors: InvalidArgument when counts differ, max_lag < 1 or
// the clip is shorter than 2·max_lag + 2 frames.
Result<Measure> lag_frames(const keypoints::KeypointClip& estimate, const keypoints::KeypointClip& reference,
                           int max_lag = 10, std::span<const int> points = {}, double min_confidence = 0.5);

// Bone-length drift: for each (a, b) pair, the standard deviation of |p_a − p_b| over the frames
// divided by its mean; the result is the mean over pairs (dimensionless; 0 = rigid bones).
Measure bone_length_drift(const keypoints::KeypointClip& clip, std::span<const std::pair<int, int>> bones,
                          double min_confidence = 0.5);

// Contact frames of one point (a foot): its height above the clip's floor (the 5th percentile of
// that point's height) is below `max_height_m` and its horizontal speed below `max_speed_mps`.
std::vector<bool> contact_frames(const keypoints::KeypointClip& clip, int point, double max_height_m = 0.05,
                                 double max_speed_mps = 0.3, double min_confidence = 0.5);

// Foot skating of `point` over the contact segments given by `contact` (one flag per frame): the
// largest horizontal (XZ) distance the point moves away from where it stood at the start of each
// segment. `value` is the mean over segments (metres); `max` the worst segment.
struct Skating {
  Measure mean_drift;
  double max_drift = 0.0;
};
Result<Skating> foot_skating(const keypoints::KeypointClip& clip, int point, const std::vector<bool>& contact,
                             double min_confidence = 0.5);

}  // namespace keyrig::eval
