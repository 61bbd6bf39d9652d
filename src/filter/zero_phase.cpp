#include "keyrig/filter/zero_phase.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "keyrig/core/parallel.hpp"
#include "keyrig/keypoints/frame_rate.hpp"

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

// The same pass over x read from its end (what reversing, running and reversing back gives,
// without the two reversals).
void run_backward(const Biquad& f, std::vector<double>& x) {
  if (x.empty()) return;
  double z2 = (f.b2 - f.a2) * x.back();
  double z1 = (f.b1 - f.a1) * x.back() + z2;
  for (auto it = x.rbegin(); it != x.rend(); ++it) {
    const double in = *it;
    const double y = f.b0 * in + z1;
    z1 = f.b1 * in - f.a1 * y + z2;
    z2 = f.b2 * in - f.a2 * y;
    *it = y;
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
  if (threads < 0) return make_error(ErrorCode::InvalidArgument, "ZeroPhaseParams::threads: expected a value >= 0");
  return Ok{};
}

void filtfilt_lowpass(std::span<double> signal, double cutoff_hz, double fps, std::vector<double>& x) {
  const size_t n = signal.size();
  if (n < 2) return;
  const double fc = std::min(cutoff_hz, 0.45 * fps);
  const Biquad f = butterworth2(fc, fps);
  const size_t pad = std::min(n - 1, std::max<size_t>(3, static_cast<size_t>(std::ceil(3.0 * fps / fc))));
  x.clear();
  x.reserve(n + 2 * pad);
  for (size_t k = pad; k >= 1; --k) x.push_back(2.0 * signal[0] - signal[k]);
  x.insert(x.end(), signal.begin(), signal.end());
  for (size_t k = 1; k <= pad; ++k) x.push_back(2.0 * signal[n - 1] - signal[n - 1 - k]);
  run(f, x);
  run_backward(f, x);
  std::copy(x.begin() + static_cast<std::ptrdiff_t>(pad), x.begin() + static_cast<std::ptrdiff_t>(pad + n),
            signal.begin());
}

void filtfilt_lowpass(std::span<double> signal, double cutoff_hz, double fps) {
  std::vector<double> scratch;
  filtfilt_lowpass(signal, cutoff_hz, fps, scratch);
}

Status smooth_clip_zero_phase(keypoints::KeypointClip& clip, const ZeroPhaseParams& params) {
  KEYRIG_TRY_STATUS(params.validate());
  const int frames = clip.frame_count();
  const int points = clip.point_count();
  if (frames < 2) return Ok{};
  const double fps = keypoints::sample_fps(clip.times_s, clip.fps);
  auto at = [&](int f, int p) {
    return static_cast<size_t>(f) * static_cast<size_t>(points) + static_cast<size_t>(p);
  };
  // Points are independent: each range of points is filtered with its own scratch. A point's
  // three coordinates are gathered in one pass over the (frame-major) clip and scattered back in
  // one, rather than one strided pass per coordinate.
  parallel_for(static_cast<size_t>(points), params.threads, [&](size_t p_begin, size_t p_end) {
    const auto n = static_cast<size_t>(frames);
    std::vector<double> raw[3], out[3], scratch;
    for (int axis = 0; axis < 3; ++axis) {
      raw[axis].resize(n);
      out[axis].resize(n);
    }
    std::vector<int> good;
    for (int p = static_cast<int>(p_begin); p < static_cast<int>(p_end); ++p) {
      good.clear();
      for (int f = 0; f < frames; ++f) {
        const size_t i = at(f, p);
        for (int axis = 0; axis < 3; ++axis) raw[axis][static_cast<size_t>(f)] = clip.positions[i][axis];
        if (clip.confidence[i] >= params.min_confidence) good.push_back(f);
      }
      if (good.empty()) continue;
      const double fc = params.cutoff_hz(keypoints::body_part_of(clip.names[static_cast<size_t>(p)]));
      for (int axis = 0; axis < 3; ++axis) {
        const std::vector<double>& x = raw[axis];
        std::vector<double>& s = out[axis];
        // Bridge unconfident samples: hold before the first and after the last, interpolate between.
        size_t g = 0;
        for (int f = 0; f < frames; ++f) {
          while (g + 1 < good.size() && good[g + 1] <= f) ++g;
          const int a = good[g];
          double v = x[static_cast<size_t>(a)];
          if (f > a && g + 1 < good.size()) {
            const int b = good[g + 1];
            const double u = static_cast<double>(f - a) / static_cast<double>(b - a);
            v += u * (x[static_cast<size_t>(b)] - v);
          }
          s[static_cast<size_t>(f)] = f < good.front() ? x[static_cast<size_t>(good.front())] : v;
        }
        filtfilt_lowpass(s, fc, fps, scratch);
      }
      for (int f = 0; f < frames; ++f) {
        math::Vec3& q = clip.positions[at(f, p)];
        for (int axis = 0; axis < 3; ++axis) q[axis] = out[axis][static_cast<size_t>(f)];
      }
    }
  });
  return Ok{};
}

}  // namespace keyrig::filter
