#include "keyrig/pipeline/bvh_rest.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/math/rotation.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::pipeline {

namespace {

using keypoints::HumanBone;

using keypoints::spine_direction;

// Upper legs → their deepest found bone (foot, else lower leg), both sides summed, unit length;
// empty without legs.
std::optional<math::Vec3> leg_direction(const keypoints::HumanoidMatch& m, const std::vector<math::Vec3>& world) {
  math::Vec3 sum = math::Vec3::Zero();
  for (bool left : {true, false}) {
    const int u = m[left ? HumanBone::LeftUpperLeg : HumanBone::RightUpperLeg];
    const int f = m[left ? HumanBone::LeftFoot : HumanBone::RightFoot];
    const int l = m[left ? HumanBone::LeftLowerLeg : HumanBone::RightLowerLeg];
    const int end = f >= 0 ? f : l;
    if (u >= 0 && end >= 0) sum += world[static_cast<size_t>(end)] - world[static_cast<size_t>(u)];
  }
  if (!(sum.norm() > 1e-9)) return std::nullopt;
  return math::Vec3(sum.normalized());
}

// Which file axis is up for a pose: +Y or +Z when the spine rises along it (> 0.5) and the legs,
// when found, hang against it (< −0.5; a quadruped's spine runs level); the larger rise wins.
std::optional<std::string> up_of(const keypoints::HumanoidMatch& m, const std::vector<math::Vec3>& world,
                                 math::Vec3* spine_out) {
  const auto spine = spine_direction(m, world);
  if (!spine) return std::nullopt;
  *spine_out = *spine;
  const auto legs = leg_direction(m, world);
  auto stands_along = [&](int axis) { return (*spine)[axis] > 0.5 && (!legs || (*legs)[axis] < -0.5); };
  const bool y = stands_along(1), z = stands_along(2);
  if (y && (!z || spine->y() >= spine->z())) return std::string("+y");
  if (z) return std::string("+z");
  return std::nullopt;
}

skeleton::Pose frame_pose(const io::BvhClip& clip, const skeleton::Pose& base, int frame) {
  skeleton::Pose out = base;
  skeleton::sample_animation(clip.skeleton, clip.animation, frame * clip.frame_time_s, base, out);
  return out;
}

// How straight a leg is: hip-to-ankle distance over thigh plus shin, 1 when straight.
double straightness(const keypoints::HumanoidMatch& m, const std::vector<math::Vec3>& p, bool left) {
  const int u = m[left ? HumanBone::LeftUpperLeg : HumanBone::RightUpperLeg];
  const int l = m[left ? HumanBone::LeftLowerLeg : HumanBone::RightLowerLeg];
  const int f = m[left ? HumanBone::LeftFoot : HumanBone::RightFoot];
  if (u < 0 || l < 0 || f < 0) return 1.0;
  auto at = [&](int j) { return p[static_cast<size_t>(j)]; };
  const double chain = (at(l) - at(u)).norm() + (at(f) - at(l)).norm();
  return chain > 1e-9 ? (at(f) - at(u)).norm() / chain : 1.0;
}

// The frame (of the first kStandingSearch) that stands best: upright spine, straight legs.
constexpr int kStandingSearch = 2000;
int standing_frame(const io::BvhClip& clip, const keypoints::HumanoidMatch& m, double* score_out) {
  const skeleton::Pose base = skeleton::rest_pose(clip.skeleton);
  int best = -1;
  double best_score = 0.0;
  for (int f = 0; f < std::min(clip.frame_count, kStandingSearch); ++f) {
    const auto p = skeleton::joint_positions(clip.skeleton, frame_pose(clip, base, f));
    const auto spine = spine_direction(m, p);
    if (!spine || spine->y() < 0.5) continue;
    const double score = spine->y() * std::min(straightness(m, p, true), straightness(m, p, false));
    if (score > best_score + 1e-9) best = f, best_score = score;
  }
  *score_out = best_score;
  return best;
}

std::string describe(const math::Vec3& d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2f %.2f %.2f)", d.x(), d.y(), d.z());
  return buf;
}

}  // namespace

BvhUpGuess guess_bvh_up(const io::BvhClip& raw) {
  BvhUpGuess g;
  const auto m = keypoints::match_humanoid(raw.skeleton);
  math::Vec3 spine = math::Vec3::Zero();
  if (auto up = up_of(m, skeleton::joint_positions(raw.skeleton, skeleton::rest_pose(raw.skeleton)), &spine)) {
    g.up = *up;
    g.from_rest = true;
    g.reason = "the spine rises along " + std::string(*up == "+z" ? "+Z" : "+Y") + " at rest (hips to neck " +
               describe(spine) + "): reading as " + *up + " up";
    return g;
  }
  const math::Vec3 rest_spine = spine;
  if (auto up = up_of(m, skeleton::joint_positions(raw.skeleton, frame_pose(raw, skeleton::rest_pose(raw.skeleton), 0)),
                      &spine)) {
    g.up = *up;
    g.reason = "the rest pose does not stand (hips to neck " + describe(rest_spine) + "); in frame 0 the spine rises along " +
               std::string(*up == "+z" ? "+Z" : "+Y") + " " + describe(spine) + ": reading as " + *up + " up";
    return g;
  }
  g.reason = "no humanoid spine rising along +Y or +Z (hips to neck or head, at rest or in frame 0): assuming +y up";
  return g;
}

Result<skeleton::Skeleton> bvh_rig_skeleton(const io::BvhClip& clip, std::string* note) {
  const auto m = keypoints::match_humanoid(clip.skeleton);
  if (!m.has_core_bones() || m.upright) return clip.skeleton;
  const auto rest_spine = spine_direction(m, skeleton::joint_positions(clip.skeleton, skeleton::rest_pose(clip.skeleton)));
  const std::string lies = "the rest pose does not stand (hips to neck along " +
                           (rest_spine ? describe(*rest_spine) : std::string("nothing")) + ")";
  double score = 0.0;
  const int frame = standing_frame(clip, m, &score);
  if (frame < 0) {
    if (note) *note = clip.path + ": " + lies + " and no frame of the first " + std::to_string(kStandingSearch) +
                      " stands either (is --model-up right?)";
    return clip.skeleton;
  }
  // That frame's rotations on the file's offsets: its translations carry the root's travel
  // (Bandai's hips are metres from the origin), which a rest pose should not.
  skeleton::Pose rest = frame_pose(clip, skeleton::rest_pose(clip.skeleton), frame);
  for (int j = 0; j < clip.skeleton.joint_count(); ++j)
    rest.local[static_cast<size_t>(j)].translation = clip.skeleton.rest_local(j).translation;
  // Facing +Z (keyrig's and glTF's convention), not wherever the subject faced in that frame: the
  // roots turn about world +Y, each in its own parent frame (world_from_root_parent).
  auto rig = skeleton::with_rest_pose(clip.skeleton, rest);
  if (rig) {
    const auto turned = keypoints::match_humanoid(*rig);
    if (const auto axes = keypoints::humanoid_body_axes(*rig, turned)) {
      const math::Vec3 forward(axes->col(2).x(), 0.0, axes->col(2).z());
      if (forward.norm() > 1e-6) {
        // About +Y always (a half-turn's axis would be arbitrary for FromTwoVectors).
        const math::Quat yaw(Eigen::AngleAxisd(-std::atan2(forward.x(), forward.z()), math::Vec3::UnitY()));
        for (int j = 0; j < rig->joint_count(); ++j) {
          if (rig->parent(j) >= 0) continue;
          const math::Quat above = math::rotation_of(rig->world_from_root_parent(j));
          const math::Quat local_yaw = above.conjugate() * yaw * above;
          math::Transform& t = rest.local[static_cast<size_t>(j)];
          t.rotation = (local_yaw * t.rotation).normalized();
          t.translation = local_yaw * t.translation;
        }
        rig = skeleton::with_rest_pose(clip.skeleton, rest);
      }
    }
  }
  if (!rig)
    return make_error(rig.error().code, "frame " + std::to_string(frame) + " as the rest pose: " + rig.error().message,
                      clip.path);
  if (!keypoints::match_humanoid(*rig).upright) {
    if (note) *note = clip.path + ": " + lies + "; frame " + std::to_string(frame) + " did not stand as a rest pose either";
    return clip.skeleton;
  }
  if (note) {
    char buf[128];
    std::snprintf(buf, sizeof buf,
                  "frame %d's rotations (the most upright, straight-legged of the first %d: %.3f), facing +Z",
                  frame, kStandingSearch, score);
    *note = clip.path + ": " + lies + ": the rig's rest pose takes " + buf;
  }
  return std::move(*rig);
}

}  // namespace keyrig::pipeline
