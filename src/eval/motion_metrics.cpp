#include "keyrig/eval/motion_metrics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace keyrig::eval {

namespace {

using keypoints::KeypointClip;
using math::Vec3;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<int> selected(const KeypointClip& clip, std::span<const int> points) {
  if (!points.empty()) return {points.begin(), points.end()};
  std::vector<int> all(static_cast<size_t>(clip.point_count()));
  std::iota(all.begin(), all.end(), 0);
  return all;
}

Measure finish(double sum, long count) { return {count > 0 ? sum / double(count) : kNaN, count}; }

Status same_shape(const KeypointClip& a, const KeypointClip& b) {
  if (a.point_count() != b.point_count() || a.frame_count() != b.frame_count())
    return make_error(ErrorCode::InvalidArgument,
                      "clips differ in shape: " + std::to_string(a.frame_count()) + " frames × " +
                          std::to_string(a.point_count()) + " points against " + std::to_string(b.frame_count()) +
                          " × " + std::to_string(b.point_count()),
                      a.source + " / " + b.source);
  return Ok{};
}

bool ok(const KeypointClip& c, int f, int p, double min_confidence) { return c.conf(f, p) >= min_confidence; }

Vec3 velocity(const KeypointClip& c, int f, int p) {
  const double dt = c.times_s[static_cast<size_t>(f + 1)] - c.times_s[static_cast<size_t>(f)];
  return (c.position(f + 1, p) - c.position(f, p)) / dt;
}

}  // namespace

Measure jitter(const KeypointClip& clip, std::span<const int> points, double min_confidence) {
  double sum = 0.0;
  long count = 0;
  for (int p : selected(clip, points))
    for (int f = 1; f + 1 < clip.frame_count(); ++f) {
      if (!ok(clip, f - 1, p, min_confidence) || !ok(clip, f, p, min_confidence) || !ok(clip, f + 1, p, min_confidence))
        continue;
      const double dt0 = clip.times_s[static_cast<size_t>(f)] - clip.times_s[static_cast<size_t>(f - 1)];
      const double dt1 = clip.times_s[static_cast<size_t>(f + 1)] - clip.times_s[static_cast<size_t>(f)];
      const Vec3 v0 = (clip.position(f, p) - clip.position(f - 1, p)) / dt0;
      const Vec3 v1 = (clip.position(f + 1, p) - clip.position(f, p)) / dt1;
      sum += ((v1 - v0) / (0.5 * (dt0 + dt1))).norm();
      ++count;
    }
  return finish(sum, count);
}

Result<Measure> mpjpe(const KeypointClip& estimate, const KeypointClip& reference, std::span<const int> points,
                      double min_confidence) {
  KEYRIG_TRY_STATUS(same_shape(estimate, reference));
  double sum = 0.0;
  long count = 0;
  for (int f = 0; f < estimate.frame_count(); ++f)
    for (int p : selected(estimate, points)) {
      if (!ok(estimate, f, p, min_confidence) || !ok(reference, f, p, min_confidence)) continue;
      sum += (estimate.position(f, p) - reference.position(f, p)).norm();
      ++count;
    }
  return finish(sum, count);
}

Result<Measure> procrustes_mpjpe(const KeypointClip& estimate, const KeypointClip& reference,
                                 std::span<const int> points, double min_confidence) {
  KEYRIG_TRY_STATUS(same_shape(estimate, reference));
  const std::vector<int> sel = selected(estimate, points);
  double sum = 0.0;
  long count = 0;
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(sel.size())), dst(3, static_cast<Eigen::Index>(sel.size()));
  for (int f = 0; f < estimate.frame_count(); ++f) {
    Eigen::Index n = 0;
    for (int p : sel) {
      if (!ok(estimate, f, p, min_confidence) || !ok(reference, f, p, min_confidence)) continue;
      src.col(n) = estimate.position(f, p);
      dst.col(n) = reference.position(f, p);
      ++n;
    }
    if (n < 3) continue;
    const Eigen::Matrix4d dst_from_src = Eigen::umeyama(src.leftCols(n), dst.leftCols(n), true);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Vec3 aligned = dst_from_src.block<3, 3>(0, 0) * src.col(i) + dst_from_src.block<3, 1>(0, 3);
      sum += (aligned - dst.col(i)).norm();
      ++count;
    }
  }
  return finish(sum, count);
}

Result<Measure> lag_frames(const KeypointClip& estimate, const KeypointClip& reference, int max_lag,
                           std::span<const int> points, double min_confidence) {
  KEYRIG_TRY_STATUS(same_shape(estimate, reference));
  if (max_lag < 1 || 2 * max_lag + 2 > estimate.frame_count())
    return make_error(ErrorCode::InvalidArgument,
                      "max_lag must be at least 1 and leave velocity samples (" +
                          std::to_string(estimate.frame_count()) + " frames)",
                      "lag_frames");
  const std::vector<int> sel = selected(estimate, points);
  const int n = estimate.frame_count() - 1;  // velocity samples
  std::vector<double> score(static_cast<size_t>(2 * max_lag + 1), -std::numeric_limits<double>::infinity());
  long used = 0;
  for (int s = -max_lag; s <= max_lag; ++s) {
    double sum = 0.0, est_energy = 0.0, ref_energy = 0.0;
    long count = 0;
    for (int f = max_lag; f + max_lag < n; ++f)  // the same reference samples for every shift
      for (int p : sel) {
        const int g = f + s;
        if (!ok(reference, f, p, min_confidence) || !ok(reference, f + 1, p, min_confidence) ||
            !ok(estimate, g, p, min_confidence) || !ok(estimate, g + 1, p, min_confidence))
          continue;
        const Vec3 ve = velocity(estimate, g, p), vr = velocity(reference, f, p);
        sum += ve.dot(vr);
        est_energy += ve.squaredNorm();
        ref_energy += vr.squaredNorm();
        ++count;
      }
    if (count > 0 && est_energy > 0.0 && ref_energy > 0.0)
      score[static_cast<size_t>(s + max_lag)] = sum / std::sqrt(est_energy * ref_energy);
    used = std::max(used, count);
  }
  const auto best = std::max_element(score.begin(), score.end());
  if (!std::isfinite(*best)) return Measure{kNaN, 0};
  const int i = static_cast<int>(best - score.begin());
  double shift = i - max_lag;
  if (i > 0 && i + 1 < static_cast<int>(score.size()) && std::isfinite(score[static_cast<size_t>(i - 1)]) &&
      std::isfinite(score[static_cast<size_t>(i + 1)])) {
    const double a = score[static_cast<size_t>(i - 1)], b = *best, c = score[static_cast<size_t>(i + 1)];
    const double denom = a - 2.0 * b + c;
    if (denom < 0.0) shift += 0.5 * (a - c) / denom;
  }
  return Measure{shift, used};
}

Measure bone_length_drift(const KeypointClip& clip, std::span<const std::pair<int, int>> bones,
                          double min_confidence) {
  double sum = 0.0;
  long count = 0;
  for (const auto& [a, b] : bones) {
    double s = 0.0, s2 = 0.0;
    long n = 0;
    for (int f = 0; f < clip.frame_count(); ++f) {
      if (!ok(clip, f, a, min_confidence) || !ok(clip, f, b, min_confidence)) continue;
      const double len = (clip.position(f, a) - clip.position(f, b)).norm();
      s += len;
      s2 += len * len;
      ++n;
    }
    if (n < 2 || s <= 0.0) continue;
    const double mean = s / double(n);
    const double var = std::max(0.0, s2 / double(n) - mean * mean);
    sum += std::sqrt(var) / mean;
    ++count;
  }
  return finish(sum, count);
}

std::vector<bool> contact_frames(const KeypointClip& clip, int point, double max_height_m, double max_speed_mps,
                                 double min_confidence) {
  const int n = clip.frame_count();
  std::vector<bool> contact(static_cast<size_t>(n), false);
  std::vector<double> heights;
  for (int f = 0; f < n; ++f)
    if (ok(clip, f, point, min_confidence)) heights.push_back(clip.position(f, point).y());
  if (heights.empty()) return contact;
  const size_t k = heights.size() / 20;  // 5th percentile
  std::nth_element(heights.begin(), heights.begin() + static_cast<std::ptrdiff_t>(k), heights.end());
  const double floor_y = heights[k];
  for (int f = 0; f < n; ++f) {
    if (!ok(clip, f, point, min_confidence)) continue;
    const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
    if (a == b || !ok(clip, a, point, min_confidence) || !ok(clip, b, point, min_confidence)) continue;
    Vec3 d = clip.position(b, point) - clip.position(a, point);
    d.y() = 0.0;
    const double speed = d.norm() / (clip.times_s[static_cast<size_t>(b)] - clip.times_s[static_cast<size_t>(a)]);
    contact[static_cast<size_t>(f)] = clip.position(f, point).y() - floor_y < max_height_m && speed < max_speed_mps;
  }
  return contact;
}

Result<Skating> foot_skating(const KeypointClip& clip, int point, const std::vector<bool>& contact,
                             double min_confidence) {
  if (contact.size() != static_cast<size_t>(clip.frame_count()))
    return make_error(ErrorCode::InvalidArgument,
                      "contact flags: " + std::to_string(contact.size()) + " for " +
                          std::to_string(clip.frame_count()) + " frames",
                      clip.source);
  if (point < 0 || point >= clip.point_count())
    return make_error(ErrorCode::InvalidArgument, "no point " + std::to_string(point), clip.source);
  Skating out;
  double sum = 0.0;
  long segments = 0;
  const int n = clip.frame_count();
  for (int f = 0; f < n;) {
    if (!contact[static_cast<size_t>(f)] || !ok(clip, f, point, min_confidence)) {
      ++f;
      continue;
    }
    const Vec3 start = clip.position(f, point);
    double drift = 0.0;
    int g = f;
    for (; g < n && contact[static_cast<size_t>(g)]; ++g) {
      if (!ok(clip, g, point, min_confidence)) continue;
      Vec3 d = clip.position(g, point) - start;
      d.y() = 0.0;
      drift = std::max(drift, d.norm());
    }
    sum += drift;
    ++segments;
    out.max_drift = std::max(out.max_drift, drift);
    f = g;
  }
  out.mean_drift = finish(sum, segments);
  return out;
}

}  // namespace keyrig::eval
