// keyrig/demo/humanoid_character.hpp — the built-in skinned humanoid used by `keyrig demo` and by
// tests. Procedural: no input files.
//
// The character (frames and units of math/conventions.hpp: metres, +Y up, right-handed):
//  * 1.70 m tall (feet soles on y = 0, top of the head at y = 1.70), T-pose rest, facing +Z with
//    its own left side at +X. A nose bump on the +Z side of the head and the feet pointing +Z make
//    front and back obvious in a viewer.
//  * 22 joints with VRM-humanoid names (humanoid_joint_names(), in that order, parents first,
//    Hips the root).
//  * Joint frames are deliberately not all identity, to exercise arbitrary rest rotations:
//    Hips, Spine, Chest, UpperChest, Neck and Head use the world axes; every limb joint (shoulders,
//    arms, hands, legs, feet, toes) follows Blender's convention that the bone runs along its
//    local +Y (arms: local +Y along ±X world; legs: local +Y down; feet: local +Y toward the toes),
//    with local +Z at the world +Z (arms, legs) or world +Y (feet, toes) side.
//  * Mesh: one primitive of low-poly elliptic cylinders around each bone segment (about 2000
//    vertices), with normals, UNSIGNED_SHORT JOINTS_0 and FLOAT WEIGHTS_0 (up to 3 influences,
//    smoothly blended between the bones that meet at a joint, summing to 1) and one material.
//    Bind space = world space at rest; inverse bind matrices = inverse rest world transforms.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "keyrig/skeleton/skeleton.hpp"
#include "keyrig/skin/lbs.hpp"

namespace keyrig::demo {

inline constexpr int kHumanoidJointCount = 22;
inline constexpr double kHumanoidHeightM = 1.70;

// The joint names in joint order: Hips, Spine, Chest, UpperChest, Neck, Head, LeftShoulder,
// LeftUpperArm, LeftLowerArm, LeftHand, RightShoulder, RightUpperArm, RightLowerArm, RightHand,
// LeftUpperLeg, LeftLowerLeg, LeftFoot, LeftToes, RightUpperLeg, RightLowerLeg, RightFoot,
// RightToes. Static storage.
std::span<const std::string_view> humanoid_joint_names();

// The character's skeleton description: rest_local (parent_from_joint, metres), tail_local set
// for every joint (leaf tails: top of the head, finger tips, toe tips), joint_from_bind absent
// (build_skeleton derives the inverse rest world transform), source_index = glTF node index
// (equal to the joint index). Always builds with skeleton::build_skeleton. Allocates.
skeleton::SkeletonDesc build_humanoid_desc();

// The character's skinned mesh in bind space (= world space at rest), joint indices in
// build_humanoid_desc() order, triangles counter-clockwise seen from outside. Allocates.
skin::SkinnedMesh build_humanoid_mesh();

// The character as a GLB file (glTF 2.0 binary): one scene with the joint hierarchy (node i =
// joint i) and a skinned mesh node (node 22) at the scene root, one skin, one material, no
// animation. Passes the Khronos glTF-Validator with 0 errors (tested). Deterministic.
// Allocates; never fails.
std::vector<std::byte> build_humanoid_glb();

}  // namespace keyrig::demo
