#include "keyrig/filter/kalman.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace keyrig::filter {

namespace {

using Mat3 = std::array<std::array<double, 3>, 3>;

// Spread of a freshly started point's velocity (m/s) and acceleration (m/s²): wide enough that
// the first few measurements set them, not the prior.
constexpr double kInitialSpeedSigma = 1.0;
constexpr double kInitialAccelerationSigma = 10.0;

Mat3 initial_covariance(double position_variance, KalmanParams::Model model) {
  Mat3 p{};
  p[0][0] = position_variance;
  p[1][1] = kInitialSpeedSigma * kInitialSpeedSigma;
  p[2][2] = model == KalmanParams::Model::ConstantAcceleration ? kInitialAccelerationSigma * kInitialAccelerationSigma : 0.0;
  return p;
}

}  // namespace

Status KalmanParams::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (model != Model::ConstantVelocity && model != Model::ConstantAcceleration)
    return make_error(ErrorCode::InvalidArgument, "KalmanParams::model: unknown model");
  if (!positive(process_noise))
    return make_error(ErrorCode::InvalidArgument, "KalmanParams::process_noise: expected a finite value > 0");
  if (!positive(measurement_sigma_m))
    return make_error(ErrorCode::InvalidArgument, "KalmanParams::measurement_sigma_m: expected a finite value > 0");
  if (!non_negative(speed_ref_mps))
    return make_error(ErrorCode::InvalidArgument, "KalmanParams::speed_ref_mps: expected a finite value ≥ 0");
  if (!positive(innovation_threshold))
    return make_error(ErrorCode::InvalidArgument, "KalmanParams::innovation_threshold: expected a finite value > 0");
  if (!non_negative(innovation_gain))
    return make_error(ErrorCode::InvalidArgument, "KalmanParams::innovation_gain: expected a finite value ≥ 0");
  if (!positive(reset_after_s))
    return make_error(ErrorCode::InvalidArgument, "KalmanParams::reset_after_s: expected a finite value > 0");
  return Ok{};
}

KalmanFilter::KalmanFilter(const std::vector<std::string>& point_names, const KalmanPartParams& params)
    : KalmanFilter(params.per_point(point_names)) {}

KalmanFilter::KalmanFilter(std::vector<KalmanParams> per_point)
    : params_(std::move(per_point)), state_(params_.size()) {}

void KalmanFilter::reset() { std::fill(state_.begin(), state_.end(), State{}); }

void KalmanFilter::filter(double t_s, std::span<math::Vec3> points, std::span<const float> confidence) {
  assert(points.size() == params_.size() && confidence.size() == params_.size());
  for (size_t i = 0; i < params_.size(); ++i) {
    State& s = state_[i];
    const KalmanParams& p = params_[i];
    double w = std::clamp(static_cast<double>(confidence[i]), 0.0, 1.0);
    if (w < min_confidence_ || !points[i].allFinite()) w = 0.0;  // a NaN sample is no measurement
    const double r = p.measurement_sigma_m * p.measurement_sigma_m;
    const double dt = t_s - s.t_s;
    s.innovation = 0.0;
    if (w > 0.0 && (!s.ready || dt > p.reset_after_s)) {
      s.innovation = std::numeric_limits<double>::infinity();
      s.x = {points[i], math::Vec3::Zero(), math::Vec3::Zero()};
      s.cov = initial_covariance(r / w, p.model);
      s.t_s = t_s;
      s.ready = true;
      continue;  // the first sample is its own estimate
    }
    if (!s.ready) continue;  // never seen: left as given
    if (!(dt > 0.0) || w == 0.0) {
      points[i] = s.x[0];
      continue;
    }
    const bool ca = p.model == KalmanParams::Model::ConstantAcceleration;
    // Transition F(dt) and the discrete white-noise covariance Q(dt) (per unit spectral density).
    const double d2 = dt * dt, d3 = d2 * dt;
    const Mat3 f = ca ? Mat3{{{1.0, dt, 0.5 * d2}, {0.0, 1.0, dt}, {0.0, 0.0, 1.0}}}
                      : Mat3{{{1.0, dt, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 0.0}}};
    const double d4 = d3 * dt, d5 = d4 * dt;
    const Mat3 q = ca ? Mat3{{{d5 / 20.0, d4 / 8.0, d3 / 6.0}, {d4 / 8.0, d3 / 3.0, d2 / 2.0}, {d3 / 6.0, d2 / 2.0, dt}}}
                      : Mat3{{{d3 / 3.0, d2 / 2.0, 0.0}, {d2 / 2.0, dt, 0.0}, {0.0, 0.0, 0.0}}};
    // Predict.
    const math::Vec3 p_pred = s.x[0] + dt * s.x[1] + (ca ? 0.5 * d2 : 0.0) * s.x[2];
    const math::Vec3 v_pred = s.x[1] + (ca ? dt : 0.0) * s.x[2];
    const math::Vec3 a_pred = ca ? s.x[2] : math::Vec3::Zero();
    double q_eff = p.process_noise;
    if (p.speed_ref_mps > 0.0) {
      const double u = s.x[1].norm() / p.speed_ref_mps;
      q_eff *= 1.0 + u * u;
    }
    Mat3 fp{}, pp{};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        for (int k = 0; k < 3; ++k) fp[a][b] += f[a][k] * s.cov[k][b];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        double v = q_eff * q[a][b];
        for (int k = 0; k < 3; ++k) v += fp[a][k] * f[b][k];
        pp[a][b] = v;
      }
    // Innovation, and inflation on a sudden move.
    const math::Vec3 y = points[i] - p_pred;
    const double rw = r / w;
    const double e2 = y.squaredNorm() / (pp[0][0] + rw);
    s.innovation = e2;
    if (e2 > p.innovation_threshold && p.innovation_gain > 0.0) {
      const double m = 1.0 + p.innovation_gain * (e2 - p.innovation_threshold);
      for (auto& row : pp)
        for (double& v : row) v *= m;
    }
    // Update.
    const double sv = pp[0][0] + rw;
    const double k0 = pp[0][0] / sv, k1 = pp[1][0] / sv, k2 = pp[2][0] / sv;
    s.x = {p_pred + k0 * y, v_pred + k1 * y, a_pred + k2 * y};
    const double kk[3] = {k0, k1, k2};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) s.cov[a][b] = pp[a][b] - kk[a] * pp[0][b];
    s.t_s = t_s;
    points[i] = s.x[0];
  }
}

}  // namespace keyrig::filter
