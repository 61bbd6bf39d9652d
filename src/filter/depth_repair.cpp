#include "keyrig/filter/depth_repair.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "keyrig/filter/depth_gain.hpp"
#include "keyrig/filter/depth_noise.hpp"

#include "keyrig/keypoints/point_tree.hpp"

namespace keyrig::filter {

Status DepthRepairParams::validate() const {
  if (!depth_axis.allFinite() || std::abs(depth_axis.norm() - 1.0) > 1e-6)
    return make_error(ErrorCode::InvalidArgument, "depth axis must be a unit vector", "DepthRepairParams");
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "min_confidence must be in [0, 1]", "DepthRepairParams");
  if (!(temporal_weight >= 0.0) || !std::isfinite(temporal_weight))
    return make_error(ErrorCode::InvalidArgument, "temporal_weight must be >= 0", "DepthRepairParams");
  if (!(full_depth_evidence >= 0.0) || !std::isfinite(full_depth_evidence))
    return make_error(ErrorCode::InvalidArgument, "full_depth_evidence must be >= 0", "DepthRepairParams");
  if (!(full_ray_evidence >= 0.0) || !std::isfinite(full_ray_evidence))
    return make_error(ErrorCode::InvalidArgument, "full_ray_evidence must be >= 0", "DepthRepairParams");
  // With the temporal vote at or above the evidence needed, a depth below it feeds itself: it
  // latches on its side whatever is measured.
  if ((full_depth_evidence > 0.0 && temporal_weight >= full_depth_evidence) ||
      (full_ray_evidence > 0.0 && temporal_weight >= full_ray_evidence))
    return make_error(ErrorCode::InvalidArgument,
                      "temporal_weight must be below full_depth_evidence and full_ray_evidence", "DepthRepairParams");
  return Ok{};
}

DepthModel make_depth_model(const std::vector<int>& parents, const BoneLengths& lengths) {
  DepthModel m;
  m.parents = parents;
  m.order = keypoints::point_tree_order(parents);
  m.length_m.assign(parents.size(), std::nan(""));
  for (size_t i = 0; i < lengths.bones.size(); ++i) {
    const auto [a, b] = lengths.bones[i];
    if (b >= 0 && static_cast<size_t>(b) < parents.size() && parents[static_cast<size_t>(b)] == a)
      m.length_m[static_cast<size_t>(b)] = lengths.length_m[i];
  }
  return m;
}

void DepthModel::to_parent_offsets(std::span<math::Vec3> points) const {
  assert(points.size() == parents.size());
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const int p = parents[static_cast<size_t>(*it)];
    if (p >= 0) points[static_cast<size_t>(*it)] -= points[static_cast<size_t>(p)];
  }
}

double depth_from_vote(double vote, double full, double full_evidence) {
  return std::abs(vote) >= full_evidence * full ? std::copysign(full, vote) : vote / full_evidence;
}

math::Vec3 orthographic_depth_offset(const math::Vec3& offset, const math::Vec3& axis, double length, double vote,
                                     double full_depth_evidence, const TrackerDepth& tracker) {
  const double depth_gain = tracker.gain;
  const double measured = offset.dot(axis);
  if (!std::isfinite(vote)) vote = depth_gain * measured;  // a previous frame with a point missing
  const math::Vec3 across = offset - measured * axis;
  const double across2 = across.squaredNorm();
  assert(tracker.gain > 0.0 && tracker.noise_ratio > 0.0);
  // The depth the length asks for; a segment already longer than its bone as measured asks for
  // its measured one (so its blend lies between that and gain × measured: giving it the whole
  // gain, or pulling it back to the bone's length, were both worse on every clip measured).
  const double undone = depth_gain * measured;
  const double full = std::sqrt(std::max(0.0, std::max(length * length, offset.squaredNorm()) - across2));
  // Inverse-variance weights: the length's depth moves by |across| / full per unit of across
  // noise, the measurement by gain × noise_ratio per unit of it.
  const double measured_noise = depth_gain * tracker.noise_ratio;
  const double scaled_across2 = across2 / (measured_noise * measured_noise);
  const double w = full > 0.0 ? full * full / (full * full + scaled_across2) : 0.0;
  return across + (w * depth_from_vote(vote, full, full_depth_evidence) + (1.0 - w) * undone) * axis;
}

void repair_depth_frame(const DepthModel& model, const DepthRepairParams& params, const TrackerDepth& tracker,
                        std::span<const float> confidence, std::span<math::Vec3> points,
                        std::span<const math::Vec3> previous) {
  assert(points.size() == model.parents.size() && confidence.size() == points.size());
  assert(previous.empty() || previous.size() == points.size());
  const math::Vec3& axis = params.depth_axis;
  // Two passes keep the per-frame path allocation-free: offsets from the parents, then rebuilt.
  model.to_parent_offsets(points);
  for (int i : model.order) {
    const size_t si = static_cast<size_t>(i);
    const int p = model.parents[si];
    if (p < 0) continue;
    math::Vec3& offset = points[si];
    const double length = model.length_m[si];
    const bool confident = confidence[si] >= params.min_confidence &&
                           confidence[static_cast<size_t>(p)] >= params.min_confidence;
    if (confident && std::isfinite(length) && offset.allFinite()) {
      double vote = tracker.gain * offset.dot(axis);
      if (!previous.empty())
        vote += params.temporal_weight * (previous[si] - previous[static_cast<size_t>(p)]).dot(axis);
      offset = orthographic_depth_offset(offset, axis, length, vote, params.full_depth_evidence, tracker);
    }
    offset += points[static_cast<size_t>(p)];
  }
}

void scale_depth_frame(int root, double scale, const math::Vec3& depth_axis, std::span<math::Vec3> points) {
  assert(root >= 0 && static_cast<size_t>(root) < points.size());
  const double root_depth = points[static_cast<size_t>(root)].dot(depth_axis);
  for (math::Vec3& q : points) {
    const double d = q.dot(depth_axis) - root_depth;
    q += (scale - 1.0) * d * depth_axis;
  }
}

namespace {

Status check_tree(const keypoints::KeypointClip& clip, const std::vector<int>& parents) {
  if (parents.size() != static_cast<size_t>(clip.point_count()) || parents.empty())
    return make_error(ErrorCode::InvalidArgument,
                      "point tree has " + std::to_string(parents.size()) + " points, clip has " +
                          std::to_string(clip.point_count()),
                      clip.source);
  return Ok{};
}

}  // namespace

Result<DepthModel> calibrate_depth_model(const keypoints::KeypointClip& clip, const std::vector<int>& parents,
                                         const BoneLengthParams& length_params) {
  KEYRIG_TRY_STATUS(length_params.validate());
  KEYRIG_TRY_STATUS(check_tree(clip, parents));
  return make_depth_model(parents, calibrate_bone_lengths(clip, keypoints::point_tree_bones(parents), length_params));
}

Status repair_depth_in_place(keypoints::KeypointClip& clip, const DepthModel& model, const TrackerDepth& tracker,
                             const DepthRepairParams& params) {
  KEYRIG_TRY_STATUS(params.validate());
  KEYRIG_TRY_STATUS(check_tree(clip, model.parents));
  for (const double v : {tracker.gain, tracker.noise_ratio})
    if (!(v > 0.0) || !std::isfinite(v))
      return make_error(ErrorCode::InvalidArgument, "depth gain and noise ratio must be positive numbers", clip.source);
  const size_t n = static_cast<size_t>(clip.point_count());
  for (int f = 0; f < clip.frame_count(); ++f) {
    const size_t base = static_cast<size_t>(f) * n;
    const std::span<const math::Vec3> previous =
        f > 0 ? std::span<const math::Vec3>(clip.positions).subspan(base - n, n) : std::span<const math::Vec3>{};
    repair_depth_frame(model, params, tracker, std::span<const float>(clip.confidence).subspan(base, n),
                       std::span<math::Vec3>(clip.positions).subspan(base, n), previous);
  }
  return Ok{};
}

Status repair_depth_in_place(keypoints::KeypointClip& clip, const std::vector<int>& parents,
                             const DepthRepairParams& params, const BoneLengthParams& length_params) {
  KEYRIG_TRY_STATUS(params.validate());
  auto model = calibrate_depth_model(clip, parents, length_params);
  if (!model) return model.error();
  const TrackerDepth tracker{
      .gain = estimate_depth_gain(clip, *model, params.depth_axis, params.min_confidence),
      .noise_ratio = estimate_depth_noise_ratio(clip, parents, params.depth_axis, params.min_confidence)};
  return repair_depth_in_place(clip, *model, tracker, params);
}

Result<keypoints::KeypointClip> repair_depth(const keypoints::KeypointClip& clip, const std::vector<int>& parents,
                                             const DepthRepairParams& params,
                                             const BoneLengthParams& length_params) {
  keypoints::KeypointClip out = clip;
  KEYRIG_TRY_STATUS(repair_depth_in_place(out, parents, params, length_params));
  return out;
}

Result<keypoints::KeypointClip> scale_depth(const keypoints::KeypointClip& clip, const std::vector<int>& parents,
                                            double scale, const math::Vec3& depth_axis) {
  if (!(scale > 0.0) || !std::isfinite(scale))
    return make_error(ErrorCode::InvalidArgument, "depth scale must be a positive number", "--depth");
  if (!parents.empty()) KEYRIG_TRY_STATUS(check_tree(clip, parents));
  if (clip.point_count() == 0) return clip;
  const int root = parents.empty() ? 0 : keypoints::point_tree_order(parents).front();
  keypoints::KeypointClip out = clip;
  const size_t n = static_cast<size_t>(clip.point_count());
  for (int f = 0; f < clip.frame_count(); ++f)
    scale_depth_frame(root, scale, depth_axis,
                      std::span<math::Vec3>(out.positions).subspan(static_cast<size_t>(f) * n, n));
  return out;
}

}  // namespace keyrig::filter
