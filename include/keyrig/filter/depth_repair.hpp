// keyrig/filter/depth_repair.hpp — repairs the depth of monocular keypoints so that bones keep
// calibrated lengths (filter/bone_lengths.hpp).
//
// Camera depth: the coordinate of a point along `depth_axis` (keyrig frame, unit), by default
// keyrig +Z. A monocular tracker sees the subject along that axis: MediaPipe's world landmarks
// have z pointing away from the camera, which the reader turns into keyrig −Z; Human3.6M-style
// lifter output read with `--up +z` has its camera depth (the source's y) on keyrig −Z as well.
// The sign of the axis does not matter to either mode below.
//
// * Scale mode multiplies every point's depth, measured from the frame's root point (the first
//   root of the tree, e.g. the pelvis), by `scale`; the root itself does not move. This undoes a
//   known, hand-tuned depth factor (scale 2.5 undoes a tracker's 0.4).
// * Auto mode walks the point tree parents first (keypoints/point_tree.hpp). Each child keeps its
//   offset from its parent across the camera plane (orthographic model) and gets the depth offset
//   that makes the segment its calibrated length, with the sign of the measured depth offset (the
//   choice closest to the measurement) — or, given the previous repaired frame, the sign of
//   measured + temporal_weight · previous depth offset, so that noise around zero depth does not
//   flip a limb back and forth. A segment already as long as its bone, or a bone without
//   a length, keeps its measured offset. Roots keep their measured position; children follow
//   their parent's repaired position. Points below `min_confidence` are left as they are, and so
//   are their descendants' offsets.
// Metres, keyrig frame; per frame, so usable on a stream.
#pragma once

#include <span>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/filter/bone_lengths.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

struct DepthRepairParams {
  // Unit camera depth axis in keyrig's frame. Default +Z.
  math::Vec3 depth_axis = math::Vec3::UnitZ();
  // Points below this confidence are not repaired and do not anchor their children. Default 0.5.
  double min_confidence = 0.5;
  // Weight of the previous frame's repaired depth offset in the sign choice; ≥ 0, default 0.25.
  // Kept below the depth compression it has to overcome (a wrong sign is given up once the
  // measured offset exceeds temporal_weight × the full one).
  double temporal_weight = 0.25;
  // Errors (InvalidArgument): depth_axis not unit length, min_confidence outside [0, 1],
  // negative temporal_weight.
  [[nodiscard]] Status validate() const;
};

// Per-point parent and calibrated length of the bone ending at it, ready for per-frame use.
struct DepthModel {
  std::vector<int> parents;      // per point, -1 for roots (keypoints/point_tree.hpp)
  std::vector<int> order;        // parents first
  std::vector<double> length_m;  // per point: length of (parent → point); NaN = unknown
  // In place, each non-root point becomes its offset from its parent (children before parents,
  // so that no scratch memory is needed); roots are kept. The repairs then rebuild the tree
  // parents first. `points` has one entry per point (asserted).
  void to_parent_offsets(std::span<math::Vec3> points) const;
};

// Builds the model from a tree and calibrated lengths (BoneLengths.bones must be the tree's
// bones; others are ignored).
DepthModel make_depth_model(const std::vector<int>& parents, const BoneLengths& lengths);

// Auto mode on one frame: `points` and `confidence` have one entry per tree point (asserted);
// `points` is rewritten in place. `previous`: the previous frame's repaired points (same size),
// or empty for the first frame. Does not allocate.
void repair_depth_frame(const DepthModel& model, const DepthRepairParams& params,
                        std::span<const float> confidence, std::span<math::Vec3> points,
                        std::span<const math::Vec3> previous = {});

// Scale mode on one frame: depth relative to point `root` multiplied by `scale`. Does not allocate.
void scale_depth_frame(int root, double scale, const math::Vec3& depth_axis, std::span<math::Vec3> points);

// Whole-clip conveniences (copy the clip). scale_depth takes the tree's first root as the
// reference point (point 0 when `parents` is empty). repair_depth calibrates lengths on the clip
// itself with `length_params`: a quantile a little above the median, because compressed depth
// only shortens segments, but not much above it, because an overestimated length gives a bone
// that lies across the camera plane a phantom depth (0.6 measured best on CMU 02_01, see
// docs/feet-and-depth.md).
// Errors: those of the params' validate(); InvalidArgument when the tree does not match the clip.
Result<keypoints::KeypointClip> repair_depth(const keypoints::KeypointClip& clip, const std::vector<int>& parents,
                                             const DepthRepairParams& params = {},
                                             const BoneLengthParams& length_params = {.quantile = 0.6});
Result<keypoints::KeypointClip> scale_depth(const keypoints::KeypointClip& clip, const std::vector<int>& parents,
                                            double scale, const math::Vec3& depth_axis = math::Vec3::UnitZ());
// repair_depth without the copy: `clip` repaired in place (unchanged on error).
Status repair_depth_in_place(keypoints::KeypointClip& clip, const std::vector<int>& parents,
                             const DepthRepairParams& params = {},
                             const BoneLengthParams& length_params = {.quantile = 0.6});

}  // namespace keyrig::filter
