#include "keyrig/filter/camera_depth.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "keyrig/filter/depth_gain.hpp"
#include "keyrig/filter/depth_noise.hpp"
#include "keyrig/keypoints/point_tree.hpp"

namespace keyrig::filter {

using math::Vec2;
using math::Vec3;

CameraRepairCounts& CameraRepairCounts::operator+=(const CameraRepairCounts& o) {
  on_ray += o.on_ray;
  ray_missed += o.ray_missed;
  no_pixel += o.no_pixel;
  kept += o.kept;
  frames_without_camera += o.frames_without_camera;
  return *this;
}

CameraRepairCounts repair_depth_camera_frame(const DepthModel& model, const DepthRepairParams& params,
                                             const PinholeCamera& camera, const Vec3* t, const TrackerDepth& tracker,
                                             std::span<const float> confidence, std::span<const Vec2> pixels,
                                             std::span<const float> pixel_confidence, std::span<Vec3> points,
                                             std::span<const Vec3> previous) {
  assert(points.size() == model.parents.size() && confidence.size() == points.size());
  assert(pixels.size() == points.size() && pixel_confidence.size() == points.size());
  assert(previous.empty() || previous.size() == points.size());
  CameraRepairCounts counts;
  const double depth_gain = tracker.gain;
  if (t == nullptr) counts.frames_without_camera = 1;
  const Vec3 centre = t != nullptr ? camera.centre_keyrig(*t) : Vec3::Zero();
  const Vec3 optical = camera.axis_keyrig();
  const double min_conf = params.min_confidence;
  // As repair_depth_frame: measured offsets from the parents, then the tree rebuilt parents first.
  model.to_parent_offsets(points);
  for (int i : model.order) {
    const size_t si = static_cast<size_t>(i);
    const int p = model.parents[si];
    const bool on_image = t != nullptr && pixel_confidence[si] >= min_conf && pixels[si].allFinite();
    if (p < 0) {
      if (on_image && confidence[si] >= min_conf && points[si].allFinite()) {
        const Vec3 d = camera.ray_keyrig(pixels[si]);
        const double s = d.dot(points[si] - centre);
        if (s > 0.0) points[si] = centre + s * d;
      }
      continue;
    }
    const size_t sp = static_cast<size_t>(p);
    const Vec3 offset = points[si];
    const Vec3& parent = points[sp];  // repaired already
    const double length = model.length_m[si];
    if (!(confidence[si] >= min_conf && confidence[sp] >= min_conf) || !std::isfinite(length) || !offset.allFinite()) {
      points[si] = parent + offset;
      ++counts.kept;
      continue;
    }
    // A point missing (not finite) in the previous frame gives no temporal prior.
    Vec3 prev_offset = previous.empty() ? Vec3::Zero() : Vec3(previous[si] - previous[sp]);
    const bool have_prev = !previous.empty() && prev_offset.allFinite();
    if (!have_prev) prev_offset.setZero();
    if (!on_image) {
      points[si] = parent + orthographic_depth_offset(
                                offset, optical, length,
                                (depth_gain * offset + params.temporal_weight * prev_offset).dot(optical),
                                params.full_depth_evidence, tracker);
      ++counts.no_pixel;
      continue;
    }
    const Vec3 d = camera.ray_keyrig(pixels[si]);
    const double vote = (depth_gain * offset + params.temporal_weight * prev_offset).dot(d);
    const Vec3 to_centre = centre - parent;
    const double b = d.dot(to_centre);
    const double disc = b * b - (to_centre.squaredNorm() - length * length);
    if (disc >= 0.0) {
      const double h = std::sqrt(disc);
      // Along the ray from its point nearest to the parent (s = -b), the roots are at ±h. The
      // vote, as a distance along the ray from there: where the measured depth offset from the
      // parent along the optical axis (undone by depth_gain) puts the child, plus temporal_weight
      // × where the previous frame's was, both measured from that point (as the orthographic rule
      // measures both from the camera plane). The root on its side when the vote reaches
      // full_ray_evidence · h, else the proportional point between them (depth_from_vote).
      const double along = d.dot(optical);  // > 0 for a ray in front of the camera
      const double mid_depth = (centre - b * d - parent).dot(optical);
      const double measured_u = (depth_gain * offset.dot(optical) - mid_depth) / along;
      const double previous_u = have_prev ? (prev_offset.dot(optical) - mid_depth) / along : 0.0;
      const double vote_u = along > 0.0 ? measured_u + params.temporal_weight * previous_u : 0.0;
      const double s = -b + depth_from_vote(vote_u, h, params.full_ray_evidence);
      if (s > 0.0) {
        points[si] = centre + s * d;
        ++counts.on_ray;
        continue;
      }
    }
    // Missed: the point of the sphere nearest to the ray (the bone points at its 2D point as
    // closely as its length allows).
    const Vec3 nearest = centre - b * d - parent;
    const double dist = nearest.norm();
    points[si] = parent + (dist > 0.0 ? Vec3((length / dist) * nearest)
                                       : orthographic_depth_offset(offset, d, length, vote, params.full_depth_evidence, tracker));
    ++counts.ray_missed;
  }
  return counts;
}

Status repair_depth_camera_in_place(keypoints::KeypointClip& clip, const std::vector<int>& parents,
                                    const keypoints::ImagePoints& image, const CameraFitParams& camera_params,
                                    const DepthRepairParams& params, const BoneLengthParams& length_params,
                                    PinholeCamera* camera_out, CameraRepairCounts* counts_out, double noise_ratio) {
  KEYRIG_TRY_STATUS(params.validate());
  KEYRIG_TRY_STATUS(camera_params.validate());
  auto calibrated = calibrate_depth_model(clip, parents, length_params);  // checks the tree and length_params
  if (!calibrated) return calibrated.error();
  const DepthModel& model = *calibrated;
  KEYRIG_TRY_STATUS(keypoints::check_image_points(image, clip));
  auto camera = fit_camera(clip, image, camera_params);
  if (!camera) return camera.error();
  const size_t n = static_cast<size_t>(clip.point_count());
  const TrackerDepth tracker{
      .gain = estimate_depth_gain(clip, model, camera->axis_keyrig(), params.min_confidence),
      .noise_ratio = noise_ratio > 0.0 ? noise_ratio
                                       : estimate_depth_noise_ratio(clip, parents, camera->axis_keyrig(), params.min_confidence)};
  CameraRepairCounts counts;
  for (int f = 0; f < clip.frame_count(); ++f) {
    const size_t base = static_cast<size_t>(f) * n;
    const auto points = std::span<Vec3>(clip.positions).subspan(base, n);
    const auto conf = std::span<const float>(clip.confidence).subspan(base, n);
    const auto pixels = std::span<const Vec2>(image.pixels).subspan(base, n);
    const auto pconf = std::span<const float>(image.confidence).subspan(base, n);
    const std::span<const Vec3> previous =
        f > 0 ? std::span<const Vec3>(clip.positions).subspan(base - n, n) : std::span<const Vec3>{};
    Vec3 t;
    const bool fitted = fit_frame_translation(*camera, points, conf, pixels, pconf, params.min_confidence, t);
    counts += repair_depth_camera_frame(model, params, *camera, fitted ? &t : nullptr, tracker, conf, pixels, pconf,
                                        points, previous);
  }
  counts.depth_gain = tracker.gain;
  counts.noise_ratio = tracker.noise_ratio;
  if (camera_out) *camera_out = *camera;
  if (counts_out) *counts_out = counts;
  return Ok{};
}

}  // namespace keyrig::filter
