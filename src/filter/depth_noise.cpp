#include "keyrig/filter/depth_noise.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace keyrig::filter {

using math::Vec3;

DepthNoiseEstimate::DepthNoiseEstimate(std::vector<int> parents, const Vec3& axis, double min_confidence)
    : parents_(std::move(parents)), axis_(axis.normalized()), min_confidence_(min_confidence) {
  // Two directions across the axis.
  across_a_ = axis_.unitOrthogonal();
  across_b_ = axis_.cross(across_a_);
  for (auto& o : offsets_) o.assign(parents_.size(), Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
}

void DepthNoiseEstimate::add_frame(std::span<const Vec3> points, std::span<const float> confidence) {
  assert(points.size() == parents_.size() && confidence.size() == points.size());
  const auto min_conf = static_cast<float>(min_confidence_);
  std::vector<Vec3>& older = offsets_[parity_ ? 1 : 0];  // two frames ago, overwritten with this one
  const std::vector<Vec3>& last = offsets_[parity_ ? 0 : 1];
  for (size_t i = 0; i < points.size(); ++i) {
    const int p = parents_[i];
    Vec3 o = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    if (p >= 0 && confidence[i] >= min_conf && confidence[static_cast<size_t>(p)] >= min_conf)
      o = points[i] - points[static_cast<size_t>(p)];
    if (frames_ >= 2 && o.allFinite() && last[i].allFinite() && older[i].allFinite()) {
      const Vec3 d2 = o - 2.0 * last[i] + older[i];
      depth_ += std::abs(d2.dot(axis_));
      across_ += 0.5 * (std::abs(d2.dot(across_a_)) + std::abs(d2.dot(across_b_)));
    }
    older[i] = o;
  }
  frames_ = std::min(frames_ + 1, 2);
  parity_ = !parity_;
}

double DepthNoiseEstimate::ratio() const {
  if (!(across_ > 0.0)) return depth_ > 0.0 ? 2.0 : 1.0;
  return std::clamp(depth_ / across_, 0.5, 2.0);
}

double estimate_depth_noise_ratio(const keypoints::KeypointClip& clip, const std::vector<int>& parents,
                                  const Vec3& axis, double min_confidence) {
  DepthNoiseEstimate e(parents, axis, min_confidence);
  const auto n = static_cast<size_t>(clip.point_count());
  for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f)
    e.add_frame(std::span<const Vec3>(clip.positions).subspan(f * n, n),
                std::span<const float>(clip.confidence).subspan(f * n, n));
  return e.ratio();
}

}  // namespace keyrig::filter
