#include "keyrig/filter/one_euro.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace keyrig::filter {

double smoothing_alpha(double cutoff_hz, double dt_s) {
  const double tau = 1.0 / (2.0 * std::numbers::pi * cutoff_hz);
  return 1.0 / (1.0 + tau / dt_s);
}

Status OneEuroParams::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(min_cutoff_hz))
    return make_error(ErrorCode::InvalidArgument, "OneEuroParams::min_cutoff_hz: expected a finite value > 0");
  if (!std::isfinite(beta) || beta < 0.0)
    return make_error(ErrorCode::InvalidArgument, "OneEuroParams::beta: expected a finite value ≥ 0");
  if (!positive(derivative_cutoff_hz))
    return make_error(ErrorCode::InvalidArgument,
                      "OneEuroParams::derivative_cutoff_hz: expected a finite value > 0");
  if (!(lag_compensation >= 0.0 && lag_compensation <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "OneEuroParams::lag_compensation: expected a value in [0, 1]");
  return Ok{};
}

OneEuroFilter::OneEuroFilter(const std::vector<std::string>& point_names, const OneEuroPartParams& params)
    : OneEuroFilter(params.per_point(point_names)) {}

OneEuroFilter::OneEuroFilter(std::vector<OneEuroParams> per_point)
    : params_(std::move(per_point)), state_(params_.size()) {}

void OneEuroFilter::reset() { std::fill(state_.begin(), state_.end(), State{}); }

void OneEuroFilter::filter(double t_s, std::span<math::Vec3> points, std::span<const float> confidence) {
  assert(points.size() == params_.size() && confidence.size() == params_.size());
  for (size_t i = 0; i < params_.size(); ++i) {
    State& s = state_[i];
    double w = std::clamp(static_cast<double>(confidence[i]), 0.0, 1.0);
    if (w < min_confidence_) w = 0.0;
    if (!s.ready) {
      if (w > 0.0) s = State{points[i], math::Vec3::Zero(), points[i], t_s, true};
      continue;  // unconfident before the first sample: left as given
    }
    const double dt = t_s - s.t_s;
    if (!(dt > 0.0) || w == 0.0) {
      points[i] = s.x;
      continue;
    }
    const OneEuroParams& p = params_[i];
    const math::Vec3 dx = (points[i] - s.raw) / dt;
    s.dx += w * smoothing_alpha(p.derivative_cutoff_hz, dt) * (dx - s.dx);
    const double fc = p.min_cutoff_hz + p.beta * s.dx.norm();
    const double a = w * smoothing_alpha(fc, dt);
    s.x += a * (points[i] - s.x);
    s.raw = points[i];
    s.t_s = t_s;
    points[i] = s.x + (p.lag_compensation * dt * (1.0 - a) / a) * s.dx;
  }
}

}  // namespace keyrig::filter
