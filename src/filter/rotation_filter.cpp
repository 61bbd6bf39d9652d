#include "keyrig/filter/rotation_filter.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "keyrig/core/parallel.hpp"
#include "keyrig/filter/zero_phase.hpp"
#include "keyrig/keypoints/frame_rate.hpp"
#include "keyrig/math/conventions.hpp"

namespace keyrig::filter {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

math::Vec4 coeffs(const math::Quat& q) { return math::Vec4(q.x(), q.y(), q.z(), q.w()); }
math::Quat from_coeffs(const math::Vec4& v) {
  const math::Vec4 u = v.norm() > 1e-12 ? math::Vec4(v.normalized()) : math::Vec4(0, 0, 0, 1);
  return math::quat_from_xyzw(u[0], u[1], u[2], u[3]);
}
math::Quat twist_quat(const math::Vec3& axis, double angle) {
  return math::Quat(Eigen::AngleAxisd(angle, axis));
}
double twist_angle(const math::Quat& twist, const math::Vec3& axis) {
  return 2.0 * std::atan2(twist.vec().dot(axis), twist.w());
}
// `angle` shifted by a multiple of 2π to lie within π of `reference`.
double unwrap(double angle, double reference) {
  return angle - kTwoPi * std::round((angle - reference) / kTwoPi);
}

}  // namespace

double RotationFilterParams::strength_of(const std::string& joint_name) const {
  for (const auto& [name, s] : strength)
    if (name == joint_name) return s;
  return default_strength;
}

Status RotationFilterParams::validate() const {
  KEYRIG_TRY_STATUS(stream_swing.validate());
  KEYRIG_TRY_STATUS(stream_twist.validate());
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(offline_swing_hz))
    return make_error(ErrorCode::InvalidArgument, "RotationFilterParams::offline_swing_hz: expected a finite value > 0");
  if (!positive(offline_twist_hz))
    return make_error(ErrorCode::InvalidArgument, "RotationFilterParams::offline_twist_hz: expected a finite value > 0");
  if (!std::isfinite(default_strength) || default_strength < 0.0)
    return make_error(ErrorCode::InvalidArgument, "RotationFilterParams::default_strength: expected a finite value ≥ 0");
  for (const auto& [name, s] : strength)
    if (!std::isfinite(s) || s < 0.0)
      return make_error(ErrorCode::InvalidArgument,
                        "RotationFilterParams::strength of '" + name + "': expected a finite value ≥ 0");
  if (threads < 0) return make_error(ErrorCode::InvalidArgument, "RotationFilterParams::threads: expected a value ≥ 0");
  if (!(stream_max_twist_speed_dps > 0.0))  // NaN too; +inf: no limit
    return make_error(ErrorCode::InvalidArgument, "RotationFilterParams::stream_max_twist_speed_dps: expected a value > 0");
  return Ok{};
}

math::Quat rest_rotation(const skeleton::Skeleton& skel, int joint) {
  return skel.rest_local(joint).rotation.normalized();
}

math::Vec3 bone_axis(const skeleton::Skeleton& skel, int joint) {
  const math::Vec3& tail = skel.tail_local(joint);
  return tail.norm() > 1e-9 ? math::Vec3(tail.normalized()) : math::Vec3::UnitY();
}

SwingTwist swing_twist(const math::Quat& q, const math::Vec3& axis) {
  const math::Vec3 along = q.vec().dot(axis) * axis;
  math::Vec4 t(along.x(), along.y(), along.z(), q.w());
  // A half-turn swing leaves no twist component: any twist is then as good; take none.
  const math::Quat twist = t.norm() < 1e-9 ? math::Quat::Identity() : from_coeffs(t);
  return {math::Quat(q * twist.conjugate()).normalized(), twist};
}

RotationFilter::RotationFilter(const skeleton::Skeleton& skel, std::vector<int> joints,
                               const RotationFilterParams& params)
    : joints_(std::move(joints)),
      params_(params),
      max_twist_speed_radps_(math::rad_from_deg(params.stream_max_twist_speed_dps)),
      state_(joints_.size()) {
  for (int j : joints_) {
    axes_.push_back(bone_axis(skel, j));
    rest_.push_back(rest_rotation(skel, j));
    strength_.push_back(params.strength_of(skel.name(j)));
  }
}

void RotationFilter::reset() { std::fill(state_.begin(), state_.end(), State{}); }

void RotationFilter::filter(double t_s, std::span<math::Quat> rotations) {
  assert(rotations.size() == joints_.size());
  for (size_t k = 0; k < joints_.size(); ++k) {
    if (strength_[k] <= 0.0) continue;
    State& s = state_[k];
    math::Quat q = rotations[k];
    if (s.ready && q.coeffs().dot(s.previous.coeffs()) < 0.0) q.coeffs() = -q.coeffs();
    const SwingTwist st = swing_twist(rest_[k].conjugate() * q, axes_[k]);
    math::Vec4 swing = coeffs(st.swing);
    const double raw = s.ready ? unwrap(twist_angle(st.twist, axes_[k]), s.raw_twist) : twist_angle(st.twist, axes_[k]);
    if (!s.ready) {
      s.swing = swing;
      s.twist = raw;
      s.raw_twist = raw;
      s.previous = q;
      s.t_s = t_s;
      s.ready = true;
      rotations[k] = q;
      continue;
    }
    const double dt = t_s - s.t_s;
    if (!(dt > 0.0)) {
      rotations[k] = (rest_[k] * from_coeffs(s.swing) * twist_quat(axes_[k], s.twist)).normalized();
      continue;
    }
    if (swing.dot(s.swing) < 0.0) swing = -swing;
    const double inv = 1.0 / strength_[k];
    const OneEuroParams& ps = params_.stream_swing;
    const math::Vec4 dsw = (swing - s.swing) / dt;
    s.dswing += smoothing_alpha(ps.derivative_cutoff_hz * inv, dt) * (dsw - s.dswing);
    // |dq/dt| of a unit quaternion is half the angular speed.
    const double fc_swing = (ps.min_cutoff_hz + ps.beta * 2.0 * s.dswing.norm()) * inv;
    s.swing += smoothing_alpha(fc_swing, dt) * (swing - s.swing);
    s.swing.normalize();
    const OneEuroParams& pt = params_.stream_twist;
    // The speed limit keeps the filtered twist behind a jump: measured from it, the raw twist may
    // be more than a half-turn away, the short way round lies the other way, and the gap is no
    // speed of the input. Re-based (the same rotation) and with its speed capped at the limit.
    s.twist = unwrap(s.twist, raw);
    const double max_speed = max_twist_speed_radps_;
    const double dtw = std::clamp((raw - s.twist) / dt, -max_speed, max_speed);
    s.dtwist += smoothing_alpha(pt.derivative_cutoff_hz * inv, dt) * (dtw - s.dtwist);
    const double fc_twist = (pt.min_cutoff_hz + pt.beta * std::abs(s.dtwist)) * inv;
    const double max_step = max_speed * dt;
    s.twist += std::clamp(smoothing_alpha(fc_twist, dt) * (raw - s.twist), -max_step, max_step);
    s.raw_twist = raw;
    s.previous = q;
    s.t_s = t_s;
    math::Quat out = (rest_[k] * from_coeffs(s.swing) * twist_quat(axes_[k], s.twist)).normalized();
    if (out.coeffs().dot(q.coeffs()) < 0.0) out.coeffs() = -out.coeffs();
    rotations[k] = out;
  }
}

Status smooth_rotations_zero_phase(const skeleton::Skeleton& skel, std::span<const int> joints,
                                   std::span<const double> times_s, std::vector<math::Quat>& rotations,
                                   const RotationFilterParams& params) {
  KEYRIG_TRY_STATUS(params.validate());
  const size_t nj = joints.size();
  const size_t frames = times_s.size();
  if (rotations.size() != nj * frames)
    return make_error(ErrorCode::InvalidArgument, "smooth_rotations_zero_phase: expected " +
                                                      std::to_string(nj * frames) + " rotations, got " +
                                                      std::to_string(rotations.size()));
  if (frames < 2) return Ok{};
  const double fps = keypoints::sample_fps(times_s);
  // Joints are independent: each range of joints is filtered with its own scratch.
  parallel_for(nj, params.threads, [&](size_t k_begin, size_t k_end) {
    std::vector<double> sw[4], tw(frames), scratch;
    for (auto& v : sw) v.resize(frames);
    for (size_t k = k_begin; k < k_end; ++k) {
      const int j = joints[k];
      const double strength = params.strength_of(skel.name(j));
      if (strength <= 0.0) continue;
      const math::Vec3 axis = bone_axis(skel, j);
      const math::Quat rest = rest_rotation(skel, j);
      math::Quat previous = math::Quat::Identity();
      math::Vec4 previous_swing = math::Vec4::Zero();
      for (size_t f = 0; f < frames; ++f) {
        math::Quat q = rotations[f * nj + k];
        if (f > 0 && q.coeffs().dot(previous.coeffs()) < 0.0) q.coeffs() = -q.coeffs();
        rotations[f * nj + k] = q;
        previous = q;
        const SwingTwist st = swing_twist(rest.conjugate() * q, axis);
        math::Vec4 s = coeffs(st.swing);
        if (f > 0 && s.dot(previous_swing) < 0.0) s = -s;
        previous_swing = s;
        for (int c = 0; c < 4; ++c) sw[c][f] = s[c];
        const double a = twist_angle(st.twist, axis);
        tw[f] = f > 0 ? unwrap(a, tw[f - 1]) : a;
      }
      for (auto& v : sw) filtfilt_lowpass(v, params.offline_swing_hz / strength, fps, scratch);
      filtfilt_lowpass(tw, params.offline_twist_hz / strength, fps, scratch);
      for (size_t f = 0; f < frames; ++f) {
        math::Quat out =
            (rest * from_coeffs(math::Vec4(sw[0][f], sw[1][f], sw[2][f], sw[3][f])) * twist_quat(axis, tw[f]))
                .normalized();
        if (out.coeffs().dot(rotations[f * nj + k].coeffs()) < 0.0) out.coeffs() = -out.coeffs();
        rotations[f * nj + k] = out;
      }
    }
  });
  return Ok{};
}

}  // namespace keyrig::filter
