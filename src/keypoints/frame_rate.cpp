#include "keyrig/keypoints/frame_rate.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace keyrig::keypoints {

double sample_fps(std::span<const double> times_s, double fallback) {
  if (times_s.size() < 2) return fallback;
  std::vector<double> dt;
  dt.reserve(times_s.size() - 1);
  for (size_t i = 1; i < times_s.size(); ++i) dt.push_back(times_s[i] - times_s[i - 1]);
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  const double median = dt[dt.size() / 2];
  return median > 0.0 && std::isfinite(median) ? 1.0 / median : fallback;
}

double nominal_fps(const KeypointClip& clip) {
  if (clip.fps > 0.0 && std::isfinite(clip.fps)) return clip.fps;
  return sample_fps(clip.times_s, 0.0);
}

}  // namespace keyrig::keypoints
