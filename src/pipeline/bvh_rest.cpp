#include "keyrig/pipeline/bvh_rest.hpp"

#include <algorithm>
#include <cstdio>

#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::pipeline {

namespace {

// Hips → neck (else head) in world coordinates, unit length; empty without those joints.
std::optional<math::Vec3> spine_direction(const keypoints::HumanoidMatch& m, const std::vector<math::Vec3>& world) {
  using keypoints::HumanBone;
  const int top = m[HumanBone::Neck] >= 0 ? m[HumanBone::Neck] : m[HumanBone::Head];
  if (m[HumanBone::Hips] < 0 || top < 0) return std::nullopt;
  const math::Vec3 d = world[static_cast<size_t>(top)] - world[static_cast<size_t>(m[HumanBone::Hips])];
  if (!(d.norm() > 1e-9)) return std::nullopt;
  return math::Vec3(d.normalized());
}

std::vector<math::Vec3> rest_positions(const skeleton::Skeleton& skel) {
  std::vector<math::Vec3> out;
  for (const auto& w : skel.rest_world()) out.push_back(math::translation_of(w));
  return out;
}

skeleton::Pose frame_pose(const io::BvhClip& clip, int frame) {
  const skeleton::Pose base = skeleton::rest_pose(clip.skeleton);
  skeleton::Pose out = base;
  skeleton::sample_animation(clip.skeleton, clip.animation, frame * clip.frame_time_s, base, out);
  return out;
}

skeleton::Pose first_frame(const io::BvhClip& clip) { return frame_pose(clip, 0); }

// How straight a leg is: hip-to-ankle distance over thigh plus shin, 1 when straight.
double straightness(const keypoints::HumanoidMatch& m, const std::vector<math::Vec3>& p, bool left) {
  using keypoints::HumanBone;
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
  int best = -1;
  double best_score = 0.0;
  for (int f = 0; f < std::min(clip.frame_count, kStandingSearch); ++f) {
    const auto p = skeleton::joint_positions(clip.skeleton, frame_pose(clip, f));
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
  auto spine = spine_direction(m, rest_positions(raw.skeleton));
  if (!spine) {
    g.reason = "no humanoid spine found (hips to neck or head): assuming +y up";
    return g;
  }
  std::string when = "at rest";
  if (std::abs(spine->y()) < 0.5 && std::abs(spine->z()) < 0.5) {
    if (auto s0 = spine_direction(m, skeleton::joint_positions(raw.skeleton, first_frame(raw)))) {
      spine = s0;
      when = "in frame 0";
    }
  }
  if (spine->z() > 0.5) {
    g.up = "+z";
    g.reason = "the spine rises along +Z " + when + " (hips to neck " + describe(*spine) + "): reading as +z up";
  } else {
    g.reason = "the spine " + when + " runs along " + describe(*spine) + ": reading as +y up";
  }
  return g;
}

Result<skeleton::Skeleton> bvh_rig_skeleton(const io::BvhClip& clip, std::string* note) {
  const auto m = keypoints::match_humanoid(clip.skeleton);
  if (!m.has_core_bones() || m.upright) return clip.skeleton;
  double score = 0.0;
  const int frame = standing_frame(clip, m, &score);
  if (frame < 0) return clip.skeleton;
  // That frame's rotations on the file's offsets: its translations carry the root's travel
  // (Bandai's hips are metres from the origin), which a rest pose should not.
  skeleton::Pose rest = frame_pose(clip, frame);
  for (int j = 0; j < clip.skeleton.joint_count(); ++j)
    rest.local[static_cast<size_t>(j)].translation = clip.skeleton.rest_local(j).translation;
  auto rig = skeleton::with_rest_pose(clip.skeleton, rest);
  if (!rig)
    return make_error(rig.error().code, "frame " + std::to_string(frame) + " as the rest pose: " + rig.error().message,
                      clip.path);
  if (!keypoints::match_humanoid(*rig).upright) return clip.skeleton;
  if (note) {
    const auto spine = spine_direction(m, rest_positions(clip.skeleton));
    char buf[96];
    std::snprintf(buf, sizeof buf, "frame %d's rotations (the most upright, straight-legged of the first %d: %.3f)",
                  frame, kStandingSearch, score);
    *note = clip.path + ": the rest pose does not stand (hips to neck along " +
            (spine ? describe(*spine) : std::string("nothing")) + "): the rig's rest pose takes " + buf;
  }
  return std::move(*rig);
}

}  // namespace keyrig::pipeline
