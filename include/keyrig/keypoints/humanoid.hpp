// keyrig/keypoints/humanoid.hpp — the canonical humanoid joint set, a bone-name matcher that
// finds it on a rig, and the built-in map from MediaPipe-33 landmarks onto it.
//
// Canonical names follow VRM's humanoid bones (hips, spine, chest, neck, head, leftUpperArm …).
// The matcher combines names and structure: it finds each side's leg and arm chains from the
// usual naming families (Mixamo `mixamorig:LeftArm`, VRM, Blender `upper_arm.L`, `Foot.L`,
// CMU/Bandai BVH, Khronos `leg_joint_L_1`, `arm_joint_L__4_` …; sides as .L/_L/Left/l_/L…),
// then takes the hips as the common ancestor of the upper legs and the chest as the common
// ancestor of the arms; neck and head are the chain above the chest. Bones it cannot find are
// left out; the maps then skip what needs them.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "keyrig/keypoints/joint_map.hpp"
#include "keyrig/keypoints/layouts.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::keypoints {

enum class HumanBone {
  Hips, Spine, Chest, Neck, Head,
  LeftShoulder, LeftUpperArm, LeftLowerArm, LeftHand,
  RightShoulder, RightUpperArm, RightLowerArm, RightHand,
  LeftUpperLeg, LeftLowerLeg, LeftFoot, LeftToes,
  RightUpperLeg, RightLowerLeg, RightFoot, RightToes,
  Count
};
inline constexpr int kHumanBoneCount = static_cast<int>(HumanBone::Count);

// VRM-style canonical name ("hips", "leftUpperArm", …).
std::string_view human_bone_name(HumanBone bone);

// Result of matching: the rig joint index for each canonical bone, or -1.
struct HumanoidMatch {
  std::array<int, kHumanBoneCount> joint{};
  int operator[](HumanBone b) const { return joint[static_cast<size_t>(b)]; }
  // The spine rises at rest (hips → neck/head within 60° of +Y), unlike a quadruped's.
  bool upright = false;
  // True when hips, both upper legs, both upper arms and a head or neck were found.
  bool has_core_bones() const;
  // has_core_bones() and upright: a rig the built-in maps can drive.
  bool is_humanoid() const { return upright && has_core_bones(); }
  int found_count() const;
};

// Finds the canonical bones on `skel`. Never fails; unmatched bones are -1.
HumanoidMatch match_humanoid(const skeleton::Skeleton& skel);

// Hips → neck (else head), unit length, from joint positions `world` (one per joint of the matched
// skeleton, any frame and unit); empty without those bones or when they coincide. The rest pose's
// is what HumanoidMatch::upright tests.
std::optional<math::Vec3> spine_direction(const HumanoidMatch& match, std::span<const math::Vec3> world);

// The built-in map from a keypoint layout (MediaPipe-33, Human3.6M-17, COCO-17 or OpenPose
// BODY_25) onto the
// humanoid, resolved to `skel`'s joint names through `match`. References whose joints are
// missing are dropped (e.g. a rig without toes aims the foot at its bone tail); bones whose
// points the layout lacks (COCO, BODY_25 and H36M have no hand points; COCO and H36M no toe
// points) follow their parent.
// Point names are the layout's (keypoints/layouts.hpp). Custom: an empty map.
JointMap humanoid_map(const skeleton::Skeleton& skel, const HumanoidMatch& match, Layout layout);

// A humanoid bone that is not a descendant of the bone it anatomically hangs from, e.g. a foot
// that is a Blender IK target (the Quaternius robot's Foot.L, a child of the armature root, while
// the leg chain ends at LowerLeg.L). `follows` is the bone it should move with as if it were its
// child: the lower leg for a foot, the foot (else the lower leg) for toes.
struct DetachedBone {
  int joint = -1;
  int follows = -1;
};

// The matched feet and toes that are neither descendants nor ancestors of their lower leg (toes
// below their foot follow it by the tree already and are not listed). match_humanoid finds such
// a foot when a side's leg chain ends at the lower leg: the longest chain of that side's foot,
// ankle, toe or ball bones below the knee outside the leg.
std::vector<DetachedBone> detached_leg_bones(const skeleton::Skeleton& skel, const HumanoidMatch& match);

// The rig's rest body frame as columns (left, up, forward), orthonormal, world frame: left from
// the right to the left upper leg (or upper arm), up from the hips to the neck/head, forward =
// left × up. Empty when the match lacks those bones.
std::optional<math::Mat3> humanoid_body_axes(const skeleton::Skeleton& skel, const HumanoidMatch& match);

// The identity map: every joint whose name is also a point name follows that point.
JointMap identity_map(const skeleton::Skeleton& skel, const std::vector<std::string>& point_names);

}  // namespace keyrig::keypoints
