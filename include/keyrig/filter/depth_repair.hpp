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
//   offset from its parent across the camera plane (orthographic model); its depth offset is a
//   blend of two estimates (orthographic_depth_offset):
//   - the measurement, undone by the clip's depth gain (filter/depth_gain.hpp: 1 for a tracker
//     whose depth is right, 2.5 for one that compresses it to 0.4);
//   - the length's: D = sqrt(L² − |across|²) that makes the segment its calibrated length, on the
//     side of the vote (the measured depth offset × the gain, plus temporal_weight × the previous
//     repaired frame's, so that noise around zero depth does not flip a limb back and forth); a
//     vote of at least full_depth_evidence · D gets all of D, a smaller one the proportional part,
//     so that a bone passing through the camera plane moves through it instead of jumping from −D
//     to +D.
//   The weights are the estimates' inverse variances, the tracker's depth noise being
//   noise_ratio × its across noise (filter/depth_noise.hpp): the length's estimate moves by
//   |across| / D per unit of across noise, the measurement by gain × noise_ratio. A bone pointing
//   along the depth axis therefore keeps its
//   length; one lying across the camera plane, where D is mostly noise in |across|, keeps its
//   measured depth: a tracker with good depth is not made worse (until 2026-12-21 every short bone
//   got the length's depth, which amplified depth noise about 5.5× and made an exact-depth
//   tracker's points less accurate than its noisy input, docs/feet-and-depth.md). A segment
//   measured longer than its bone asks for its measured length (with a gain above 1 its blend
//   then lies between its measured depth and gain × that). Roots keep their measured position; children follow their parent's repaired
//   position. Points below `min_confidence` are left as they are, and so are their descendants'
//   offsets. Bones without a length keep their measured offset.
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
  // Weight of the previous frame's repaired depth offset in the length's sign choice; ≥ 0,
  // default 0.25. A wrong sign is given up once the measured offset × the gain exceeds
  // temporal_weight × the full one.
  double temporal_weight = 0.25;
  // How much of the depth offset the bone's length asks for the vote (in depth-gain-corrected
  // units) must show before all of it is given (a fraction, ≥ 0; default 0.8). Below it the
  // length's estimate is the proportional part, continuous through the camera plane. 0: the full
  // depth on the vote's side always (it jumps by 2D at a sign change). Must exceed
  // temporal_weight when > 0 (else a depth in the proportional zone feeds itself and latches).
  double full_depth_evidence = 0.8;
  // The camera repair's counterpart (filter/camera_depth.hpp), along the child's ray: the two
  // points at the bone's length lie at ±h from the ray's point nearest to the parent, and the
  // vote there is the measured depth offset × the clip's depth gain (compression undone) plus the
  // temporal term, so the natural scale is 1; default 0.8 (1 on exact inputs sits on the edge).
  double full_ray_evidence = 0.8;
  // Errors (InvalidArgument): depth_axis not unit length, min_confidence outside [0, 1],
  // negative temporal_weight, full_depth_evidence or full_ray_evidence, temporal_weight not below
  // a non-zero full_depth_evidence or full_ray_evidence.
  [[nodiscard]] Status validate() const;
};

// What the repair knows of the tracker's depth, measured on its keypoints.
struct TrackerDepth {
  double gain = 1.0;         // measured depth offsets × gain: the compression undone (filter/depth_gain.hpp)
  double noise_ratio = 1.0;  // depth noise / across noise, in the tracker's units (filter/depth_noise.hpp)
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

// The signed depth the repairs give a bone whose length asks for `full` (≥ 0) on either side,
// given a `vote` for a side: `full` on the vote's side when |vote| ≥ full_evidence · full, else
// vote / full_evidence (continuous through 0). full_evidence 0: the side alone.
double depth_from_vote(double vote, double full, double full_evidence);

// The orthographic rule for one bone: `offset` (child − parent, metres) keeps its part across the
// unit `axis`; its depth along the axis becomes the blend of gain × the measured depth and the
// length's depth (D = sqrt(max(length², |offset|²) − |across|²) on the side of `vote`, all of D
// when |vote| ≥ full_depth_evidence · D, else vote / full_depth_evidence), weighted
// D² : |across|² / (gain · noise_ratio)² (see the file comment). A vote that is not finite counts
// as gain × the measured depth offset. tracker.gain and tracker.noise_ratio must be > 0 (asserted).
math::Vec3 orthographic_depth_offset(const math::Vec3& offset, const math::Vec3& axis, double length, double vote,
                                     double full_depth_evidence, const TrackerDepth& tracker = {});

// Auto mode on one frame: `points` and `confidence` have one entry per tree point (asserted);
// `points` is rewritten in place. `tracker`: the clip's depth gain and noise ratio. `previous`: the previous frame's repaired points (same size),
// or empty for the first frame. Does not allocate.
void repair_depth_frame(const DepthModel& model, const DepthRepairParams& params, const TrackerDepth& tracker,
                        std::span<const float> confidence, std::span<math::Vec3> points,
                        std::span<const math::Vec3> previous = {});

// Scale mode on one frame: depth relative to point `root` multiplied by `scale`. Does not allocate.
void scale_depth_frame(int root, double scale, const math::Vec3& depth_axis, std::span<math::Vec3> points);

// Whole-clip conveniences (copy the clip). scale_depth takes the tree's first root as the
// reference point (point 0 when `parents` is empty). repair_depth calibrates lengths on the clip
// itself with `length_params` and estimates its depth gain with them and its depth noise ratio (a
// smoothed clip gives its motion's ratio: filter/depth_noise.hpp): a quantile a little above the median, because compressed depth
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
// Its two halves, for a caller that needs the gain before the repair (filter/root_from_feet.hpp):
// the model with lengths calibrated on the clip (errors: length_params.validate(); InvalidArgument
// when the tree does not match the clip), and the repair with a model and tracker depth measured
// already (errors: params.validate(); InvalidArgument when the model does not match the clip or
// the gain or noise ratio is not a positive number).
Result<DepthModel> calibrate_depth_model(const keypoints::KeypointClip& clip, const std::vector<int>& parents,
                                         const BoneLengthParams& length_params = {.quantile = 0.6});
Status repair_depth_in_place(keypoints::KeypointClip& clip, const DepthModel& model, const TrackerDepth& tracker,
                             const DepthRepairParams& params = {});

}  // namespace keyrig::filter
