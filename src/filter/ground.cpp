#include "keyrig/filter/ground.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "keyrig/math/rotation.hpp"

namespace keyrig::filter {

Status GroundParams::validate() const {
  if (!(max_speed_mps > 0.0) || !(inlier_m > 0.0) || !(max_tilt_rad >= 0.0) ||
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
  double spread2 = 0.0;  // middle eigenvalue of the covariance: small = collinear samples
};

PlaneFit fit_plane(const std::vector<math::Vec3>& pts) {
  PlaneFit fit;
  for (const math::Vec3& p : pts) fit.centroid += p;
  fit.centroid /= static_cast<double>(pts.size());
  math::Mat3 cov = math::Mat3::Zero();
  for (const math::Vec3& p : pts) {
    const math::Vec3 d = p - fit.centroid;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(pts.size());
  const Eigen::SelfAdjointEigenSolver<math::Mat3> es(cov);
  fit.normal = es.eigenvectors().col(0);  // smallest eigenvalue first
  if (fit.normal.y() < 0.0) fit.normal = -fit.normal;
  fit.spread2 = es.eigenvalues()(1);
  return fit;
}

}  // namespace

Ground estimate_ground(const keypoints::KeypointClip& clip, const std::vector<int>& foot_points,
                       const GroundParams& params) {
  Ground g;
  std::vector<math::Vec3> samples;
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
    if (speed < params.max_speed_mps) samples.push_back(clip.position(f, lowest));
  }
  g.samples = static_cast<int>(samples.size());
  if (samples.empty()) return g;
  std::vector<double> heights;
  for (const math::Vec3& s : samples) heights.push_back(s.y());
  std::nth_element(heights.begin(), heights.begin() + static_cast<long>(heights.size() / 2), heights.end());
  g.height_m = heights[heights.size() / 2];
  if (samples.size() < 10) return g;
  PlaneFit fit = fit_plane(samples);
  std::vector<math::Vec3> inliers;
  for (const math::Vec3& s : samples)
    if (std::abs((s - fit.centroid).dot(fit.normal)) < params.inlier_m) inliers.push_back(s);
  if (inliers.size() < 10) return g;
  fit = fit_plane(inliers);
  constexpr double kMinSpread2 = 0.05 * 0.05;  // samples must cover a patch, not a line
  if (fit.spread2 < kMinSpread2 || std::acos(std::clamp(fit.normal.y(), -1.0, 1.0)) > params.max_tilt_rad)
    return g;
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
  const math::Transform t = level_transform(ground);
  const math::Mat3 r = t.rotation.toRotationMatrix();
  keypoints::KeypointClip out = clip;
  for (math::Vec3& p : out.positions) p = r * p + t.translation;
  return out;
}

std::vector<int> layout_foot_points(const keypoints::KeypointClip& clip) {
  std::vector<int> out;
  for (const char* name : {"left_ankle", "right_ankle", "left_heel", "right_heel", "left_foot_index",
                           "right_foot_index"})
    if (const int i = clip.find(name); i >= 0) out.push_back(i);
  return out;
}

}  // namespace keyrig::filter
