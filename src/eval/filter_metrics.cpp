#include "keyrig/eval/filter_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace keyrig::eval {

namespace {

using keypoints::KeypointClip;

Status same_shape(const KeypointClip& a, const KeypointClip& b) {
  if (a.point_count() != b.point_count() || a.frame_count() != b.frame_count())
    return make_error(ErrorCode::InvalidArgument, "clips differ in shape", a.source + " / " + b.source);
  return Ok{};
}

}  // namespace

Result<Measure> noise_jitter(const KeypointClip& estimate, const KeypointClip& reference, double min_confidence) {
  KEYRIG_TRY_STATUS(same_shape(estimate, reference));
  KeypointClip error = estimate;
  for (size_t i = 0; i < error.positions.size(); ++i) {
    error.positions[i] -= reference.positions[i];
    error.confidence[i] = std::min(error.confidence[i], reference.confidence[i]);
  }
  return jitter(error, {}, min_confidence);
}

Result<Measure> position_lag_frames(const KeypointClip& estimate, const KeypointClip& reference, int max_shift,
                                    double min_confidence) {
  KEYRIG_TRY_STATUS(same_shape(estimate, reference));
  if (max_shift < 1 || estimate.frame_count() <= 2 * max_shift)
    return make_error(ErrorCode::InvalidArgument,
                      "max_shift must be at least 1 and leave frames (" + std::to_string(estimate.frame_count()) +
                          " frames)",
                      "position_lag_frames");
  const int n = estimate.frame_count();
  std::vector<double> error(static_cast<size_t>(2 * max_shift + 1), std::numeric_limits<double>::infinity());
  long used = 0;
  for (int s = -max_shift; s <= max_shift; ++s) {
    double sum = 0.0;
    long count = 0;
    for (int f = max_shift; f + max_shift < n; ++f)
      for (int p = 0; p < estimate.point_count(); ++p) {
        if (estimate.conf(f + s, p) < min_confidence || reference.conf(f, p) < min_confidence) continue;
        sum += (estimate.position(f + s, p) - reference.position(f, p)).norm();
        ++count;
      }
    if (count > 0) error[static_cast<size_t>(s + max_shift)] = sum / double(count);
    used = std::max(used, count);
  }
  const auto best = std::min_element(error.begin(), error.end());
  if (!std::isfinite(*best)) return Measure{std::numeric_limits<double>::quiet_NaN(), 0};
  const int i = static_cast<int>(best - error.begin());
  double shift = i - max_shift;
  if (i > 0 && i + 1 < static_cast<int>(error.size())) {
    const double a = error[static_cast<size_t>(i - 1)], b = *best, c = error[static_cast<size_t>(i + 1)];
    const double denom = a - 2.0 * b + c;
    if (std::isfinite(a) && std::isfinite(c) && denom > 0.0) shift += 0.5 * (a - c) / denom;
  }
  return Measure{shift, used};
}

}  // namespace keyrig::eval
