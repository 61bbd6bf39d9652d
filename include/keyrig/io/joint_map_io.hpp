// keyrig/io/joint_map_io.hpp — the keyrig map file (JSON), read and written.
//
//   {"format": "keyrig.map", "version": 1,
//    "root": "Hips",                                   // optional
//    "root_point_on_rig": ["LeftUpperLeg", "RightUpperLeg"],  // optional: where the root's point sits
//    "scale_chains": [{"rig_length": 0.92, "points": ["left_hip", "left_knee", "left_ankle"]}],
//                                                      // optional: how the subject's size is measured
//    "points": {"hip_center": ["left_hip", "right_hip"]},  // named means of keypoints
//    "joints": [
//      {"joint": "Hips", "point": "hip_center", "weight": 1,
//       "refs": [{"rig": ["Hips", "Neck"], "points": ["hip_center", "shoulder_center"], "weight": 1},
//                {"rig": {"axis": "left"}, "points": ["right_ear", "left_ear"]},
//                {"rig": {"bend": ["LeftUpperLeg", "LeftLowerLeg"], "toward": "backward"},
//                 "points": {"bend": ["left_hip", "left_knee", "left_ankle"]}},
//                {"rig": {"bend": ["LeftUpperArm", "LeftLowerArm"], "toward": "forward",
//                         "free_twist_from_deg": 20},  // optional, default 180 (RigVector)
//                 "points": {"bend": ["left_shoulder", "left_elbow", "left_wrist"]}}]},
//      {"joint": "LeftHand", "point": "left_wrist",
//       "refs": [{"rig": ["LeftHand", "LeftHand@tail"], "points": ["left_wrist", ["left_index", "left_pinky"]]}]},
//      {"joint": "Pelvis", "point": ["LASI", "RASI", "LPSI", "RPSI"],
//       "cluster": ["LASI", "RASI", "LPSI", "RPSI"]}],  // ≥ 3 markers on the bone (marker_cluster.hpp)
//    "calibration_frame": 0}                         // optional: where clusters take their rest positions
// A reference's rig side may also be {"direction": [x, y, z]}: a fixed rest direction in the rig's
// world frame (what clusters compile to).
// A point is a name (keypoint or named point) or an array of names (their mean). A rig end is a
// joint name, or "Name@tail" for the end of that joint's bone. Axes: left, right, up, down,
// forward, backward (the rig's rest body frame). Semantics: keypoints/joint_map.hpp.
// Errors name the file and a JSON pointer (`my.map.json: /joints/3/refs/0/rig`). Safe on
// untrusted input.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/io/limits.hpp"
#include "keyrig/keypoints/joint_map.hpp"

namespace keyrig::io {

Result<keypoints::JointMap> read_joint_map(const std::string& path, const Limits& limits = {});
Result<keypoints::JointMap> read_joint_map_from_memory(std::span<const std::byte> bytes, const std::string& name,
                                                       const Limits& limits = {});
// Pretty-printed JSON in the format above; read_joint_map reads it back to an equal map.
std::string joint_map_to_json(const keypoints::JointMap& map);

}  // namespace keyrig::io
