// keyrig/filter/camera_depth.hpp — monocular depth repair with a pinhole camera: every point is
// put on the camera ray through its 2D image point, at the calibrated bone length from its
// already repaired parent (the perspective counterpart of filter/depth_repair.hpp's auto mode).
//
// Frames and units: keyrig frame, metres (points); camera and image as in filter/camera.hpp.
// Per frame, walking the point tree parents first (keypoints/point_tree.hpp):
// * a root is moved to the point of its ray closest to its measured position (it keeps its
//   measured distance from the camera);
// * a child P with parent Q (repaired) and bone length L: the ray C + s·d (C the optical centre,
//   d the unit ray through the child's pixel) meets the sphere |X − Q| = L where
//   s² + 2s·d·(C − Q) + |C − Q|² − L² = 0. Its two roots (the child nearer to or further from
//   the camera) lie at ±h along the ray from the ray's point nearest to Q. The vote: the depth
//   offset from the parent along the optical axis that depth_gain × the measured one (measured
//   child − measured parent) asks for, as a distance along the ray from that point, plus
//   temporal_weight × the previous repaired frame's, measured the same way: u; the child goes to the root on u's side when
//   |u| ≥ full_ray_evidence · h, else to u / full_ray_evidence (between the roots, on the ray:
//   continuous where the two are hard to tell apart; depth_from_vote). depth_gain undoes the
//   tracker's depth compression: the
//   whole-clip repair estimates it along the optical axis (filter/depth_gain.hpp, 1 to 5);
// * when the ray misses the sphere (the pixel is further from the parent's image than the bone
//   can reach) or meets it behind the camera, the child goes to the point of the sphere nearest
//   to the ray (the bone keeps its length and points at the 2D point as closely as it can; the
//   orthographic rule, measured offset kept, was worse on the projected CMU walk: 60.0 against
//   57.7 mm with the fitted camera, docs/feet-and-depth.md);
// * when the child's 2D point is unconfident, it gets the orthographic rule of
//   filter/depth_repair.hpp along the optical axis, with the same gain; points unconfident in 3D (or with an
//   unconfident parent), and bones without a length, keep their measured offset.
// A frame whose translation cannot be fitted (fewer than 2 points confident in 3D and 2D) gets the
// orthographic rule along the optical axis for every point.
#pragma once

#include <span>

#include "keyrig/core/result.hpp"
#include "keyrig/filter/bone_lengths.hpp"
#include "keyrig/filter/camera.hpp"
#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/keypoints/image_points.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

// What one frame's repair did (counts of non-root points).
struct CameraRepairCounts {
  long on_ray = 0;       // placed on their ray: at the bone length, or between its two such points
  long ray_missed = 0;   // ray missed the sphere: orthographic rule along the ray
  long no_pixel = 0;     // 2D point unconfident (or no frame translation): orthographic rule
  long kept = 0;         // unconfident in 3D or no bone length: measured offset kept
  int frames_without_camera = 0;  // frames whose translation could not be fitted
  double depth_gain = 1.0;        // whole-clip repair: the estimated inverse depth compression
  double noise_ratio = 1.0;       // ... and depth noise / across noise along the optical axis
  CameraRepairCounts& operator+=(const CameraRepairCounts& o);
};

// One frame: `points`, `confidence`, `pixels` and `pixel_confidence` have one entry per tree point
// (asserted); `points` is rewritten in place. `t`: the frame's camera translation
// (fit_frame_translation on the measured points), or nullptr when it could not be fitted.
// `tracker.gain` (≥ 1): measured depth offsets are multiplied by it before the root choice; the
// orthographic fallback takes `tracker` as filter/depth_repair.hpp does.
// `previous`: the previous repaired frame, or empty. params.depth_axis is not used (the rays and
// the optical axis are). Does not allocate.
CameraRepairCounts repair_depth_camera_frame(const DepthModel& model, const DepthRepairParams& params,
                                             const PinholeCamera& camera, const math::Vec3* t, const TrackerDepth& tracker,
                                             std::span<const float> confidence, std::span<const math::Vec2> pixels,
                                             std::span<const float> pixel_confidence, std::span<math::Vec3> points,
                                             std::span<const math::Vec3> previous = {});

// Whole clip, in place: bone lengths calibrated on the clip (as repair_depth), the camera fitted
// (fit_camera), then every frame's translation fitted on its measured points and the frame
// repaired. Errors: those of the params' validate(), check_image_points and fit_camera;
// InvalidArgument when the tree does not match the clip. `camera_out`/`counts_out`: what was
// fitted and done, when not null. `noise_ratio` (filter/depth_noise.hpp): > 0 is taken as given
// (pose_clip passes the one it measured along keyrig Z on the frames as read, before the camera
// is fitted: the two axes differ by the camera's pitch and yaw, 22° on the video2bvh dance); 0
// measures it here along the optical axis on `clip`, which should then not be smoothed.
Status repair_depth_camera_in_place(keypoints::KeypointClip& clip, const std::vector<int>& parents,
                                    const keypoints::ImagePoints& image, const CameraFitParams& camera_params = {},
                                    const DepthRepairParams& params = {},
                                    const BoneLengthParams& length_params = {.quantile = 0.6},
                                    PinholeCamera* camera_out = nullptr, CameraRepairCounts* counts_out = nullptr,
                                    double noise_ratio = 0.0);

}  // namespace keyrig::filter
