#include "keyrig/filter/zero_phase.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace keyrig::filter {

namespace {

// 2nd-order Butterworth low-pass by the bilinear transform with pre-warping (RBJ cookbook, Q = 1/√2).
struct Biquad {
  double b0, b1, b2, a1, a2;
};

Biquad butterworth2(double cutoff_hz, double fps) {
  const double w = std::tan(std::numbers::pi * cutoff_hz / fps);
  const double k = std::numbers::sqrt2 * w;
  const double n = 1.0 / (1.0 + k + w * w);
  return {w * w * n, 2.0 * w * w * n, w * w * n, 2.0 * (w * w - 1.0) * n, (1.0 - k + w * w) * n};
}

// One pass, direct form II transposed, starting in the steady state for x[0].
void run(const Biquad& f, std::vector<double>& x) {
  if (x.empty()) return;
  double z2 = (f.b2 - f.a2) * x[0];
  double z1 = (f.b1 - f.a1) * x[0] + z2;
  for (double& v : x) {
    const double in = v;
    const double y = f.b0 * in + z1;
    z1 = f.b1 * in - f.a1 * y + z2;
    z2 = f.b2 * in - f.a2 * y;
    v = y;
  }
}

}  // namespace

double ZeroPhaseParams::cutoff_hz(keypoints::BodyPart part) const {
  switch (part) {
    case keypoints::BodyPart::Torso: return torso_hz;
    case keypoints::BodyPart::Head: return head_hz;
    case keypoints::BodyPart::Arm: return arm_hz;
    case keypoints::BodyPart::Hand: return hand_hz;
    case keypoints::BodyPart::Leg: return leg_hz;
    case keypoints::BodyPart::Foot: return foot_hz;
  }
  return torso_hz;
}

Status ZeroPhaseParams::validate() const {
  const std::pair<const char*, double> cutoffs[] = {{"torso_hz", torso_hz}, {"head_hz", head_hz},
                                                    {"arm_hz", arm_hz},     {"hand_hz", hand_hz},
                                                    {"leg_hz", leg_hz},     {"foot_hz", foot_hz}};
  for (const auto& [name, v] : cutoffs)
    if (!std::isfinite(v) || v <= 0.0)
      return make_error(ErrorCode::InvalidArgument,
                        std::string("ZeroPhaseParams::") + name + ": expected a finite cut-off > 0 Hz");
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "ZeroPhaseParams::min_confidence: expected a value in [0, 1]");
  return Ok{};
}

double clip_fps(std::span<const double> times_s, double fallback) {
  if (times_s.size() < 2) return fallback;
  std::vector<double> dt;
  dt.reserve(times_s.size() - 1);
  for (size_t i = 1; i < times_s.size(); ++i) dt.push_back(times_s[i] - times_s[i - 1]);
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  const double median = dt[dt.size() / 2];
  return median > 0.0 && std::isfinite(median) ? 1.0 / median : fallback;
}

void filtfilt_lowpass(std::span<double> signal, double cutoff_hz, double fps) {
  const size_t n = signal.size();
  if (n < 2) return;
  const double fc = std::min(cutoff_hz, 0.45 * fps);
  const Biquad f = butterworth2(fc, fps);
  const size_t pad = std::min(n - 1, std::max<size_t>(3, static_cast<size_t>(std::ceil(3.0 * fps / fc))));
  std::vector<double> x;
  x.reserve(n + 2 * pad);
  for (size_t k = pad; k >= 1; --k) x.push_back(2.0 * signal[0] - signal[k]);
  x.insert(x.end(), signal.begin(), signal.end());
  for (size_t k = 1; k <= pad; ++k) x.push_back(2.0 * signal[n - 1] - signal[n - 1 - k]);
  run(f, x);
  std::reverse(x.begin(), x.end());
  run(f, x);
  std::reverse(x.begin(), x.end());
  std::copy(x.begin() + static_cast<std::ptrdiff_t>(pad), x.begin() + static_cast<std::ptrdiff_t>(pad + n),
            signal.begin());
}

Status smooth_clip_zero_phase(keypoints::KeypointClip& clip, const ZeroPhaseParams& params) {
  KEYRIG_TRY_STATUS(params.validate());
  const int frames = clip.frame_count();
  const int points = clip.point_count();
  if (frames < 2) return Ok{};
  const double fps = clip_fps(clip.times_s, clip.fps);
  std::vector<double> s(static_cast<size_t>(frames));
  auto at = [&](int f, int p) {
    return static_cast<size_t>(f) * static_cast<size_t>(points) + static_cast<size_t>(p);
  };
  for (int p = 0; p < points; ++p) {
    std::vector<int> good;
    for (int f = 0; f < frames; ++f)
      if (clip.confidence[at(f, p)] >= params.min_confidence) good.push_back(f);
    if (good.empty()) continue;
    const double fc = params.cutoff_hz(keypoints::body_part_of(clip.names[static_cast<size_t>(p)]));
    for (int axis = 0; axis < 3; ++axis) {
      // Bridge unconfident samples: hold before the first and after the last, interpolate between.
      size_t g = 0;
      for (int f = 0; f < frames; ++f) {
        while (g + 1 < good.size() && good[g + 1] <= f) ++g;
        const int a = good[g];
        double v = clip.positions[at(a, p)][axis];
        if (f > a && g + 1 < good.size()) {
          const int b = good[g + 1];
          const double u = static_cast<double>(f - a) / static_cast<double>(b - a);
          v += u * (clip.positions[at(b, p)][axis] - v);
        }
        s[static_cast<size_t>(f)] = f < good.front() ? clip.positions[at(good.front(), p)][axis] : v;
      }
      filtfilt_lowpass(s, fc, fps);
      for (int f = 0; f < frames; ++f) clip.positions[at(f, p)][axis] = s[static_cast<size_t>(f)];
    }
  }
  return Ok{};
}

}  // namespace keyrig::filter
