// keyrig/filter/fir_design.hpp — causal smoothing filters designed from a model of how tracked
// body points move, for a given frame rate and tracker noise (no fitting to the stream itself).
//
// Units: metres, seconds. The model is a structure function D(τ) = E|x(t + τ) − x(t)|² (m², summed
// over the three axes) of body points, written as a sum of Gaussian variograms
//   D(τ) = Σᵢ cᵢ · (1 − exp(−(τ / ℓᵢ)²)),   cᵢ ≥ 0,
// which is a valid structure function at every lag (each term is one of a stationary process with
// a Gaussian covariance), so the design below is well posed at any frame rate. MotionModel::mocap()
// is fitted (within 6.3 % from 1/120 s to 1 s) to the joints of the CMU walk 02_01 and dance 05_06
// (docs/filtering.md, "A smoother designed from a motion model").
//
// design_smoothing_fir returns the taps h₀ … h_{L−1} (Σ h = 1; output at t = Σ hₖ·y(t − k·Δt)) that
// minimise, for samples y = x + n with white noise n of σ per axis,
//   E|x(t) − Σ hₖ y(t − kΔt)|²  +  λ · E|second difference of the output|²
// (the bias and noise of the estimate, and its jitter), all quadratic forms in D and σ: one
// L-square linear solve. `model_scale` multiplies D (faster motion: less smoothing).
#pragma once

#include <array>
#include <span>
#include <vector>

namespace keyrig::filter {

struct MotionModel {
  std::array<double, 4> length_s{};     // ℓᵢ, seconds, > 0
  std::array<double, 4> variance_m2{};  // cᵢ, m², ≥ 0
  double structure(double tau_s) const;  // D(τ), m²; D(0) = 0, even in τ
  static MotionModel mocap();            // the built-in model (above)
};

// Taps for `fps` frames per second (> 0), noise `sigma_m` per axis (> 0), `taps` ≥ 1 taps and
// jitter weight `jitter_weight` ≥ 0. Allocates (a setup step, not per frame).
std::vector<double> design_smoothing_fir(const MotionModel& model, double fps, double sigma_m, int taps,
                                         double jitter_weight, double model_scale = 1.0);

// The delay, in frames, of the filtered motion's velocity behind the motion's own, under the model:
// the shift that maximises their cross-covariance (peak refined by a parabola, as eval::lag_frames
// measures it on clips). Noise does not enter (it is independent of the motion).
double velocity_lag_frames(const MotionModel& model, double fps, std::span<const double> taps);

}  // namespace keyrig::filter
