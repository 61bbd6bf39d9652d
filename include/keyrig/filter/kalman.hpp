// keyrig/filter/kalman.hpp — an adaptive Kalman filter on 3D keypoints, streaming: one call per
// frame, causal, no look-ahead, no allocation per frame. The stream keypoint smoother of
// `keyrig pose --filter stream` (docs/filtering.md has the measurements behind the defaults).
//
// Frames and units: points in keyrig's internal frame (metres, +Y up); times in seconds. Works in
// any frame as long as it does not change between calls. The filter is isotropic (the same
// gains on x, y and z), so it commutes with rotations of that frame.
//
// Model, per point: a constant-acceleration state (position p, velocity v, acceleration a; or,
// with Model::ConstantVelocity, p and v) driven by white jerk (white acceleration) of spectral
// density q, observed through the position with noise σ² / w, where σ = measurement_sigma_m and
// w = clamp(confidence, 0, 1). Per frame of step Te = t − t_prev:
//   predict  x⁻ = F(Te)·x,  P⁻ = F·P·Fᵀ + q_eff·Q(Te)        (the textbook discrete white-jerk Q)
//            q_eff = q · (1 + (|v| / speed_ref_mps)²)        (faster motion → follow more closely)
//   innovate y = z − p⁻,  S = P⁻₀₀ + σ²/w,  e² = |y|² / S    (e² averages 3 when the model fits)
//   inflate  when e² > innovation_threshold: P⁻ ×= 1 + innovation_gain·(e² − innovation_threshold)
//            (a sudden move, e.g. a step far outside the noise, is followed at once)
//   update   K = P⁻·H / S, x = x⁻ + K·y, P = (I − K·H)·P⁻;  output p.
// On a ramp (constant velocity) and, for ConstantAcceleration, on a parabola the steady-state
// output has no lag; the delay is only on changes of acceleration, and the inflation cuts it on
// sudden ones.
// Confidence: w scales the measurement's weight (w = 0.5: twice the variance). A sample with
// w below min_confidence (or w = 0, or a non-finite sample) is not a measurement: the state is left as is and the output
// is the held position. The first sample above min_confidence initialises a point (velocity and
// acceleration 0, wide covariance); a point that comes back after more than reset_after_s
// without a measurement starts again there. Points never seen are left as given.
// Parameters are chosen per body part (keypoints/body_parts.hpp) from the point's name.
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/filter/part_params.hpp"
#include "keyrig/keypoints/body_parts.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

struct KalmanParams {
  enum class Model { ConstantVelocity, ConstantAcceleration };
  Model model = Model::ConstantAcceleration;  // default ConstantAcceleration
  // Process noise spectral density: jerk (m²/s⁵) for ConstantAcceleration, acceleration (m²/s³)
  // for ConstantVelocity; > 0. Larger follows faster with less smoothing. Default 3 m²/s⁵.
  double process_noise = 3.0;
  double measurement_sigma_m = 0.01;  // σ of a confidence-1 sample per axis (metres), > 0; 1 cm
  double speed_ref_mps = 0.5;         // q grows by (|v| / speed_ref)²; 0 = off, ≥ 0; 0.5 m/s
  double innovation_threshold = 16.0;  // e² above which P is inflated, > 0; 16 (4σ along one axis)
  double innovation_gain = 1.0;        // inflation per unit of e² above the threshold, ≥ 0; 1
  double reset_after_s = 0.5;         // a longer gap restarts the point, > 0; 0.5 s

  static constexpr const char* kFilterName = "kalman";  // in PartParams::validate()
  // InvalidArgument naming the field when a value is out of range or not finite.
  [[nodiscard]] Status validate() const;
};

// One parameter set per body part, all equal to KalmanParams{} by default (only uniform settings
// were swept, docs/filtering.md; the per-part sets are there to tune, e.g. a steadier torso).
using KalmanPartParams = PartParams<KalmanParams>;

class KalmanFilter {
 public:
  // One filter per point; parameters chosen by body_part_of(name). Allocates here only.
  KalmanFilter(const std::vector<std::string>& point_names, const KalmanPartParams& params = {});
  // Explicit parameters, one per point.
  explicit KalmanFilter(std::vector<KalmanParams> per_point);

  int point_count() const { return static_cast<int>(params_.size()); }
  const KalmanParams& params(int point) const { return params_[static_cast<size_t>(point)]; }

  // Filters one frame in place. `points` and `confidence` have point_count() entries (asserted);
  // `t_s` must increase from call to call (a repeated or earlier time leaves the state and
  // returns the held values). Does not allocate.
  void filter(double t_s, std::span<math::Vec3> points, std::span<const float> confidence);

  void reset();  // forget all state: the next frame initialises every point again

  // Samples with confidence below this are not measurements (see above); default 0.
  void set_min_confidence(double min_confidence) { min_confidence_ = min_confidence; }

  // The last filter() call's normalised innovation e² of `point` (above; about 3 when the model
  // fits): +inf where that call (re)started the point, 0 where it was no measurement.
  // filter/fir_smoother.hpp restarts its window where the input left the model.
  double innovation(int point) const { return state_[static_cast<size_t>(point)].innovation; }

 private:
  struct State {
    std::array<math::Vec3, 3> x{math::Vec3::Zero(), math::Vec3::Zero(), math::Vec3::Zero()};  // p, v, a
    std::array<std::array<double, 3>, 3> cov{};  // shared by the three axes (isotropic filter)
    double t_s = 0.0;                            // time of the last measurement
    bool ready = false;
    double innovation = 0.0;                     // the last call's e² (+inf: (re)started)
  };
  double min_confidence_ = 0.0;
  std::vector<KalmanParams> params_;
  std::vector<State> state_;
};

}  // namespace keyrig::filter
