#include "keyrig/filter/fir_smoother.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace keyrig::filter {

Status FirSmootherParams::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  auto invalid = [](const char* field, const char* expected) {
    return make_error(ErrorCode::InvalidArgument, std::string("FirSmootherParams::") + field + ": expected " + expected);
  };
  if (!positive(window_s)) return invalid("window_s", "a finite value > 0");
  if (!non_negative(jitter_weight_per_hz)) return invalid("jitter_weight_per_hz", "a finite value ≥ 0");
  if (!positive(speed_ref_mps)) return invalid("speed_ref_mps", "a finite value > 0");
  if (!positive(speed_window_s)) return invalid("speed_window_s", "a finite value > 0");
  if (!non_negative(max_velocity_lag_frames)) return invalid("max_velocity_lag_frames", "a finite value ≥ 0");
  if (!positive(restart_residual)) return invalid("restart_residual", "a finite value > 0");
  if (!positive(restart_innovation)) return invalid("restart_innovation", "a finite value > 0");
  if (!non_negative(mismatch_from)) return invalid("mismatch_from", "a finite value ≥ 0");
  if (!(std::isfinite(mismatch_to) && mismatch_to > mismatch_from))
    return invalid("mismatch_to", "a finite value > mismatch_from");
  if (!(std::isfinite(mismatch_frames) && mismatch_frames >= 1.0)) return invalid("mismatch_frames", "a finite value ≥ 1");
  for (size_t i = 0; i < model.length_s.size(); ++i)
    if (!positive(model.length_s[i]) || !non_negative(model.variance_m2[i]))
      return invalid("model", "lengths finite and > 0, variances finite and ≥ 0");
  return Ok{};
}

FirSmoother::FirSmoother(const std::vector<std::string>& point_names, double frame_time_s, const KalmanPartParams& kalman,
                         const FirSmootherParams& params)
    : kalman_(point_names, kalman),
      params_(params),
      state_(point_names.size()),
      kalman_out_(point_names.size()),
      last_out_(point_names.size(), math::Vec3::Zero()) {
  if (!(frame_time_s > 0.0) || !std::isfinite(frame_time_s)) return;  // the Kalman filter alone
  frame_time_s_ = frame_time_s;
  const double fps = 1.0 / frame_time_s;
  taps_ = std::clamp(static_cast<int>(std::lround(std::min(params_.window_s * fps, 1e4))), 8, kMaxTaps);
  speed_lag_ = std::clamp(static_cast<int>(std::lround(std::min(params_.speed_window_s * fps, 1e4))), 1, kMaxTaps);
  speed_scale_ = 1.0 / (static_cast<double>(speed_lag_) * frame_time_s_ * params_.speed_ref_mps);
  // One set of banks per distinct σ (usually one for every point). The jitter weight starts at
  // jitter_weight_per_hz · fps and is lowered in half-octave steps until the model's velocity lag
  // of the most smoothing bank is at most max_velocity_lag_frames.
  std::vector<double> sigmas;
  for (size_t i = 0; i < state_.size(); ++i) {
    const keypoints::BodyPart part = keypoints::body_part_of(point_names[i]);
    state_[i].kalman_only = params_.legs_by_kalman && (part == keypoints::BodyPart::Leg || part == keypoints::BodyPart::Foot);
    const double sigma = kalman_.params(static_cast<int>(i)).measurement_sigma_m;
    auto at = std::find(sigmas.begin(), sigmas.end(), sigma);
    if (at == sigmas.end()) {
      sigmas.push_back(sigma);
      // (If no λ down to 2⁻²⁰ of the start meets the limit, the last one tried is kept.)
      double lambda = params_.jitter_weight_per_hz * fps;
      for (int step = 0; step < 40 && lambda > 0.0; ++step) {
        const std::vector<double> h = design_smoothing_fir(params_.model, fps, sigma, taps_, lambda);
        if (step == 39 || velocity_lag_frames(params_.model, fps, h) <= params_.max_velocity_lag_frames) break;
        lambda *= std::sqrt(0.5);
      }
      for (int b = 0; b < kBanks; ++b) {
        const std::vector<double> h = design_smoothing_fir(params_.model, fps, sigma, taps_, lambda, std::ldexp(1.0, b));
        banks_.insert(banks_.end(), h.begin(), h.end());
      }
      at = sigmas.end() - 1;
    }
    state_[i].design = static_cast<int>(at - sigmas.begin());
  }
  const size_t n = state_.size();
  samples_.assign(n * static_cast<size_t>(taps_), math::Vec3::Zero());
  weights_.assign(n * static_cast<size_t>(taps_), 0.0f);
  smoothed_.assign(n * static_cast<size_t>(speed_lag_ + 1), math::Vec3::Zero());
}

void FirSmoother::set_min_confidence(double min_confidence) {
  min_confidence_ = min_confidence;
  kalman_.set_min_confidence(min_confidence);
}

void FirSmoother::restart(Point& p) const {
  p.count = 0;
  p.speed_count = 0;
  p.kalman_share = 1.0;
  p.residual2 = 0.0;
}

void FirSmoother::reset() {
  kalman_.reset();
  for (Point& p : state_) restart(p);
  have_last_ = false;
}

math::Vec3 FirSmoother::estimate(size_t i, const Point& p, int bank, double& coverage) const {
  const auto l = static_cast<size_t>(taps_);
  const double* h = banks_.data() + (static_cast<size_t>(p.design) * kBanks + static_cast<size_t>(bank)) * l;
  const math::Vec3* y = samples_.data() + i * l;
  const float* w = weights_.data() + i * l;
  math::Vec3 sum = math::Vec3::Zero();
  double den = 0.0, seen = 0.0, most = 0.0;
  size_t slot = static_cast<size_t>(p.head);
  for (size_t k = 0; k < l; ++k) {
    const double hw = h[k] * static_cast<double>(w[slot]);
    sum += hw * y[slot];
    den += hw;
    if (w[slot] > 0.0f) seen += h[k];
    most = std::max(most, static_cast<double>(w[slot]));
    slot = slot == 0 ? l - 1 : slot - 1;
  }
  // The taps have negative parts: a small Σ hₖ wₖ (unconfident samples on the positive taps)
  // would amplify the rest. At least half the weight the window's most confident sample gives.
  coverage = den >= 0.5 * most && den > 0.0 ? seen : 0.0;
  return den > 0.0 ? math::Vec3(sum / den) : math::Vec3::Zero();
}

void FirSmoother::push(size_t i, Point& p, const math::Vec3& y, double w) {
  const auto l = static_cast<size_t>(taps_);
  p.head = static_cast<int>(static_cast<size_t>(p.head + 1) % l);
  samples_[i * l + static_cast<size_t>(p.head)] = y;
  weights_[i * l + static_cast<size_t>(p.head)] = static_cast<float>(w);
  p.count = std::min(p.count + 1, taps_);
}

void FirSmoother::filter(double t_s, std::span<math::Vec3> points, std::span<const float> confidence) {
  assert(points.size() == state_.size() && confidence.size() == state_.size());
  std::copy(points.begin(), points.end(), kalman_out_.begin());
  kalman_.filter(t_s, kalman_out_, confidence);
  if (taps_ == 0) {  // no design: the Kalman filter alone (which holds on repeated times itself)
    std::copy(kalman_out_.begin(), kalman_out_.end(), points.begin());
    return;
  }
  const double dt = t_s - last_t_s_;
  if (have_last_ && !(dt > 0.0)) {  // a repeated or earlier time: the last output again
    std::copy(last_out_.begin(), last_out_.end(), points.begin());
    return;
  }
  // Frames missing since the last call (a live tracker drops some): up to kMaxMissing enter the
  // windows as unconfident samples; any other spacing restarts every window.
  int missing = 0;
  if (have_last_) {
    const double steps = dt / frame_time_s_;
    const long k = std::lround(steps);
    if (steps >= 0.5 && steps < 1.5)
      missing = 0;  // the next frame, with its timing jitter
    else if (k >= 2 && k <= kMaxMissing + 1 && std::abs(steps - static_cast<double>(k)) < 0.25)
      missing = static_cast<int>(k) - 1;
    else
      for (Point& p : state_) restart(p);
  }
  last_t_s_ = t_s;
  have_last_ = true;
  const auto speed_slots = static_cast<size_t>(speed_lag_ + 1);
  for (size_t i = 0; i < state_.size(); ++i) {
    Point& p = state_[i];
    const math::Vec3& kal = kalman_out_[i];
    double w = std::clamp(static_cast<double>(confidence[i]), 0.0, 1.0);
    if (w < min_confidence_ || !points[i].allFinite()) w = 0.0;
    if (!kal.allFinite() || p.kalman_only) {  // never seen (left as given), or a leg: the Kalman output
      if (!kal.allFinite()) restart(p);
      points[i] = kal;
      last_out_[i] = kal;
      continue;
    }
    if (kalman_.innovation(static_cast<int>(i)) > params_.restart_innovation) restart(p);
    if (missing > 0 && p.count > 0) {
      for (int m = 0; m < missing; ++m) push(i, p, kal, 0.0);
      p.speed_count = 0;  // its ring holds one estimate per frame
    }
    push(i, p, w > 0.0 ? points[i] : kal, w);
    math::Vec3 out = kal;
    if (p.count == taps_) {
      double coverage = 0.0;
      const math::Vec3 base = estimate(i, p, 0, coverage);
      if (coverage < 0.5) {  // too little confident input in the window
        p.kalman_share = 1.0;
        p.speed_count = 0;
      } else {
        p.speed_head = static_cast<int>(static_cast<size_t>(p.speed_head + 1) % speed_slots);
        math::Vec3* ring = smoothed_.data() + i * speed_slots;
        ring[p.speed_head] = base;
        p.speed_count = std::min(p.speed_count + 1, speed_lag_ + 1);
        math::Vec3 fir = base;
        if (p.speed_count > speed_lag_) {
          const size_t oldest = static_cast<size_t>(p.speed_head + 1) % speed_slots;  // speed_lag_ frames back
          const double u = (base - ring[oldest]).norm() * speed_scale_;
          const double level = std::clamp(std::log2(1.0 + u * u), 0.0, static_cast<double>(kBanks - 1));
          const int b0 = std::min(static_cast<int>(level), kBanks - 2);
          const double frac = level - b0;
          double c0 = coverage, c1 = 0.0;
          const math::Vec3 e0 = b0 == 0 ? base : estimate(i, p, b0, c0);
          const math::Vec3 e1 = estimate(i, p, b0 + 1, c1);
          if (c0 >= 0.5 && c1 >= 0.5) fir = (1.0 - frac) * e0 + frac * e1;
        }
        // A sudden move both filters see: the Kalman filter's innovation above its own threshold
        // (it inflated) and the sample beyond restart_residual from this estimate.
        const KalmanParams& kp = kalman_.params(static_cast<int>(i));
        const double sigma2 = kp.measurement_sigma_m * kp.measurement_sigma_m;
        const double miss2 = w > 0.0 ? (points[i] - fir).squaredNorm() : 0.0;  // sample − estimate
        if (w > 0.0 && kalman_.innovation(static_cast<int>(i)) > kp.innovation_threshold &&
            miss2 > params_.restart_residual * sigma2) {
          restart(p);
          push(i, p, points[i], w);  // the window restarts at this sample
        } else {
          p.kalman_share = std::max(0.0, p.kalman_share - 1.0 / static_cast<double>(taps_));
          // Model mismatch: samples further from the estimate than the noise explains.
          if (w > 0.0) p.residual2 += (miss2 / (3.0 * sigma2) - p.residual2) / params_.mismatch_frames;
          const double mismatch = std::clamp((p.residual2 - params_.mismatch_from) / (params_.mismatch_to - params_.mismatch_from), 0.0, 1.0);
          const double share = std::max(p.kalman_share, mismatch);
          out = share * kal + (1.0 - share) * fir;
        }
      }
    }
    points[i] = out;
    last_out_[i] = out;
  }
}

}  // namespace keyrig::filter
