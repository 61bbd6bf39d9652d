// keyrig/keypoints/body_parts.hpp — what a point name says about the body: its side (left/right
// mirror pairs) and its body part. Works on the built-in layouts' snake_case names
// (keypoints/layouts.hpp: left_wrist, right_wrist) and on common rig/mocap spellings
// (LeftArm/RightArm, LHipJoint/RHipJoint, Hand_L/Hand_R, hand.L/hand.R). Unit-free.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace keyrig::keypoints {

// Index pairs (left, right) of points whose names differ only by side. Each point appears in at
// most one pair; the order follows the left point's index. Allocates.
std::vector<std::pair<int, int>> mirror_pairs(const std::vector<std::string>& names);

// Coarse body parts, used to pick filter parameters per part.
enum class BodyPart { Torso, Head, Arm, Hand, Leg, Foot };

// "torso", "head", "arm", "hand", "leg", "foot".
std::string_view body_part_id(BodyPart part);

// The body part a point name belongs to, by keywords (case-insensitive), tried in this order:
// foot/ankle/toe/heel → Foot (first, so left_foot_index is a foot); hand/wrist/finger/thumb/
// index/pinky → Hand; shoulder/clavicle/collar/elbow/arm → Arm;
// hip/thigh/knee/leg (not "hips") → Leg; head/neck/nose/eye/ear/mouth → Head; anything else
// (pelvis, hips, spine, chest, root) → Torso.
BodyPart body_part_of(std::string_view name);

}  // namespace keyrig::keypoints
