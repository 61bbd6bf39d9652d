#include "keyrig/filter/depth_gain.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace keyrig::filter {

void DepthGainEstimate::add_frame(const DepthModel& model, const math::Vec3& axis, double min_confidence,
                                  std::span<const math::Vec3> points, std::span<const float> confidence) {
  assert(points.size() == model.parents.size() && confidence.size() == points.size());
  const auto min_conf = static_cast<float>(min_confidence);
  for (size_t i = 0; i < points.size(); ++i) {
    const int p = model.parents[i];
    const double l = model.length_m[i];
    if (p < 0 || !std::isfinite(l) || !(confidence[i] >= min_conf) || !(confidence[static_cast<size_t>(p)] >= min_conf))
      continue;
    const math::Vec3 o = points[i] - points[static_cast<size_t>(p)];
    if (!o.allFinite()) continue;
    const double depth = o.dot(axis);
    const double asked2 = l * l - (o - depth * axis).squaredNorm();
    if (!(asked2 >= 0.5 * l * l)) continue;
    measured_m_ += std::abs(depth);
    asked_m_ += std::sqrt(asked2);
  }
}

double DepthGainEstimate::gain() const {
  return asked_m_ > 0.0 ? 1.0 / std::clamp(measured_m_ / asked_m_, 0.2, 1.0) : 1.0;
}

double estimate_depth_gain(const keypoints::KeypointClip& clip, const DepthModel& model, const math::Vec3& axis,
                           double min_confidence) {
  DepthGainEstimate e;
  const auto n = static_cast<size_t>(clip.point_count());
  for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f)
    e.add_frame(model, axis, min_confidence, std::span<const math::Vec3>(clip.positions).subspan(f * n, n),
                std::span<const float>(clip.confidence).subspan(f * n, n));
  return e.gain();
}

}  // namespace keyrig::filter
