#include "keyrig/filter/root_from_feet.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace keyrig::filter {

using math::Vec3;

Status RootFromFeetParams::validate() const {
  auto invalid = [](const char* field, const char* what) {
    return make_error(ErrorCode::InvalidArgument, std::string(field) + " must be " + what, "RootFromFeetParams");
  };
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  const std::pair<const char*, double> positives[] = {{"stance_band_m", stance_band_m},   {"flight_height_m", flight_height_m},
                                                      {"speed_sigma_mps", speed_sigma_mps}, {"smoothing_s", smoothing_s},
                                                      {"gate_time_s", gate_time_s},       {"coast_time_s", coast_time_s}};
  for (const auto& [field, v] : positives)
    if (!positive(v)) return invalid(field, "> 0");
  if (!(min_speed_mps >= 0.0) || !std::isfinite(min_speed_mps)) return invalid("min_speed_mps", ">= 0");
  if (!(slope_prior_m2_s > 0.0) || !std::isfinite(slope_prior_m2_s)) return invalid("slope_prior_m2_s", "> 0");
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0)) return invalid("min_confidence", "in [0, 1]");
  return Ok{};
}

namespace {

const double kMaxSlope = std::tan(0.6);  // rise per metre

// The body centre's points: `pelvis` or `mid_hip`, else `left_hip` and `right_hip`; empty if none.
std::vector<int> centre_points(const std::vector<std::string>& names) {
  auto find = [&](const char* name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  };
  for (const char* name : {"pelvis", "mid_hip"})
    if (const int i = find(name); i >= 0) return {i};
  const int l = find("left_hip"), r = find("right_hip");
  if (l < 0 || r < 0) return {};
  return {l, r};
}

}  // namespace

RootFromFeet::RootFromFeet(const std::vector<std::string>& point_names, RootFromFeetParams params,
                           std::size_t memory_frames)
    : params_(params), memory_frames_(memory_frames), floor_(0.05, memory_frames) {
  for (size_t i = 0; i < point_names.size(); ++i)
    for (const char* side : {"left_", "right_"})
      for (const char* foot : {"ankle", "heel", "foot_index"})
        if (point_names[i] == std::string(side) + foot) {
          feet_.push_back(static_cast<int>(i));
          (side[0] == 'l' ? has_left_ : has_right_) = true;
        }
  previous_.assign(feet_.size(), Vec3::Zero());
  seen_.assign(feet_.size(), false);
  centre_ = centre_points(point_names);
}

FixedRootWatch::FixedRootWatch(const std::vector<std::string>& point_names, double tolerance_m, double min_confidence)
    : centre_(centre_points(point_names)), tolerance_m_(tolerance_m), min_confidence_(min_confidence) {
  if (centre_.empty()) fixed_ = height_fixed_ = false;  // nothing tells
}

bool FixedRootWatch::observe(std::span<const Vec3> points, std::span<const float> confidence) {
  if (!fixed_) return false;
  Vec3 c = Vec3::Zero();
  for (int p : centre_) {
    const size_t i = static_cast<size_t>(p);
    if (confidence[i] < min_confidence_ || !points[i].allFinite()) return fixed_;
    c += points[i];
  }
  c /= static_cast<double>(centre_.size());
  if (!have_first_) {
    first_ = c;
    have_first_ = true;
  } else {
    if (Eigen::Vector2d(c.x() - first_.x(), c.z() - first_.z()).norm() > tolerance_m_)
      fixed_ = height_fixed_ = false;  // the source moves its root itself
    if (std::abs(c.y() - first_.y()) > tolerance_m_) height_fixed_ = false;
  }
  return fixed_;
}

HeldCentre watch_held_centre(const keypoints::KeypointClip& clip, double min_confidence) {
  FixedRootWatch watch(clip.names, 0.01, min_confidence);
  const size_t n = static_cast<size_t>(clip.point_count());
  for (size_t f = 0; f < static_cast<size_t>(clip.frame_count()); ++f)
    watch.observe(std::span<const Vec3>(clip.positions).subspan(f * n, n),
                  std::span<const float>(clip.confidence).subspan(f * n, n));
  return watch.held();
}

void RootFromFeet::push(double dt_s, std::span<Vec3> points, std::span<const float> confidence, HeldCentre held,
                        double depth_gain) {
  if (!usable()) return;
  const bool move = held != HeldCentre::None;
  auto seen_now = [&](size_t k) {
    const size_t i = static_cast<size_t>(feet_[k]);
    return confidence[i] >= params_.min_confidence && points[i].allFinite();
  };
  if (!move) velocity_.setZero(), slow_velocity_.setZero();
  // Foot points relative to the body's centre (what the source holds in place): a stage that moves
  // whole frames (a smoothing of the centre, a shift) is not a step.
  Vec3 centre = Vec3::Zero();
  bool have_centre = !centre_.empty();
  for (int p : centre_) {
    const size_t i = static_cast<size_t>(p);
    have_centre = have_centre && confidence[i] >= params_.min_confidence && points[i].allFinite();
    centre += points[i];
  }
  centre = have_centre ? Vec3(centre / static_cast<double>(centre_.size())) : Vec3::Zero();
  // Held in 3D, heights are relative to the centre too; otherwise they are the source's own.
  const bool full = held == HeldCentre::Full;
  if (!full) centre.y() = 0.0;
  const bool new_reference = have_centre != had_centre_ || full != had_full_;
  if (new_reference) std::fill(seen_.begin(), seen_.end(), false);  // another reference
  if (full != had_full_) floor_ = RunningQuantile(0.05, memory_frames_);  // heights of another kind
  had_full_ = full;
  // Heights above the sloped floor through the centre (depth gained).
  auto floor_height = [&](const Vec3& p) {
    const Vec3 r = p - centre;
    return r.y() - slope_.x() * r.x() - slope_.y() * depth_gain * r.z();
  };
  // The lowest foot point seen now, and the lowest of those seen in the previous frame too.
  double lowest = std::numeric_limits<double>::infinity(), lower = lowest;
  for (size_t k = 0; k < feet_.size(); ++k) {
    if (!seen_now(k)) continue;
    const double h = floor_height(points[static_cast<size_t>(feet_[k])]);
    lowest = std::min(lowest, h);
    if (seen_[k]) lower = std::min(lower, h);
  }
  if (full) {
    // The lowest foot point stays at the height it first had (on the floor by then).
    if (std::isfinite(lowest)) {
      if (!have_height_reference_ || new_reference) {
        height_reference_ = lowest + height_;  // no jump where the reference changes
        have_height_reference_ = true;
      }
      height_ = height_reference_ - lowest;
    }
  }
  if (move && dt_s >= 1e-6 && std::isfinite(dt_s)) {
    // The floor: the running 5th percentile of the lowest foot point (relative to the centre when
    // held in 3D: a frame without its centre says nothing then).
    const bool comparable = have_centre || !full;
    if (std::isfinite(lower) && comparable) floor_.add(lower);
    bool stepped = false;
    if (comparable && lower <= floor_.value() + params_.flight_height_m) {
      // Each foot point seen in both frames, weighted by how near it is to the lowest one's height
      // and by how still it would stand in the world if the body kept its last velocity (rising
      // along the floor): in early stance the heel or ankle, in late stance the toe.
      const Vec3 body(velocity_.x(), slope_.dot(Eigen::Vector2d(velocity_.x(), velocity_.z())), velocity_.z());
      Vec3 feet_step = Vec3::Zero(), still_step = Vec3::Zero();
      double weight = 0.0, still_weight = 0.0;
      for (size_t k = 0; k < feet_.size(); ++k) {
        if (!seen_[k] || !seen_now(k)) continue;
        const Vec3& p = points[static_cast<size_t>(feet_[k])];
        Vec3 relative = (p - centre - previous_[k]) / dt_s;
        relative.z() *= depth_gain;  // the tracker's depth compression undone
        const double world_speed = (relative + body).norm() / params_.speed_sigma_mps;
        const double still = std::exp(-0.5 * world_speed * world_speed);
        const double w = std::clamp(1.0 - (floor_height(p) - lower) / params_.stance_band_m, 0.0, 1.0) * still;
        feet_step += w * relative;
        weight += w;
        still_step += still * relative;
        still_weight += still;
      }
      // No foot point that could be standing (every one would move fast in the world: a left/right
      // swap, a glitch) is no evidence: the body coasts as off the floor.
      if (weight < 1e-3) {
        velocity_ *= std::exp(-dt_s / params_.coast_time_s);
      } else {
        // Smoothed over smoothing_s: a step's velocity is smooth, tracker noise is not.
        const double a = 1.0 - std::exp(-dt_s / params_.smoothing_s);
        velocity_ += a * (Vec3(-feet_step.x(), 0.0, -feet_step.z()) / weight - velocity_);
        still_velocity_ += a * (Vec3(-still_step / still_weight) - still_velocity_);
        stepped = true;
      }
    } else {
      // Both feet off the floor (a run's flight, a jump): the body keeps its last velocity, fading.
      velocity_ *= std::exp(-dt_s / params_.coast_time_s);
    }
    // Tracker noise is not a step: the body moves by g · velocity, where g = s² / (s² + min²)
    // of the speed s of the velocity averaged over gate_time_s (noise averages out there, a walk
    // does not: walking at 1.2 m/s keeps 98 %).
    const double b = 1.0 - std::exp(-dt_s / params_.gate_time_s);
    slow_velocity_ += b * (velocity_ - slow_velocity_);
    const double v2 = slow_velocity_.squaredNorm(), m2 = params_.min_speed_mps * params_.min_speed_mps;
    if (v2 > 0.0) {
      const double g = v2 / (v2 + m2);
      if (stepped && !slope_fixed_) {
        // The floor's slope: the still feet's rise regressed on their run, weighted as they move
        // the body, with the prior towards level (a 2×2 solve).
        const Eigen::Vector2d run(still_velocity_.x(), still_velocity_.z());
        run_run_ += (g * dt_s) * run * run.transpose();
        run_rise_ += (g * dt_s * still_velocity_.y()) * run;
        const Eigen::Matrix2d m = run_run_ + params_.slope_prior_m2_s * Eigen::Matrix2d::Identity();
        const double det = m.determinant();
        if (det > 0.0) {
          slope_ = Eigen::Vector2d(m(1, 1) * run_rise_.x() - m(0, 1) * run_rise_.y(),
                                   m(0, 0) * run_rise_.y() - m(1, 0) * run_rise_.x()) / det;
          // Steeper than the floor fit believes (filter::GroundParams::max_tilt_rad) is not a floor.
          if (const double n = slope_.norm(); n > kMaxSlope) slope_ *= kMaxSlope / n;
        }
      }
      Vec3 step = velocity_ * (dt_s * g);
      step.y() = slope_.dot(Eigen::Vector2d(step.x(), step.z()));
      offset_ += step;
      travelled_m_ += step.norm();
    }
  }
  for (size_t k = 0; k < feet_.size(); ++k) {
    seen_[k] = seen_now(k);
    if (seen_[k]) previous_[k] = points[static_cast<size_t>(feet_[k])] - centre;
  }
  had_centre_ = have_centre;
  const Vec3 added = offset();
  for (Vec3& p : points)
    if (p.allFinite()) p += added;
}

Result<double> add_root_from_feet(keypoints::KeypointClip& clip, const RootFromFeetParams& params, bool always,
                                  double depth_gain, std::optional<HeldCentre> held) {
  KEYRIG_TRY_STATUS(params.validate());
  const size_t n = static_cast<size_t>(clip.point_count());
  const size_t frames = static_cast<size_t>(clip.frame_count());
  if (!held) held = watch_held_centre(clip, params.min_confidence);
  if (always && *held == HeldCentre::None) held = HeldCentre::Across;
  if (*held == HeldCentre::None) return 0.0;  // a source that moves itself: nothing to add
  // Pass 1 (on a copy of each frame) estimates the floor's slope over the whole clip; pass 2 moves
  // the clip with it.
  std::vector<Vec3> copy(n);
  auto run = [&](RootFromFeet& root, bool on_copy) {
    for (size_t f = 0; f < frames; ++f) {
      std::span<Vec3> points = std::span<Vec3>(clip.positions).subspan(f * n, n);
      if (on_copy) {
        std::copy(points.begin(), points.end(), copy.begin());
        points = copy;
      }
      root.push(f > 0 ? clip.times_s[f] - clip.times_s[f - 1] : 0.0, points,
                std::span<const float>(clip.confidence).subspan(f * n, n), *held, depth_gain);
    }
  };
  RootFromFeet estimate(clip.names, params, 0), root(clip.names, params, 0);
  run(estimate, true);
  root.set_floor_slope(estimate.floor_slope());
  run(root, false);
  return root.travelled_m();
}

}  // namespace keyrig::filter
