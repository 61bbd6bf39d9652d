#include "keyrig/filter/balance.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace keyrig::filter {

namespace {

// de Leva (1996), male: mass fractions, and each segment's centre as a fraction from its first end.
constexpr double kHeadMass = 0.0694, kTrunkMass = 0.4346, kUpperArmMass = 0.0271, kForearmMass = 0.0162,
                 kHandMass = 0.0061, kThighMass = 0.1416, kShankMass = 0.0433, kFootMass = 0.0137;
// The trunk's centre: 55 % of the way from the hips' midpoint up to the shoulders' (de Leva's
// trunk, its upper end stood in for by the shoulders' midpoint).
constexpr double kTrunkFromHips = 1.0 - 0.4486, kUpperArmAt = 0.5772, kForearmAt = 0.4574, kThighAt = 0.4095,
                 kShankAt = 0.4459, kFootFromHeel = 0.4415;
// Quiet standing keeps the centre of mass about 5 cm in front of the ankles (a twentieth of the
// leg), at about 44 % of the foot's length from the heel.
constexpr double kSupportAheadOfAnkles = 0.05, kSupportAlongFoot = 0.44;

const math::Vec3 kNone = math::Vec3::Constant(std::numeric_limits<double>::quiet_NaN());

}  // namespace

bool BalancePoints::usable() const {
  for (int s = 0; s < 2; ++s)
    if (hip[s] < 0 || knee[s] < 0 || ankle[s] < 0 || shoulder[s] < 0) return false;
  return true;
}

BalancePoints balance_points(const std::vector<std::string>& names) {
  BalancePoints b;
  const char* sides[2] = {"left_", "right_"};
  for (int s = 0; s < 2; ++s) {
    auto find = [&](const char* part) { return keypoints::find_point(names, std::string(sides[s]) + part); };
    b.hip[s] = find("hip");
    b.knee[s] = find("knee");
    b.ankle[s] = find("ankle");
    b.heel[s] = find("heel");
    b.toe[s] = find("foot_index");
    if (b.toe[s] < 0) b.toe[s] = find("big_toe");
    b.shoulder[s] = find("shoulder");
    b.elbow[s] = find("elbow");
    b.wrist[s] = find("wrist");
    b.ear[s] = find("ear");
  }
  b.head_top = keypoints::find_point(names, "head_top");
  b.neck = keypoints::find_point(names, "neck");
  b.nose = keypoints::find_point(names, "nose");
  return b;
}

math::Vec3 balance_direction(const BalancePoints& at, std::span<const math::Vec3> points,
                             std::span<const float> confidence, const BalanceParams& params) {
  if (!at.usable()) return kNone;
  const auto min_conf = static_cast<float>(params.min_confidence);
  auto seen = [&](int i) {
    return i >= 0 && static_cast<size_t>(i) < points.size() && static_cast<size_t>(i) < confidence.size() &&
           confidence[static_cast<size_t>(i)] >= min_conf &&
           points[static_cast<size_t>(i)].allFinite();
  };
  auto p = [&](int i) -> const math::Vec3& { return points[static_cast<size_t>(i)]; };
  for (int s = 0; s < 2; ++s)
    if (!seen(at.hip[s]) || !seen(at.knee[s]) || !seen(at.ankle[s]) || !seen(at.shoulder[s])) return kNone;
  const double cos_knee = std::cos(params.max_knee_bend_rad);
  math::Vec3 legs_up = math::Vec3::Zero();
  double leg_m = 0.0;
  for (int s = 0; s < 2; ++s) {
    const math::Vec3 thigh = p(at.knee[s]) - p(at.hip[s]), shank = p(at.ankle[s]) - p(at.knee[s]);
    if (!(thigh.norm() > 0.0) || !(shank.norm() > 0.0)) return kNone;
    if (thigh.normalized().dot(shank.normalized()) < cos_knee) return kNone;
    legs_up += (p(at.hip[s]) - p(at.ankle[s])).normalized();
    leg_m += 0.5 * (thigh.norm() + shank.norm());
  }
  legs_up.normalize();

  double mass = 0.0;
  math::Vec3 moment = math::Vec3::Zero();
  auto add = [&](double m, const math::Vec3& x) {
    mass += m;
    moment += m * x;
  };
  const math::Vec3 hips = 0.5 * (p(at.hip[0]) + p(at.hip[1]));
  const math::Vec3 shoulders = 0.5 * (p(at.shoulder[0]) + p(at.shoulder[1]));
  add(kTrunkMass, hips + kTrunkFromHips * (shoulders - hips));
  if (seen(at.ear[0]) && seen(at.ear[1])) {
    add(kHeadMass, 0.5 * (p(at.ear[0]) + p(at.ear[1])));
  } else if (seen(at.head_top) && seen(at.neck)) {
    add(kHeadMass, 0.5 * (p(at.head_top) + p(at.neck)));
  } else if (seen(at.nose)) {
    add(kHeadMass, p(at.nose));
  }
  bool feet_seen = true;
  for (int s = 0; s < 2; ++s) {
    add(kThighMass, p(at.hip[s]) + kThighAt * (p(at.knee[s]) - p(at.hip[s])));
    add(kShankMass, p(at.knee[s]) + kShankAt * (p(at.ankle[s]) - p(at.knee[s])));
    const bool foot = seen(at.heel[s]) && seen(at.toe[s]);
    feet_seen = feet_seen && foot;
    add(kFootMass, foot ? p(at.heel[s]) + kFootFromHeel * (p(at.toe[s]) - p(at.heel[s])) : p(at.ankle[s]));
    if (!seen(at.elbow[s])) continue;
    add(kUpperArmMass, p(at.shoulder[s]) + kUpperArmAt * (p(at.elbow[s]) - p(at.shoulder[s])));
    if (!seen(at.wrist[s])) continue;
    add(kForearmMass, p(at.elbow[s]) + kForearmAt * (p(at.wrist[s]) - p(at.elbow[s])));
    add(kHandMass, p(at.wrist[s]));
  }
  const math::Vec3 centre = moment / mass;

  math::Vec3 support = math::Vec3::Zero();
  if (feet_seen) {
    for (int s = 0; s < 2; ++s) support += 0.5 * (p(at.heel[s]) + kSupportAlongFoot * (p(at.toe[s]) - p(at.heel[s])));
  } else {
    const math::Vec3 forward = (p(at.hip[0]) - p(at.hip[1])).cross(legs_up);
    if (!(forward.norm() > 0.0)) return kNone;
    support = 0.5 * (p(at.ankle[0]) + p(at.ankle[1])) + kSupportAheadOfAnkles * leg_m * forward.normalized();
  }
  const math::Vec3 up = centre - support;
  if (!(up.norm() > 0.0)) return kNone;
  const math::Vec3 dir = up.normalized();
  if (dir.y() < std::cos(params.max_tilt_rad)) return kNone;
  const double cos_leg = std::cos(params.max_leg_angle_rad);
  for (int s = 0; s < 2; ++s)
    if ((p(at.hip[s]) - p(at.ankle[s])).normalized().dot(dir) < cos_leg) return kNone;
  return dir;
}

std::vector<math::Vec3> balance_directions(const keypoints::KeypointClip& clip, const BalanceParams& params) {
  const BalancePoints at = balance_points(clip.names);
  const auto n = static_cast<size_t>(clip.point_count());
  std::vector<math::Vec3> out(static_cast<size_t>(clip.frame_count()), kNone);
  if (!at.usable()) return out;
  for (size_t f = 0; f < out.size(); ++f)
    out[f] = balance_direction(at, std::span(clip.positions).subspan(f * n, n),
                               std::span(clip.confidence).subspan(f * n, n), params);
  return out;
}

}  // namespace keyrig::filter
