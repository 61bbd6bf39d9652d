#include "keyrig/filter/fir_design.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cassert>
#include <cmath>

namespace keyrig::filter {

double MotionModel::structure(double tau_s) const {
  double d = 0.0;
  for (size_t i = 0; i < length_s.size(); ++i) {
    const double u = tau_s / length_s[i];
    d += variance_m2[i] * -std::expm1(-u * u);
  }
  return d;
}

MotionModel MotionModel::mocap() {
  // Non-negative least squares, relative error, on D(k / 120 s), k = 1 … 120, of CMU 02_01 and
  // 05_06 (geometric mean of the two clips; bench/lti_filter_bound.py computes D). The 6.4 s term
  // is the near-quadratic part (≈ 0.70 m²/s² · τ²: the slow drift of a walking body).
  return {.length_s = {0.1, 0.2, 0.4, 6.4}, .variance_m2 = {0.0018289, 0.012434, 0.26822, 28.602}};
}

std::vector<double> design_smoothing_fir(const MotionModel& model, double fps, double sigma_m, int taps,
                                         double jitter_weight, double model_scale) {
  assert(fps > 0.0 && sigma_m > 0.0 && taps >= 1 && jitter_weight >= 0.0);
  const double dt = 1.0 / fps, noise = 3.0 * sigma_m * sigma_m;  // E|n|², three axes
  const int n = taps;
  std::vector<double> table(static_cast<size_t>(n + 2));  // D(k frames), k = 0 … n + 1
  for (int k = 0; k < n + 2; ++k) table[static_cast<size_t>(k)] = model_scale * model.structure(static_cast<double>(k) * dt);
  auto d = [&](int k) { return table[static_cast<size_t>(k)]; };
  // Bias: with Σ h = 1, E|x(t) − Σ hⱼ x(t − j)|² = Σⱼₖ hⱼ hₖ · ½ (D(j) + D(k) − D(|j − k|)).
  Eigen::MatrixXd a(n, n);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < n; ++k) a(j, k) = 0.5 * (d(j) + d(k) - d(std::abs(j - k))) + (j == k ? noise : 0.0);
  // Jitter: the output's second difference has the coefficients g = C·h (C: h convolved with
  // 1, −2, 1; Σ g = 0), so E|Σ gₘ y(t − m)|² = gᵀ (−½ D(|m − m'|) + noise · I) g.
  Eigen::MatrixXd second(n + 2, n + 2), conv = Eigen::MatrixXd::Zero(n + 2, n);
  for (int m = 0; m < n + 2; ++m)
    for (int k = 0; k < n + 2; ++k) second(m, k) = -0.5 * d(std::abs(m - k)) + (m == k ? noise : 0.0);
  for (int k = 0; k < n; ++k) conv(k, k) = 1.0, conv(k + 1, k) = -2.0, conv(k + 2, k) = 1.0;
  a += jitter_weight * conv.transpose() * second * conv;
  // Minimise hᵀ A h subject to Σ h = 1: h ∝ A⁻¹ 1.
  const Eigen::VectorXd q = a.ldlt().solve(Eigen::VectorXd::Ones(n));
  std::vector<double> h(static_cast<size_t>(n));
  const double sum = q.sum();
  for (int k = 0; k < n; ++k) h[static_cast<size_t>(k)] = q(k) / sum;
  return h;
}

double velocity_lag_frames(const MotionModel& model, double fps, std::span<const double> taps) {
  const double dt = 1.0 / fps;
  // Cross-covariance of the output's velocity at t + s with the motion's at t, per shift s.
  const int n = static_cast<int>(taps.size()), reach = n + 4;
  // The velocity autocovariance at u frames, E[(x(a) − x(a − 1))·(x(b) − x(b − 1))] with a − b = u
  // (|u| ≤ reach + n), from D at 0 … reach + n + 1 frames.
  std::vector<double> table(static_cast<size_t>(reach + n + 2));
  for (size_t k = 0; k < table.size(); ++k) table[k] = model.structure(static_cast<double>(k) * dt);
  auto g = [&](int u) {
    auto d = [&](int k) { return table[static_cast<size_t>(k)]; };
    return 0.5 * (d(std::abs(u + 1)) + d(std::abs(u - 1)) - 2.0 * d(std::abs(u)));
  };
  std::vector<double> c(static_cast<size_t>(2 * reach + 1));
  for (int s = -reach; s <= reach; ++s) {
    double v = 0.0;
    for (int k = 0; k < n; ++k) v += taps[static_cast<size_t>(k)] * g(s - k);
    c[static_cast<size_t>(s + reach)] = v;
  }
  const auto best = std::max_element(c.begin(), c.end());
  const int i = static_cast<int>(best - c.begin());
  double shift = i - reach;
  if (i > 0 && i + 1 < static_cast<int>(c.size())) {  // the peak, parabolic (as eval::lag_frames)
    const double a = c[static_cast<size_t>(i - 1)], b = *best, e = c[static_cast<size_t>(i + 1)];
    const double denom = a - 2.0 * b + e;
    if (denom < 0.0) shift += 0.5 * (a - e) / denom;
  }
  return shift;
}

}  // namespace keyrig::filter
