#include "keyrig/filter/ground.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>

#include "keyrig/math/rotation.hpp"

namespace keyrig::filter {

Status GroundParams::validate() const {
  if (!(max_speed_mps > 0.0) || !(inlier_m > 0.0) || !(prior_m >= 0.0) || !(coverage_m >= 0.0) || !(max_tilt_rad >= 0.0) ||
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

// A plane y = h + a·x + b·z and its unit normal (up): slope (a, b) ↔ normal ∝ (−a, 1, −b).
math::Vec3 up_of_slope(const Eigen::Vector2d& slope) { return math::Vec3(-slope(0), 1.0, -slope(1)).normalized(); }
Eigen::Vector2d slope_of_up(const math::Vec3& up) { return Eigen::Vector2d(-up.x() / up.y(), -up.z() / up.y()); }

struct Sample {
  math::Vec3 p;
  int point;  // which foot point: each gets its own height (markers and ankles sit differently)
};

// Height as a function of horizontal position, y = h_point + a·x + b·z, one intercept per foot
// point (a left ankle that sits 1 cm higher than the right one must not read as a sideways
// tilt), slopes by ridge regression shrunk towards `prior_slope` (level, or the balance's) by
// `prior_m²` per sample, so that a direction the feet hardly cover is not tilted by noise; a
// direction they cover less than `coverage_m` (standard deviation about each point's mean) takes
// the prior's slope: that spread is jitter, not travel, and its noise need not be independent of
// the heights' (a depth repair ties them).
PlaneFit fit_plane(const std::vector<Sample>& samples, double prior_m, double coverage_m,
                   const Eigen::Vector2d& prior_slope) {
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
  Eigen::Matrix2d spread = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (const Sample& s : samples) {
    const size_t g = group(s.point);
    const math::Vec3 d = s.p - sums[g].second / static_cast<double>(counts[g]);
    const Eigen::Vector2d h(d.x(), d.z());
    spread += h * h.transpose();
    rhs += h * d.y();
  }
  const Eigen::Matrix2d prior = Eigen::Matrix2d::Identity() * (prior_m * prior_m * n);
  Eigen::Vector2d slope = (spread + prior).ldlt().solve(rhs + prior * prior_slope);
  if (!slope.allFinite()) slope = prior_slope;  // no horizontal spread and no prior
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> directions(spread / n);
  for (int k = 0; k < 2; ++k) {
    if (directions.eigenvalues()(k) >= coverage_m * coverage_m) continue;
    const Eigen::Vector2d v = directions.eigenvectors().col(k);
    slope += v * v.dot(prior_slope - slope);
  }
  fit.normal = up_of_slope(slope);
  return fit;
}

// Balance frames needed before their tilt is believed, and the spread of camera tilts (slope
// per metre) their median is weighed against.
constexpr int kMinBalanceFrames = 10;
constexpr double kTiltSpread = 0.1;
// A balance tilt below this (slope per metre, about 1°) is not believed: a standing person's own
// balance varies by about that much (the built-in motion reads 0.5°, waving an arm).
constexpr double kBalanceDeadZone = 0.0175;

double median(std::vector<double>& v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

Ground estimate_ground(const keypoints::KeypointClip& clip, const std::vector<int>& foot_points,
                       const GroundParams& params, std::span<const math::Vec3> balance,
                       const math::Vec3& fallback_up) {
  Ground g;
  std::vector<Sample> samples;
  std::vector<double> balance_a, balance_b;  // the balance's slopes (fit_plane's a, b) on still frames
  const int n = clip.frame_count();
  assert(balance.empty() || balance.size() == static_cast<size_t>(n));
  const bool use_balance = balance.size() == static_cast<size_t>(n);
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - 2), b = std::min(n - 1, f + 2);
    const double dt = clip.times_s[static_cast<size_t>(b)] - clip.times_s[static_cast<size_t>(a)];
    if (!(dt > 0.0)) continue;
    auto still = [&](int p) {
      return clip.conf(a, p) >= params.min_confidence && clip.conf(b, p) >= params.min_confidence &&
             (clip.position(b, p) - clip.position(a, p)).norm() / dt < params.max_speed_mps;
    };
    if (use_balance && balance[static_cast<size_t>(f)].allFinite() && balance[static_cast<size_t>(f)].y() > 0.1 &&
        std::all_of(foot_points.begin(), foot_points.end(), [&](int p) {
          return clip.conf(f, p) < params.min_confidence || still(p);
        })) {
      const Eigen::Vector2d slope = slope_of_up(balance[static_cast<size_t>(f)]);
      balance_a.push_back(slope(0));
      balance_b.push_back(slope(1));
    }
    int lowest = -1;
    for (int p : foot_points) {
      if (clip.conf(f, p) < params.min_confidence || !clip.position(f, p).allFinite()) continue;
      if (lowest < 0 || clip.position(f, p).y() < clip.position(f, lowest).y()) lowest = p;
    }
    if (lowest >= 0 && still(lowest)) samples.push_back({clip.position(f, lowest), lowest});
  }
  Eigen::Vector2d prior_slope = fallback_up.y() > 0.1 ? slope_of_up(fallback_up) : Eigen::Vector2d::Zero();
  if (static_cast<int>(balance_a.size()) >= kMinBalanceFrames) {
    // The medians, shrunk towards level by their uncertainty (standard error of a median from the
    // frames' spread, 1.25 × 1.4826 × MAD / √N) against kTiltSpread: a few frames that disagree
    // say little; hundreds of standing frames say it all.
    auto shrunk = [](std::vector<double>& v) {
      const double m = median(v);
      std::vector<double> deviation;
      for (const double x : v) deviation.push_back(std::abs(x - m));
      const double se = 1.25 * 1.4826 * median(deviation) / std::sqrt(static_cast<double>(v.size()));
      return m * kTiltSpread * kTiltSpread / (kTiltSpread * kTiltSpread + se * se);
    };
    prior_slope = Eigen::Vector2d(shrunk(balance_a), shrunk(balance_b));
    if (prior_slope.norm() < kBalanceDeadZone) prior_slope.setZero();
    g.balance_frames = static_cast<int>(balance_a.size());
  }
  g.balance_up = up_of_slope(prior_slope);
  g.samples = static_cast<int>(samples.size());
  if (samples.empty()) return g;
  std::vector<double> heights;
  for (const Sample& s : samples) heights.push_back(s.p.y());
  g.height_m = median(heights);
  if (samples.size() < 10) return g;
  PlaneFit fit = fit_plane(samples, params.prior_m, params.coverage_m, prior_slope);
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
  fit = fit_plane(inliers, params.prior_m, params.coverage_m, prior_slope);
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
