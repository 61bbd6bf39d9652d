#include "keyrig/filter/ground.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "keyrig/math/rotation.hpp"

namespace keyrig::filter {

Status GroundParams::validate() const {
  if (!(max_speed_mps > 0.0) || !(inlier_m > 0.0) || !(prior_m >= 0.0) || !(max_tilt_rad >= 0.0) ||
      !(min_confidence >= 0.0 && min_confidence <= 1.0))
    return make_error(ErrorCode::InvalidArgument,
                      "ground parameters: speeds and distances must be positive, confidence in [0, 1]",
                      "GroundParams");
  return Ok{};
}

namespace {

struct PlaneFit {
  math::Vec3 normal = math::Vec3::UnitY();
  math::Vec3 centroid = math::Vec3::Zero();
};

struct Sample {
  math::Vec3 p;
  int point;  // which foot point: each gets its own height (markers and ankles sit differently)
};

// Height as a function of horizontal position, y = h_point + a·x + b·z, one intercept per foot
// point (a left ankle that sits 1 cm higher than the right one must not read as a sideways
// tilt), slopes by ridge regression shrunk towards level by `prior_m²` per sample, so that a
// direction the feet hardly cover is not tilted by noise.
PlaneFit fit_plane(const std::vector<Sample>& samples, double prior_m) {
  PlaneFit fit;
  std::vector<std::pair<int, math::Vec3>> sums;  // (foot point, sum of its positions)
  std::vector<int> counts;
  auto group = [&](int point) -> size_t {
    for (size_t i = 0; i < sums.size(); ++i)
      if (sums[i].first == point) return i;
    sums.emplace_back(point, math::Vec3::Zero());
    counts.push_back(0);
    return sums.size() - 1;
  };
  for (const Sample& s : samples) {
    const size_t g = group(s.point);
    sums[g].second += s.p;
    ++counts[g];
    fit.centroid += s.p;
  }
  const double n = static_cast<double>(samples.size());
  fit.centroid /= n;
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity() * (prior_m * prior_m * n);
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (const Sample& s : samples) {
    const size_t g = group(s.point);
    const math::Vec3 d = s.p - sums[g].second / static_cast<double>(counts[g]);
    const Eigen::Vector2d h(d.x(), d.z());
    A += h * h.transpose();
    rhs += h * d.y();
  }
  Eigen::Vector2d slope = A.ldlt().solve(rhs);
  if (!slope.allFinite()) slope.setZero();  // no horizontal spread and no prior: level
  fit.normal = math::Vec3(-slope(0), 1.0, -slope(1)).normalized();
  return fit;
}

}  // namespace

Ground estimate_ground(const keypoints::KeypointClip& clip, const std::vector<int>& foot_points,
                       const GroundParams& params) {
  Ground g;
  std::vector<Sample> samples;
  const int n = clip.frame_count();
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - 2), b = std::min(n - 1, f + 2);
    const double dt = clip.times_s[static_cast<size_t>(b)] - clip.times_s[static_cast<size_t>(a)];
    if (!(dt > 0.0)) continue;
    int lowest = -1;
    for (int p : foot_points) {
      if (clip.conf(f, p) < params.min_confidence || !clip.position(f, p).allFinite()) continue;
      if (lowest < 0 || clip.position(f, p).y() < clip.position(f, lowest).y()) lowest = p;
    }
    if (lowest < 0 || clip.conf(a, lowest) < params.min_confidence || clip.conf(b, lowest) < params.min_confidence)
      continue;
    const double speed = (clip.position(b, lowest) - clip.position(a, lowest)).norm() / dt;
    if (speed < params.max_speed_mps) samples.push_back({clip.position(f, lowest), lowest});
  }
  g.samples = static_cast<int>(samples.size());
  if (samples.empty()) return g;
  std::vector<double> heights;
  for (const Sample& s : samples) heights.push_back(s.p.y());
  std::nth_element(heights.begin(), heights.begin() + static_cast<long>(heights.size() / 2), heights.end());
  g.height_m = heights[heights.size() / 2];
  if (samples.size() < 10) return g;
  PlaneFit fit = fit_plane(samples, params.prior_m);
  // Inliers: near the plane through their own foot point's mean height.
  std::vector<math::Vec3> mean(static_cast<size_t>(clip.point_count()), math::Vec3::Zero());
  std::vector<int> count(mean.size(), 0);
  for (const Sample& s : samples) {
    mean[static_cast<size_t>(s.point)] += s.p;
    ++count[static_cast<size_t>(s.point)];
  }
  std::vector<Sample> inliers;
  for (const Sample& s : samples) {
    const math::Vec3 m = mean[static_cast<size_t>(s.point)] / count[static_cast<size_t>(s.point)];
    if (std::abs((s.p - m).dot(fit.normal)) < params.inlier_m) inliers.push_back(s);
  }
  if (inliers.size() < 10) return g;
  fit = fit_plane(inliers, params.prior_m);
  if (std::acos(std::clamp(fit.normal.y(), -1.0, 1.0)) > params.max_tilt_rad) return g;
  g.normal = fit.normal;
  g.height_m = fit.normal.dot(fit.centroid);
  g.samples = static_cast<int>(inliers.size());
  g.tilt_fitted = true;
  return g;
}

math::Transform level_transform(const Ground& ground) {
  math::Transform t;
  t.rotation = math::swing_rotation(ground.normal, math::Vec3::UnitY());
  // A point on the plane, h·n, goes to R·h·n = (0, h, 0); move it to y = 0.
  t.translation = math::Vec3(0.0, -ground.height_m, 0.0);
  return t;
}

keypoints::KeypointClip level_ground(const keypoints::KeypointClip& clip, const Ground& ground) {
  keypoints::KeypointClip out = clip;
  level_ground_in_place(out, ground);
  return out;
}

void level_ground_in_place(keypoints::KeypointClip& clip, const Ground& ground) {
  const math::Transform t = level_transform(ground);
  const math::Mat3 r = t.rotation.toRotationMatrix();
  for (math::Vec3& p : clip.positions) p = r * p + t.translation;
}

std::vector<int> layout_foot_points(const keypoints::KeypointClip& clip) {
  std::vector<int> out;
  for (const char* name : {"left_ankle", "right_ankle", "left_heel", "right_heel", "left_foot_index",
                           "right_foot_index"})
    if (const int i = clip.find(name); i >= 0) out.push_back(i);
  return out;
}

}  // namespace keyrig::filter
