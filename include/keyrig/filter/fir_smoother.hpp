// keyrig/filter/fir_smoother.hpp — a stream keypoint smoother whose taps are designed at start-up
// from a motion model (filter/fir_design.hpp) for the stream's frame rate and noise level, with the
// Kalman filter (filter/kalman.hpp) running beside it for what a fixed filter handles badly.
// Causal, one call per frame, no allocation per frame.
//
// Frames and units: points in keyrig's internal frame (metres, +Y up); times in seconds. Works in
// any frame that does not change between calls; isotropic, so it commutes with rotations of it.
//
// Per point and frame, with L = clamp(round(window_s · fps), 8, 256) taps at the nominal rate:
//   - the KalmanFilter filters the sample as on its own (its parameters per body part; its σ is
//     the design's noise level);
//   - the sample and its weight w (confidence; 0 below min_confidence or for a non-finite sample,
//     where the Kalman output's held position is stored) go into a window of the last L;
//   - banks of taps designed with the model scaled by m = 1, 2, 4, … 64 give confidence-weighted
//     estimates Σ hₖ wₖ yₖ / Σ hₖ wₖ; the speed |v| of the m = 1 estimate over speed_window_s picks
//     m = 1 + (|v| / speed_ref_mps)² (interpolated between banks in log m): faster motion, less
//     smoothing, as the Kalman filter's process noise grows with speed;
//   - output = s · Kalman + (1 − s) · FIR estimate. s = 1 (the Kalman filter alone) while the window
//     is not full, when the confident samples' taps sum to less than 0.5, and when Σ hₖ wₖ is
//     below half the window's largest w (negative taps on confident samples would amplify). The window
//     restarts at the sample (s = 1 again) where the Kalman filter (re)started the point, where its
//     innovation (KalmanFilter::innovation) is above restart_innovation, and where it is above the
//     Kalman filter's own threshold with the sample more than √restart_residual · σ from the
//     estimate: a sudden move both see. s falls back to 0 over L frames.
//   - where the samples stray from the FIR estimate by more than the noise explains (model
//     mismatch, FirSmootherParams::mismatch_*), the output moves towards the Kalman filter's;
//   - leg and foot points keep the Kalman output (legs_by_kalman).
// The jitter weight λ of the design is jitter_weight_per_hz · fps, lowered in half-octave steps
// until the model's velocity lag (fir_design.hpp) is at most max_velocity_lag_frames.
// A time step of 0.5–1.5 nominal frame times is the next frame; 2–4 (±0.25: dropped frames) put
// unconfident samples into the windows; any other step restarts every window. A repeated or
// earlier time returns the last output. A non-positive nominal frame time gives the Kalman filter
// alone; L is at most 256.
// Measured against the Kalman filter alone in docs/filtering.md ("A smoother designed from a
// motion model").
#pragma once

#include <span>
#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/filter/fir_design.hpp"
#include "keyrig/filter/kalman.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

struct FirSmootherParams {
  double window_s = 0.15;               // taps = clamp(round(window_s · fps), 8, 256); > 0
  double jitter_weight_per_hz = 1.0 / 15.0;  // λ = this · fps at most (the design's jitter weight); ≥ 0
  double speed_ref_mps = 1.0;           // speed at which the model scale doubles; > 0
  double speed_window_s = 0.05;         // baseline of the speed estimate; > 0
  double restart_innovation = 30.0;     // KalmanFilter::innovation above which the window restarts; > 0
  double restart_residual = 9.0;        // |sample − estimate|² / σ² above which a Kalman inflation restarts the window; > 0
  double max_velocity_lag_frames = 0.62;  // the design's velocity lag under the model; ≥ 0
  // Leg and foot points (keypoints::BodyPart::Leg, Foot) take the Kalman filter's output: the
  // stream's causal foot-contact detector and lock were tuned on it, and with the FIR on the
  // feet their skating in contact grew (docs/filtering.md).
  bool legs_by_kalman = true;
  // Model mismatch: where the samples stray from the FIR estimate by more than noise explains
  // (the running mean over about mismatch_frames frames of |sample − estimate|² / 3σ² above
  // mismatch_from), the output moves to the Kalman filter's, all of it at mismatch_to. A motion
  // faster than the model (a hand shaken at 2 Hz, filmed at 30 fps) made the FIR lag above the
  // raw error; mocap clips hardly ever trigger it (docs/filtering.md).
  double mismatch_from = 1.5;   // ≥ 0
  double mismatch_to = 2.5;     // > mismatch_from
  double mismatch_frames = 4.0;  // ≥ 1
  MotionModel model = MotionModel::mocap();
  [[nodiscard]] Status validate() const;  // InvalidArgument naming the field
};

class FirSmoother {
 public:
  // One point per name (body parts from the names, for the Kalman parameters); frame_time_s is
  // the stream's nominal frame time. Designs the taps (allocates) here only.
  FirSmoother(const std::vector<std::string>& point_names, double frame_time_s, const KalmanPartParams& kalman = {},
              const FirSmootherParams& params = {});

  int point_count() const { return static_cast<int>(state_.size()); }
  int taps() const { return taps_; }  // L; 0 without a nominal frame time

  // Filters one frame in place; spans of point_count() entries (asserted); `t_s` increasing
  // (a repeated or earlier time returns the last output). Does not allocate.
  void filter(double t_s, std::span<math::Vec3> points, std::span<const float> confidence);
  void reset();  // forget every point's state
  // Samples below this confidence are not measurements (KalmanFilter::set_min_confidence).
  void set_min_confidence(double min_confidence);

 private:
  static constexpr int kBanks = 7;       // model scales 1, 2, 4, … 64
  static constexpr int kMaxTaps = 256;   // L at most (a 1.7 kHz stream at window_s 0.15)
  static constexpr int kMaxMissing = 3;  // dropped frames taken into the windows as unconfident
  struct Point {
    int design = 0;             // which σ's banks
    int count = 0;              // samples in the window
    int head = -1;              // newest sample's slot
    int speed_count = 0;        // m = 1 estimates in their ring
    int speed_head = -1;
    double kalman_share = 1.0;  // s above
    double residual2 = 0.0;     // running mean of |sample − FIR estimate|² / 3σ² (mismatch_*)
    bool kalman_only = false;   // a leg or foot point with legs_by_kalman
  };
  void restart(Point& p) const;
  // Σ hₖ wₖ yₖ / Σ hₖ wₖ over point i's window for bank `bank`; `coverage` gets Σ hₖ over the
  // confident samples (wₖ > 0), 0 when Σ hₖ wₖ ≤ 0.
  math::Vec3 estimate(size_t i, const Point& p, int bank, double& coverage) const;
  void push(size_t i, Point& p, const math::Vec3& y, double w);  // into point i's window

  KalmanFilter kalman_;
  FirSmootherParams params_;
  double frame_time_s_ = 0.0;
  int taps_ = 0, speed_lag_ = 1;
  double speed_scale_ = 0.0;  // 1 / (speed baseline in s · speed_ref_mps): |Δ estimate| → |v| / speed_ref
  double min_confidence_ = 0.0;
  std::vector<double> banks_;          // [design][bank][tap]
  std::vector<Point> state_;
  std::vector<math::Vec3> samples_;    // [point][tap] ring
  std::vector<float> weights_;         // [point][tap] ring
  std::vector<math::Vec3> smoothed_;   // [point][speed_lag + 1] ring of the m = 1 estimates
  std::vector<math::Vec3> kalman_out_;  // per point, scratch
  std::vector<math::Vec3> last_out_;    // per point, the last output (a repeated time returns it)
  double last_t_s_ = 0.0;
  bool have_last_ = false;
};

}  // namespace keyrig::filter
