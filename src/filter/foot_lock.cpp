#include "keyrig/filter/foot_lock.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>

#include "keyrig/keypoints/frame_rate.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/solve/two_bone_ik.hpp"

namespace keyrig::filter {

namespace {

math::Quat rotation_of(const math::Mat4& m) {
  const math::Mat3 r = m.block<3, 3>(0, 0);
  math::Mat3 n;
  for (int c = 0; c < 3; ++c) n.col(c) = r.col(c).normalized();
  return math::Quat(n).normalized();
}

math::Vec3 origin_of(const math::Mat4& m) { return m.block<3, 1>(0, 3); }

// A locked target the straight leg cannot reach (late stance: the rig's leg is shorter than the
// subject's stride makes it) is lifted straight up (+Y) onto the leg's reach, as a heel rises at
// push-off, instead of being approached along the hip–target line, which drags the foot
// horizontally towards the hip: that drag was the foot skating left under the lock. A target
// horizontally beyond reach is left to the IK (straight leg towards it).
math::Vec3 reachable_target(const math::Vec3& hip, double reach, const math::Vec3& target) {
  const math::Vec3 d = target - hip;
  if (d.squaredNorm() <= reach * reach) return target;
  const double horizontal2 = d.x() * d.x() + d.z() * d.z();
  if (horizontal2 >= reach * reach) return target;
  math::Vec3 lifted = target;
  lifted.y() = hip.y() + (d.y() < 0.0 ? -1.0 : 1.0) * std::sqrt(reach * reach - horizontal2);
  return lifted;
}

// The knee's bend (radians, 0 = straight) that puts the foot `distance` from the hip on a leg of
// bone lengths `a` (thigh) and `b` (shin), by the law of cosines; and the distance of a bend.
double bend_for_distance(double a, double b, double distance) {
  if (!(a > 0.0 && b > 0.0)) return 0.0;
  return std::acos(std::clamp((distance * distance - a * a - b * b) / (2.0 * a * b), -1.0, 1.0));
}
double distance_for_bend(double a, double b, double bend) {
  return std::sqrt(std::max(0.0, a * a + b * b + 2.0 * a * b * std::cos(bend)));
}

}  // namespace

std::vector<LegChain> humanoid_legs(const skeleton::Skeleton& skel, const keypoints::HumanoidMatch& match) {
  using keypoints::HumanBone;
  std::vector<LegChain> legs;
  for (const auto& [u, l, f] : {std::array{HumanBone::LeftUpperLeg, HumanBone::LeftLowerLeg, HumanBone::LeftFoot},
                                std::array{HumanBone::RightUpperLeg, HumanBone::RightLowerLeg, HumanBone::RightFoot}}) {
    LegChain c{match[u], match[l], match[f]};
    if (c.upper < 0 || c.lower < 0 || c.foot < 0 || skel.parent(c.lower) != c.upper) return {};
    if (skel.parent(c.foot) != c.lower) {
      auto below = [&](int a, int j) {  // j is a or one of its descendants
        for (int p = j; p >= 0; p = skel.parent(p))
          if (p == a) return true;
        return false;
      };
      if (below(c.upper, c.foot) || below(c.foot, c.upper)) return {};
      c.foot_detached = true;
    }
    legs.push_back(c);
  }
  return legs;
}

double leg_length(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs) {
  if (legs.empty()) return 0.0;
  const auto& w = skel.rest_world();
  auto at = [&](int j) { return math::translation_of(w[static_cast<size_t>(j)]); };
  double sum = 0.0;
  for (const LegChain& l : legs) sum += (at(l.lower) - at(l.upper)).norm() + (at(l.foot) - at(l.lower)).norm();
  return sum / static_cast<double>(legs.size());
}

FootLockParams FootLockParams::for_rig(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs) {
  FootLockParams p;
  const double factor = leg_length(skel, legs) / kReferenceLegLengthM;
  if (factor > 1.0) {
    p.contact = p.contact.scaled(factor);
    p.max_release_speed_mps *= factor;
  }
  return p;
}

Status FootLockParams::validate() const {
  KEYRIG_TRY_STATUS(contact.validate());
  if (release_frames < 0)
    return make_error(ErrorCode::InvalidArgument, "release_frames must be >= 0", "FootLockParams");
  if (!(max_release_speed_mps >= 0.0) || !std::isfinite(max_release_speed_mps))
    return make_error(ErrorCode::InvalidArgument, "max_release_speed_mps must be >= 0", "FootLockParams");
  if (!(max_release_bend_speed_dps >= 0.0) || !std::isfinite(max_release_bend_speed_dps))
    return make_error(ErrorCode::InvalidArgument, "max_release_bend_speed_dps must be >= 0", "FootLockParams");
  return Ok{};
}

FootLocker::FootLocker(const skeleton::Skeleton& skel, std::vector<LegChain> legs, int release_frames,
                       double max_release_step_m, double max_release_bend_step_rad)
    : skel_(&skel),
      legs_(std::move(legs)),
      release_frames_(release_frames),
      max_release_step_m_(max_release_step_m),
      max_release_bend_step_rad_(max_release_bend_step_rad),
      state_(legs_.size()),
      floors_(legs_.size(), std::nan("")),
      world_(static_cast<size_t>(skel.joint_count())),
      solved_feet_(legs_.size(), math::Vec3::Zero()) {}

void FootLocker::set_floor(size_t leg, double floor_height_m) {
  assert(leg < floors_.size());
  floors_[leg] = floor_height_m;
}

double FootLocker::Fade::advance() {
  ++step;
  const double t = static_cast<double>(step) / static_cast<double>(frames + 1);
  if (step > frames) active = false;  // t = 1
  return t * t * (3.0 - 2.0 * t);
}

int FootLocker::fade_frames(double distance_m) const {
  // Smoothstep's steepest slope is 1.5 per unit of t: over n + 1 steps a fade moves at most
  // 1.5·distance/(n + 1) per frame, so a long distance gets a longer fade (no pop).
  if (max_release_step_m_ <= 0.0) return release_frames_;
  return std::max(release_frames_, static_cast<int>(std::ceil(1.5 * distance_m / max_release_step_m_)) - 1);
}

void FootLocker::apply(const std::vector<bool>& contact, skeleton::Pose& pose) {
  skeleton::compute_world(*skel_, pose.local, world_);
  for (size_t k = 0; k < legs_.size(); ++k) {
    const LegChain& leg = legs_[k];
    LegState& s = state_[k];
    const math::Mat4& w_upper = world_[static_cast<size_t>(leg.upper)];
    const math::Mat4& w_lower = world_[static_cast<size_t>(leg.lower)];
    const math::Mat4& w_foot = world_[static_cast<size_t>(leg.foot)];
    const math::Vec3 foot = origin_of(w_foot), hip = origin_of(w_upper), knee = origin_of(w_lower);
    const double thigh_m = (knee - hip).norm(), shin_m = (foot - knee).norm();
    const double solved_bend = bend_for_distance(thigh_m, shin_m, (foot - hip).norm());
    solved_feet_[k] = foot;
    math::Vec3 target = foot;
    if (contact[k]) {
      if (!s.locked) {
        // Held where the solved foot is, also when a release is still in progress: held where
        // that release had put it, the body soon left the foot out of the straight leg's reach
        // (video2bvh's dance on CesiumMan: soles 7 cm higher at the 90th percentile). The knee
        // then takes the solved leg's bend at once.
        s.target = foot;
        s.settle.active = false;
      }
      s.locked = true;
      s.release.active = false;
      s.bend_catching = false;
      // The held height eases onto the floor, one smoothstep fade at a time: a floor that moves
      // during a fade (a stream's running estimate) or arrives after the lock began is taken up
      // by the next fade, so the held foot never moves faster than a fade allows.
      const double floor = floors_[k];
      if (!s.settle.active && std::isfinite(floor) && std::abs(floor - s.target.y()) > 1e-9) {
        s.settle_from = s.target.y();
        s.settle_to = floor;
        s.settle.start(fade_frames(std::abs(floor - s.target.y())));
      }
      if (s.settle.active) s.target.y() = s.settle_from + (s.settle_to - s.settle_from) * s.settle.advance();
      target = s.target;
    } else {
      if (s.locked) {
        s.locked = false;
        s.release_offset = s.applied - foot;  // what the foot last showed, not an out-of-reach target
        s.release.start(fade_frames(s.release_offset.norm()));
        s.release_gap = solved_bend - s.applied_bend;
        if (!std::isfinite(s.release_gap)) s.release_gap = 0.0;
        s.bend_catching = max_release_bend_step_rad_ > 0.0;
      }
      const bool fading = s.release.active;
      if (fading) target = foot + (1.0 - s.release.advance()) * s.release_offset;
      if (s.bend_catching || (fading && max_release_bend_step_rad_ > 0.0)) {
        // The knee follows the solved leg's bend less a gap that closes by at most
        // max_release_bend_step_rad_ a frame: as fast as the subject's knee and the same way, plus
        // the step. The foot's distance from the hip is the one that bend asks for (near straight,
        // a centimetre towards the hip is 15° of knee: a straight leg folded in two frames when
        // its foot's position faded). Closed, it follows the solved bend until the fade ends too.
        s.release_gap -= std::clamp(s.release_gap, -max_release_bend_step_rad_, max_release_bend_step_rad_);
        s.bend_catching = std::abs(s.release_gap) > 1e-9;
        const double bend = std::clamp(solved_bend - s.release_gap, 0.0, std::numbers::pi);
        math::Vec3 away = target - hip;
        if (!(away.norm() > 1e-9)) away = foot - hip;
        if (away.norm() > 1e-9) target = hip + away.normalized() * distance_for_bend(thigh_m, shin_m, bend);
      }
    }
    target = reachable_target(hip, thigh_m + shin_m, target);
    s.applied = target;
    s.applied_bend = bend_for_distance(thigh_m, shin_m, (target - hip).norm());
    // The bend plane of the last frame whose leg was clearly bent, carried in the upper leg's
    // frame: the IK leans on it when the solved leg is nearly straight (late swing, stance), whose
    // own plane is noise (on CesiumMan <- the Bandai walk, streamed, the knee swung 15-18 cm about
    // the hip-ankle line in single frames of the release fade).
    const math::Quat upper_rotation = rotation_of(w_upper);
    const math::Vec3 thigh = knee - hip, shin = foot - knee, normal = thigh.cross(shin);
    const double plane = normal.norm();  // |thigh| |shin| sin(bend)
    // Bent by 20° or more (a deep bend too: sin falls again past 90°).
    if (plane > 0.0 && (plane >= kBendKnownSin * thigh.norm() * shin.norm() || thigh.dot(shin) <= 0.0)) {
      s.bend_normal_in_upper = upper_rotation.conjugate() * (normal / plane);
      s.bend_known = true;
    }
    const double offset = (target - foot).norm();
    if (offset < 1e-7) continue;
    // Before any clearly bent frame: the upper leg frame's X axis as the hinge, used only when the
    // leg is exactly straight. The kept plane's say grows with the IK's offset over its first
    // kHintOffsetM, so that the knee moves continuously where the lock takes hold or a release
    // fade ends (the IK skipped below 1e-7 m leaves the solved leg's own plane).
    const math::Vec3 hint = s.bend_known ? math::Vec3(upper_rotation * s.bend_normal_in_upper)
                                         : math::Vec3(w_upper.block<3, 1>(0, 0).normalized());
    const double hint_below_sin = s.bend_known ? kBendKnownSin * std::min(1.0, offset / kHintOffsetM) : 0.0;
    const solve::TwoBoneIk ik = solve::solve_two_bone_ik(hip, knee, foot, target, hint, hint_below_sin);
    // World rotations after the solve, then back to local: parent_from_joint = parent⁻¹ · world.
    const math::Quat upper_world = ik.upper_delta * upper_rotation;
    const math::Quat lower_world = ik.lower_delta * ik.upper_delta * rotation_of(w_lower);
    const math::Quat foot_world = rotation_of(w_foot);  // the foot keeps its orientation
    const int hip_parent = skel_->parent(leg.upper);
    const math::Quat parent_world = hip_parent >= 0 ? rotation_of(world_[static_cast<size_t>(hip_parent)])
                                                    : rotation_of(skel_->world_from_root_parent(leg.upper));
    auto& local = pose.local;
    local[static_cast<size_t>(leg.upper)].rotation = (parent_world.conjugate() * upper_world).normalized();
    local[static_cast<size_t>(leg.lower)].rotation = (upper_world.conjugate() * lower_world).normalized();
    if (!leg.foot_detached) {
      local[static_cast<size_t>(leg.foot)].rotation = (lower_world.conjugate() * foot_world).normalized();
      continue;
    }
    // A detached foot: its origin rides on the new lower leg (same offset in the lower leg's frame),
    // its world orientation is kept; both expressed in its own parent's frame, which the lock does
    // not move (neither leg bone is above the foot).
    const math::Mat4 upper_new = (hip_parent >= 0 ? world_[static_cast<size_t>(hip_parent)]
                                                  : skel_->world_from_root_parent(leg.upper)) *
                                 local[static_cast<size_t>(leg.upper)].to_matrix();
    const math::Mat4 lower_new = upper_new * local[static_cast<size_t>(leg.lower)].to_matrix();
    const math::Vec3 foot_in_lower = math::transform_point(math::Mat4(w_lower.inverse()), foot);
    const math::Vec3 foot_new = math::transform_point(lower_new, foot_in_lower);
    const int foot_parent = skel_->parent(leg.foot);
    const math::Mat4& world_from_foot_parent =
        foot_parent >= 0 ? world_[static_cast<size_t>(foot_parent)] : skel_->world_from_root_parent(leg.foot);
    local[static_cast<size_t>(leg.foot)].translation =
        math::transform_point(math::Mat4(world_from_foot_parent.inverse()), foot_new);
    local[static_cast<size_t>(leg.foot)].rotation = (rotation_of(world_from_foot_parent).conjugate() * foot_world).normalized();
  }
}

double lowest_floor(std::span<const double> floors) {
  double lowest = std::nan("");
  for (const double f : floors)
    if (std::isfinite(f) && !(f >= lowest)) lowest = f;  // !(f >= NaN) takes the first finite one
  return lowest;
}

Result<FootLockReport> lock_feet(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs,
                                 std::span<const double> times_s, std::vector<skeleton::Pose>& poses,
                                 const FootLockParams& params) {
  KEYRIG_TRY_STATUS(params.validate());
  if (times_s.size() != poses.size())
    return make_error(ErrorCode::InvalidArgument, "foot lock: times and poses differ in count", "lock_feet");
  FootLockReport report;
  if (legs.empty()) return report;
  std::vector<std::vector<math::Vec3>> tracks(legs.size());
  std::vector<math::Mat4> world(static_cast<size_t>(skel.joint_count()));
  for (const skeleton::Pose& p : poses) {
    skeleton::compute_world(skel, p.local, world);
    for (size_t k = 0; k < legs.size(); ++k) tracks[k].push_back(origin_of(world[static_cast<size_t>(legs[k].foot)]));
  }
  std::vector<double> floors(legs.size());
  for (size_t k = 0; k < legs.size(); ++k) {
    floors[k] = floor_height_of(tracks[k]);
    report.contact.push_back(detect_contacts(tracks[k], times_s, params.contact, floors[k]));
  }
  const double fps = keypoints::sample_fps(times_s, 0.0);  // the frames' own rate
  const double dt = fps > 0.0 ? 1.0 / fps : 0.0;
  FootLocker locker(skel, legs, params.release_frames, params.max_release_speed_mps * dt,
                    params.max_release_bend_speed_dps * std::numbers::pi / 180.0 * dt);
  // Both feet stand on one floor: the lower of the feet's own floors (on CMU 02_01 the subject's
  // right ankle stands 1.4 cm above the left at CesiumMan's size; per-foot floors held the robot's
  // right foot 4 cm up).
  const double floor = lowest_floor(floors);
  for (size_t k = 0; k < legs.size(); ++k) locker.set_floor(k, floor);
  std::vector<bool> flags(legs.size());
  for (size_t f = 0; f < poses.size(); ++f) {
    for (size_t k = 0; k < legs.size(); ++k) flags[k] = report.contact[k][f];
    locker.apply(flags, poses[f]);
  }
  return report;
}

}  // namespace keyrig::filter
