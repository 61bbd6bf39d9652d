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
  const double sampled = sample_fps(clip.times_s, 0.0);
  if (!(clip.fps > 0.0 && std::isfinite(clip.fps))) return sampled;
  // Frames that contradict the stated rate (their median step outside the 0.5–1.5 frame times a
  // stream takes as the next frame) set it: KeypointClip's default 30 left on a clip built at
  // 120 Hz in memory would otherwise design every window for a quarter of its frames.
  if (sampled > 0.0 && (sampled * 1.5 <= clip.fps || sampled > 2.0 * clip.fps)) return sampled;
  return clip.fps;
}

double nominal_frame_time_s(const KeypointClip& clip) {
  const double fps = nominal_fps(clip);
  return fps > 0.0 ? 1.0 / fps : 0.0;
}

}  // namespace keyrig::keypoints
