// keyrig/filter/one_euro.hpp — the One Euro filter (Casiez, Roussel, Vogel, CHI 2012) on 3D
// keypoints, streaming: one call per frame, causal, no look-ahead, no allocation per frame.
//
// Frames and units: points in keyrig's internal frame (metres, +Y up); times in seconds; cut-offs
// in Hz; beta in Hz per (m/s). Works in any frame as long as it does not change between calls.
//
// Per point and frame (Te = t − t_prev, α(fc) = 1 / (1 + 1/(2π·fc·Te)), w = clamp(confidence, 0, 1)):
//   dx     = (x − x_prev) / Te  (raw samples, as in the paper's reference code)
//   dx̂     = dx̂_prev + w·α(derivative_cutoff_hz)·(dx − dx̂_prev)
//   fc     = min_cutoff_hz + beta·|dx̂|                       (faster motion → less smoothing)
//   a      = w·α(fc),   x̂ = x̂_prev + a·(x − x̂_prev)
//   output = x̂ + lag_compensation · Te·(1 − a)/a · dx̂
// A point's confidence lowers its influence: w = 1 is the plain filter, w = 0.5 moves half as far
// towards the new sample, and w = 0 (a missing point) holds the state and outputs x̂. The first
// confident sample (w > 0) of a point initialises it.
// Lag compensation (an addition to the paper's filter, off when 0): Te·(1 − a)/a is exactly the
// delay of the first-order low-pass on a ramp, so lag_compensation = 1 adds back the distance the
// smoothed point trails a point moving at the estimated speed dx̂ (a Holt-style trend term). It
// removes most of the lag at the cost of some low-frequency wander from dx̂'s noise.
// Parameters are chosen per body part (keypoints/body_parts.hpp) from the point's name.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/filter/part_params.hpp"
#include "keyrig/keypoints/body_parts.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

struct OneEuroParams {
  double min_cutoff_hz = 1.0;         // cut-off at rest (Hz), > 0
  double beta = 10.0;                 // cut-off increase per m/s of speed (Hz·s/m), ≥ 0
  double derivative_cutoff_hz = 1.5;  // cut-off of the speed estimate (Hz), > 0
  double lag_compensation = 0.7;      // share of the ramp delay added back, [0, 1]

  static constexpr const char* kFilterName = "one-euro";  // in PartParams::validate()
  // InvalidArgument naming the field when a value is out of range or not finite.
  [[nodiscard]] Status validate() const;
};

// One parameter set per body part. Defaults (measured in docs/filtering.md on CMU 120 fps and
// Bandai Namco 30 fps clips with 1 cm noise): min cut-off 1 Hz, beta 10 Hz per m/s, derivative
// cut-off 1.5 Hz, lag compensation 0.7, the same for every part — the per-part sweep found no
// set that beat it on every clip; the per-part sets are there to tune (e.g. a steadier torso).
using OneEuroPartParams = PartParams<OneEuroParams>;  // defaults: OneEuroParams' own, every part

class OneEuroFilter {
 public:
  // One filter per point; parameters chosen by body_part_of(name).
  OneEuroFilter(const std::vector<std::string>& point_names, const OneEuroPartParams& params = {});
  // Explicit parameters, one per point.
  explicit OneEuroFilter(std::vector<OneEuroParams> per_point);

  int point_count() const { return static_cast<int>(params_.size()); }
  const OneEuroParams& params(int point) const { return params_[static_cast<size_t>(point)]; }

  // Filters one frame in place. `points` and `confidence` have point_count() entries (asserted);
  // `t_s` must increase from call to call (a repeated or earlier time leaves the state and
  // returns the held values). Does not allocate.
  void filter(double t_s, std::span<math::Vec3> points, std::span<const float> confidence);

  void reset();  // forget all state: the next frame initialises every point again

  // Samples with confidence below this neither start a point's filter nor steer it (weight 0: the
  // output holds); default 0. A tracker's made-up position for an unseen point (e.g. an off-screen
  // wrist at visibility 0.05) would otherwise become the filter's starting state.
  void set_min_confidence(double min_confidence) { min_confidence_ = min_confidence; }

 private:
  double min_confidence_ = 0.0;
  struct State {
    math::Vec3 x = math::Vec3::Zero();
    math::Vec3 dx = math::Vec3::Zero();
    math::Vec3 raw = math::Vec3::Zero();
    double t_s = 0.0;
    bool ready = false;
  };
  std::vector<OneEuroParams> params_;
  std::vector<State> state_;
};

// α of a first-order low-pass with cut-off `cutoff_hz` over a step of `dt_s` seconds.
double smoothing_alpha(double cutoff_hz, double dt_s);

}  // namespace keyrig::filter
