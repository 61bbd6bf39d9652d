// keyrig/filter/cleanup.hpp — the keypoint cleaning stages of `keyrig pose`, in order, for a
// whole clip (cleanup_clip) or frame by frame (StreamCleanup, causal, for live use).
//
// Frames and units: keypoints in keyrig's internal frame (metres, +Y up), times in seconds.
// Order: swaps repaired → teleports gated → gaps filled (filter/outliers.hpp) → smoothing
// (Stream: the designed FIR, filter/fir_smoother.hpp, or adaptive Kalman, filter/kalman.hpp,
// or One Euro, filter/one_euro.hpp; Offline:
// zero-phase Butterworth,
// filter/zero_phase.hpp). Stream mode never looks ahead: frame f of its output depends only on
// frames 0 … f, so cleanup_clip(Stream) equals feeding StreamCleanup frame by frame.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/filter/fir_smoother.hpp"
#include "keyrig/filter/kalman.hpp"
#include "keyrig/filter/one_euro.hpp"
#include "keyrig/filter/outliers.hpp"
#include "keyrig/filter/zero_phase.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::filter {

enum class FilterMode { None, Stream, Offline };

std::string_view filter_mode_id(FilterMode mode);                   // "none", "stream", "offline"
std::optional<FilterMode> filter_mode_from_id(std::string_view id);

// The keypoint smoother of stream mode (docs/filtering.md). Kalman reaches about twice One Euro's
// jitter reduction at the same lag; Fir (filter/fir_smoother.hpp: taps designed for the stream's
// rate from a motion model, the Kalman filter beside it for sudden moves) about twice the Kalman
// filter's at 120 fps. One Euro is kept for comparison and for users who tuned it.
enum class StreamSmoother { Kalman, OneEuro, Fir };

struct CleanupParams {
  OutlierParams outliers;
  StreamSmoother stream_smoother = StreamSmoother::Fir;  // Stream; default Fir
  KalmanPartParams kalman;      // Stream, StreamSmoother::Kalman and Fir
  FirSmootherParams fir;        // Stream, StreamSmoother::Fir
  OneEuroPartParams one_euro;   // Stream, StreamSmoother::OneEuro
  ZeroPhaseParams zero_phase;   // Offline
  [[nodiscard]] Status validate() const;
};

struct CleanupReport {
  FilterMode mode = FilterMode::None;
  OutlierReport outliers;
  // One line for users, e.g. "offline cleaning: 3 swaps repaired, 12 points gated, 40 filled,
  // 0 held; zero-phase smoothing at 120 fps".
  std::string summary() const;
  double fps = 0.0;  // the rate the smoothing used: Offline keypoints::sample_fps, Stream keypoints::nominal_fps
  StreamSmoother smoother = StreamSmoother::Fir;  // Stream: the smoother used
};

// Cleans `clip` in place. None: no change. Errors: params.validate().
Result<CleanupReport> cleanup_clip(keypoints::KeypointClip& clip, FilterMode mode, const CleanupParams& params = {});

// Stream mode frame by frame: OutlierFilter (holding gaps) then the chosen smoother, set up here,
// so process() does not allocate. `frame_time_s` is the stream's nominal frame time (FirSmoother
// designs its taps for it; without one, > 0, it is the Kalman filter alone). StreamSmoother::Kalman
// is the FirSmoother without a frame time: its Kalman filter alone, bit for bit.
class StreamCleanup {
 public:
  StreamCleanup(const std::vector<std::string>& point_names, double frame_time_s, const CleanupParams& params = {});
  // One frame in place; spans of one entry per point (asserted); `t_s` increasing. No allocation.
  void process(double t_s, std::span<math::Vec3> points, std::span<float> confidence);
  const OutlierReport& report() const { return outliers_.report(); }
  void reset();

 private:
  OutlierFilter outliers_;
  std::optional<OneEuroFilter> one_euro_;  // StreamSmoother::OneEuro
  std::optional<FirSmoother> fir_;         // Kalman and Fir
};

}  // namespace keyrig::filter
