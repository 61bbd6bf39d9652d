#include "keyrig/pipeline/skeleton_source.hpp"

#include <cassert>

#include "keyrig/keypoints/layouts.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::pipeline {

using keypoints::HumanBone;
using math::Vec3;

keypoints::KeypointClip humanoid_as_h36m(const skeleton::Skeleton& skel, const keypoints::HumanoidMatch& match,
                                         std::span<const skeleton::Pose> poses, double frame_time_s) {
  assert(match.has_core_bones());
  keypoints::KeypointClip clip;
  clip.layout = "h36m17";
  clip.names = keypoints::layout_name_strings(keypoints::Layout::H36M17);
  clip.fps = 1.0 / frame_time_s;
  std::vector<math::Mat4> world(static_cast<size_t>(skel.joint_count()));
  for (size_t f = 0; f < poses.size(); ++f) {
    skeleton::compute_world(skel, poses[f].local, world);
    auto at = [&](HumanBone b, Vec3& out) {
      const int j = match[b];
      if (j < 0) return false;
      out = math::translation_of(world[static_cast<size_t>(j)]);
      return true;
    };
    clip.times_s.push_back(static_cast<double>(f) * frame_time_s);
    for (const auto& name : clip.names) {
      Vec3 p = Vec3::Zero(), q = Vec3::Zero();
      bool ok = false;
      if (name == "pelvis") {
        ok = at(HumanBone::LeftUpperLeg, p) && at(HumanBone::RightUpperLeg, q);
        p = 0.5 * (p + q);
      } else if (name == "spine") {
        ok = at(HumanBone::Spine, p);
        if (!ok && at(HumanBone::Hips, p) && at(HumanBone::Chest, q)) {
          p = 0.5 * (p + q);
          ok = true;
        }
      } else if (name == "thorax") {
        ok = at(HumanBone::Neck, p) || at(HumanBone::Chest, p);
      } else if (name == "neck") {
        ok = at(HumanBone::Head, p);
      } else if (name == "head_top") {
        const int h = match[HumanBone::Head];
        ok = h >= 0;
        if (ok) p = math::transform_point(world[static_cast<size_t>(h)], skel.tail_local(h));
      } else {
        const bool left = name.rfind("left_", 0) == 0;
        const std::string part = name.substr(left ? 5 : 6);
        HumanBone b = HumanBone::Count;
        if (part == "hip") b = left ? HumanBone::LeftUpperLeg : HumanBone::RightUpperLeg;
        if (part == "knee") b = left ? HumanBone::LeftLowerLeg : HumanBone::RightLowerLeg;
        if (part == "ankle") b = left ? HumanBone::LeftFoot : HumanBone::RightFoot;
        if (part == "shoulder") b = left ? HumanBone::LeftUpperArm : HumanBone::RightUpperArm;
        if (part == "elbow") b = left ? HumanBone::LeftLowerArm : HumanBone::RightLowerArm;
        if (part == "wrist") b = left ? HumanBone::LeftHand : HumanBone::RightHand;
        ok = b != HumanBone::Count && at(b, p);
      }
      clip.positions.push_back(ok ? p : Vec3::Zero());
      clip.confidence.push_back(ok ? 1.0f : 0.0f);
    }
  }
  return clip;
}

}  // namespace keyrig::pipeline
