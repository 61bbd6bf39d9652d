// keyrig/filter/depth_noise.hpp — how much noisier a monocular tracker's depth is than its
// position across the camera plane, measured on its own jitter.
//
// A lifter or a single-camera tracker guesses depth: it jitters more along the camera's axis than
// across it (video2bvh's Human3.6M-17 dance: 1.5×; a clip corrupted with depth-only noise: any
// amount), while a tracker whose 3D is measured jitters alike in every direction (1×). The depth
// repair (filter/depth_repair.hpp) weighs a bone's measured depth against the depth its length
// asks for by their noise, so it needs this ratio.
//
// The estimate: over the tree's bones whose two points are confident in three consecutive frames,
// the summed |second difference| of the bone's offset along `axis`, against the mean of the
// summed |second differences| along two directions across it. Second differences of a frame
// rate's samples are mostly noise for a tracker (motion is smooth), so measure on the frames as the
// tracker gives them, before any smoothing: smoothed frames give the motion's own ratio. Clamped
// to [0.5, 2]; 1 before any evidence. Beyond 2 the length's estimate dominates the repair anyway,
// and its own error, from the calibrated length, which the weights do not model, costs more than
// the measurement's noise once the cleaning has smoothed it: on CMU 02_01 with depth-only noise
// (ratio ≫ 4) CesiumMan's joints were 19.2 / 21.3 / 22.8 mm off with the ratio capped at 2 / 3 / 4
// (docs/feet-and-depth.md).
//
// Keyrig frame, metres (the ratio has no unit); `axis` the unit camera depth axis (keyrig +Z by
// default, filter/depth_repair.hpp). Frame by frame for streams (allocates only at construction).
#pragma once

#include <span>
#include <vector>

#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

class DepthNoiseEstimate {
 public:
  // `parents`: the point tree (keypoints/point_tree.hpp), one entry per point.
  explicit DepthNoiseEstimate(std::vector<int> parents, const math::Vec3& axis = math::Vec3::UnitZ(),
                              double min_confidence = 0.5);
  // One frame, in order (one entry per point, asserted).
  void add_frame(std::span<const math::Vec3> points, std::span<const float> confidence);
  // Depth noise over across noise, per direction, in [0.5, 2]; 1 before any bone counted.
  [[nodiscard]] double ratio() const;

 private:
  std::vector<int> parents_;
  math::Vec3 axis_, across_a_, across_b_;
  double min_confidence_;
  std::vector<math::Vec3> offsets_[2];  // the last two frames' bone offsets (NaN: not confident)
  int frames_ = 0;       // frames seen, counted up to 2
  bool parity_ = false;  // which of offsets_ holds the older frame
  double depth_ = 0.0, across_ = 0.0;
};

// The whole clip's ratio (the tree must match the clip's points).
double estimate_depth_noise_ratio(const keypoints::KeypointClip& clip, const std::vector<int>& parents,
                                  const math::Vec3& axis = math::Vec3::UnitZ(), double min_confidence = 0.5);

}  // namespace keyrig::filter
