#include "keyrig/filter/joint_limits.hpp"

#include <cmath>
#include <numbers>

#include "keyrig/math/rotation.hpp"

namespace keyrig::filter {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Soft upper clamp: identity below limit − soft, then tanh towards the limit.
double soft_upper(double x, double limit, double soft) {
  const double knee = limit - soft;
  if (x <= knee || soft <= 0.0) return std::min(x, limit);
  return knee + soft * std::tanh((x - knee) / soft);
}

double soft_range(double x, double lo, double hi, double soft) {
  const double s = std::min(soft, 0.5 * (hi - lo));
  if (x > 0.5 * (lo + hi)) return soft_upper(x, hi, s);
  return -soft_upper(-x, -lo, s);
}

math::Vec3 any_perpendicular(const math::Vec3& v) {
  const math::Vec3 axis = std::abs(v.x()) < 0.9 ? math::Vec3::UnitX() : math::Vec3::UnitY();
  return v.cross(axis).normalized();
}

math::Quat rotation_of(const math::Mat4& m) {
  math::Mat3 n;
  for (int c = 0; c < 3; ++c) n.col(c) = m.block<3, 1>(0, c).normalized();
  return math::Quat(n).normalized();
}

double twist_about(const math::Quat& twist, const math::Vec3& axis) {
  double a = 2.0 * std::atan2(twist.vec().dot(axis), twist.w());
  if (a > std::numbers::pi) a -= 2.0 * std::numbers::pi;
  if (a < -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

struct Preset {
  keypoints::HumanBone bone;
  int flexion;  // +1 bends towards the body's front, -1 towards its back, 0 a cone about rest
  double half_angle_deg, twist_min_deg, twist_max_deg;
};

// Hinges: the straight limb sits slack inside the cone's edge, the cone's far edge is at
// 2·half − slack of flexion. Elbows keep 4° of (soft) hyper-extension, which many people have, and
// knees 5° (more is genu recurvatum). The slack also lets tracker noise on a straight limb pass
// unclamped: with the straight knee at a hard edge, a noisy straight leg was rectified (every
// backward wobble cut off), and the stream foot lock on the 30 fps Bandai walk engaged a frame
// late on several steps (skating 2.4 → 7.8 mm). Ranges are generous: limits are there to stop
// impossible poses, not to second-guess the tracker.
constexpr double kElbowSlackDeg = 4.0;
constexpr double kKneeSlackDeg = 5.0;
constexpr Preset kPresets[] = {
    {keypoints::HumanBone::Spine, 0, 50, -45, 45},          {keypoints::HumanBone::Chest, 0, 50, -45, 45},
    {keypoints::HumanBone::Neck, 0, 60, -70, 70},           {keypoints::HumanBone::Head, 0, 55, -70, 70},
    {keypoints::HumanBone::LeftShoulder, 0, 35, -30, 30},   {keypoints::HumanBone::RightShoulder, 0, 35, -30, 30},
    {keypoints::HumanBone::LeftUpperArm, 0, 150, -100, 100}, {keypoints::HumanBone::RightUpperArm, 0, 150, -100, 100},
    {keypoints::HumanBone::LeftLowerArm, +1, 77, -100, 100}, {keypoints::HumanBone::RightLowerArm, +1, 77, -100, 100},
    {keypoints::HumanBone::LeftHand, 0, 80, -60, 60},       {keypoints::HumanBone::RightHand, 0, 80, -60, 60},
    {keypoints::HumanBone::LeftUpperLeg, 0, 110, -50, 50},  {keypoints::HumanBone::RightUpperLeg, 0, 110, -50, 50},
    {keypoints::HumanBone::LeftLowerLeg, -1, 75, -30, 30},  {keypoints::HumanBone::RightLowerLeg, -1, 75, -30, 30},
    {keypoints::HumanBone::LeftFoot, 0, 65, -35, 35},       {keypoints::HumanBone::RightFoot, 0, 65, -35, 35},
    {keypoints::HumanBone::LeftToes, 0, 60, -20, 20},       {keypoints::HumanBone::RightToes, 0, 60, -20, 20},
};

}  // namespace

JointLimits humanoid_joint_limits(const skeleton::Skeleton& skel, const keypoints::HumanoidMatch& match,
                                  const math::Mat3& body_axes, HumanoidLimitSet set) {
  JointLimits out;
  const math::Vec3 forward_world = body_axes.col(2);
  for (const Preset& p : kPresets) {
    if (set == HumanoidLimitSet::Hinges && p.flexion == 0) continue;  // knees (−1) and elbows (+1) only
    const int j = match[p.bone];
    if (j < 0) continue;
    const int parent = skel.parent(j);
    const math::Vec3 tail = skel.tail_local(j);
    if (tail.norm() < 1e-9) continue;
    JointLimit l;
    l.joint = j;
    l.bone_axis_local = tail.normalized();
    l.rest_rotation = skel.rest_local(j).rotation.normalized();
    const math::Vec3 rest_dir = l.rest_rotation * l.bone_axis_local;  // parent frame
    l.cone_axis = rest_dir;
    l.cone_half_angle_rad = p.half_angle_deg * kDeg;
    l.twist_min_rad = p.twist_min_deg * kDeg;
    l.twist_max_rad = p.twist_max_deg * kDeg;
    if (p.flexion != 0 && parent >= 0 && skel.tail_local(parent).norm() > 1e-9) {
      // Straight = the parent bone's own direction; flexion towards the body's front or back,
      // both in the parent's frame at rest.
      const math::Vec3 straight = skel.tail_local(parent).normalized();
      const math::Quat parent_world = rotation_of(skel.rest_world()[static_cast<size_t>(parent)]);
      math::Vec3 flex = parent_world.conjugate() * (static_cast<double>(p.flexion) * forward_world);
      flex -= flex.dot(straight) * straight;
      if (flex.norm() > 1e-6) {
        flex.normalize();
        const bool knee = p.flexion < 0;
        const double offset = (p.half_angle_deg - (knee ? kKneeSlackDeg : kElbowSlackDeg)) * kDeg;
        l.cone_axis = (std::cos(offset) * straight + std::sin(offset) * flex).normalized();
      }
    }
    out.limits.push_back(l);
  }
  return out;
}

LimitAngles limit_angles(const JointLimit& limit, const math::Quat& local_rotation) {
  const math::Vec3 r = limit.rest_rotation * limit.bone_axis_local;
  const math::Quat delta = local_rotation * limit.rest_rotation.conjugate();
  const math::Vec3 d = delta * r;
  const math::Quat twist = math::swing_rotation(r, d).conjugate() * delta;
  LimitAngles a;
  a.swing_from_axis_rad = std::acos(std::clamp(d.normalized().dot(limit.cone_axis), -1.0, 1.0));
  a.twist_rad = twist_about(twist, r);
  return a;
}

void apply_joint_limit(const JointLimit& l, double softness_rad, math::Quat& q) {
  const math::Vec3 r = l.rest_rotation * l.bone_axis_local;
  const math::Quat delta = q * l.rest_rotation.conjugate();
  const math::Vec3 d = (delta * r).normalized();
  const math::Quat twist = math::swing_rotation(r, d).conjugate() * delta;
  const double tau = twist_about(twist, r);
  const double tau_new = soft_range(tau, l.twist_min_rad, l.twist_max_rad, softness_rad);
  const double theta = std::acos(std::clamp(d.dot(l.cone_axis), -1.0, 1.0));
  const double theta_new = soft_upper(theta, l.cone_half_angle_rad, softness_rad);
  if (tau_new == tau && theta_new == theta) return;
  math::Vec3 d_new = d;
  if (theta_new != theta) {
    math::Vec3 u = d - d.dot(l.cone_axis) * l.cone_axis;
    u = u.norm() > 1e-9 ? math::Vec3(u.normalized()) : any_perpendicular(l.cone_axis);
    d_new = std::cos(theta_new) * l.cone_axis + std::sin(theta_new) * u;
  }
  const math::Quat twist_new(Eigen::AngleAxisd(tau_new, r));
  q = (math::swing_rotation(r, d_new) * twist_new * l.rest_rotation).normalized();
}

void apply_joint_limits(const JointLimits& limits, skeleton::Pose& pose) {
  for (const JointLimit& l : limits.limits)
    apply_joint_limit(l, limits.softness_rad, pose.local[static_cast<size_t>(l.joint)].rotation);
}

}  // namespace keyrig::filter
