// keyrig/filter/depth_gain.hpp — how much a monocular tracker compresses depth, measured on its
// own keypoints: the depth gain that undoes it (1 for a tracker whose depth is right, 2.5 for one
// whose depth offsets come out 0.4 of their size, the factor people undo by hand).
//
// Over the confident bones of a point tree with calibrated lengths (filter/depth_repair.hpp's
// DepthModel) that point at least 45° out of the camera plane by their length (the depth offset
// their length asks for, sqrt(L² − |across|²), is at least L / √2), the sum of measured |depth
// offsets| against the sum of those asked for; the gain is the inverse of their ratio, clamped to
// [1, 5] (1 before any evidence). Bones nearer the camera plane are left out: their asked-for
// depth is mostly noise in |across| and in the calibrated length (the repair's 0.6 quantile is a
// little long), which reads as compression. From 0.3 L on (the first rule), 1 cm of noise on
// the built-in MediaPipe motion (exact depth) read as a gain of 1.3; from L / √2, 1.06
// (FeetAndDepth.AnExactDepthTrackerIsNotMadeNoisier). A bone that always points into depth (a
// foot towards the camera) is calibrated compressed and reads as no compression: the built-in
// motion with its depth × 0.4 reads 1.4, not 2.5.
// Keyrig frame, metres; `axis` is the unit camera depth axis (sign irrelevant). The accumulator
// takes frames one by one, so a stream can use the gain measured so far; it does not allocate.
#pragma once

#include <span>

#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

class DepthGainEstimate {
 public:
  // One frame (one entry per tree point, asserted), with the model's lengths as they are now.
  void add_frame(const DepthModel& model, const math::Vec3& axis, double min_confidence,
                 std::span<const math::Vec3> points, std::span<const float> confidence);
  // The inverse of measured / asked-for depth, in [1, 5]; 1 before any bone counted.
  [[nodiscard]] double gain() const;

 private:
  double measured_m_ = 0.0;
  double asked_m_ = 0.0;
};

// The whole clip's gain with `model`'s lengths (the model must match the clip's points).
double estimate_depth_gain(const keypoints::KeypointClip& clip, const DepthModel& model, const math::Vec3& axis,
                           double min_confidence);

}  // namespace keyrig::filter
