#include "keyrig/keypoints/layouts.hpp"

#include <array>

namespace keyrig::keypoints {

namespace {

// MediaPipe Pose landmark order (PoseLandmark enum).
constexpr std::array<std::string_view, 33> kMediaPipe33 = {
    "nose",          "left_eye_inner",  "left_eye",         "left_eye_outer", "right_eye_inner",
    "right_eye",     "right_eye_outer", "left_ear",         "right_ear",      "mouth_left",
    "mouth_right",   "left_shoulder",   "right_shoulder",   "left_elbow",     "right_elbow",
    "left_wrist",    "right_wrist",     "left_pinky",       "right_pinky",    "left_index",
    "right_index",   "left_thumb",      "right_thumb",      "left_hip",       "right_hip",
    "left_knee",     "right_knee",      "left_ankle",       "right_ankle",    "left_heel",
    "right_heel",    "left_foot_index", "right_foot_index"};

// Human3.6M 17-joint order used by VideoPose3D-style lifters.
constexpr std::array<std::string_view, 17> kH36M17 = {
    "pelvis",      "right_hip",     "right_knee",    "right_ankle", "left_hip",   "left_knee",
    "left_ankle",  "spine",         "thorax",        "neck",        "head_top",   "left_shoulder",
    "left_elbow",  "left_wrist",    "right_shoulder", "right_elbow", "right_wrist"};

// COCO keypoint order.
constexpr std::array<std::string_view, 17> kCoco17 = {
    "nose",          "left_eye",       "right_eye",  "left_ear",    "right_ear",  "left_shoulder",
    "right_shoulder", "left_elbow",    "right_elbow", "left_wrist", "right_wrist", "left_hip",
    "right_hip",     "left_knee",      "right_knee", "left_ankle",  "right_ankle"};

// OpenPose BODY_25 order (openpose/src/openpose/pose/poseParameters.cpp, POSE_BODY_25_BODY_PARTS).
constexpr std::array<std::string_view, 25> kBody25 = {
    "nose",          "neck",           "right_shoulder", "right_elbow",   "right_wrist",
    "left_shoulder", "left_elbow",     "left_wrist",     "mid_hip",       "right_hip",
    "right_knee",    "right_ankle",    "left_hip",       "left_knee",     "left_ankle",
    "right_eye",     "left_eye",       "right_ear",      "left_ear",      "left_big_toe",
    "left_small_toe", "left_heel",     "right_big_toe",  "right_small_toe", "right_heel"};

}  // namespace

std::string_view layout_id(Layout layout) {
  switch (layout) {
    case Layout::MediaPipe33: return "mediapipe33";
    case Layout::H36M17: return "h36m17";
    case Layout::Coco17: return "coco17";
    case Layout::Body25: return "body25";
    case Layout::Custom: return "custom";
  }
  return "custom";
}

std::optional<Layout> layout_from_id(std::string_view id) {
  if (id == "mediapipe33") return Layout::MediaPipe33;
  if (id == "h36m17") return Layout::H36M17;
  if (id == "coco17") return Layout::Coco17;
  if (id == "body25") return Layout::Body25;
  if (id == "custom") return Layout::Custom;
  return std::nullopt;
}

std::span<const std::string_view> layout_names(Layout layout) {
  switch (layout) {
    case Layout::MediaPipe33: return kMediaPipe33;
    case Layout::H36M17: return kH36M17;
    case Layout::Coco17: return kCoco17;
    case Layout::Body25: return kBody25;
    case Layout::Custom: return {};
  }
  return {};
}

std::vector<std::string> layout_name_strings(Layout layout) {
  std::vector<std::string> out;
  for (auto n : layout_names(layout)) out.emplace_back(n);
  return out;
}

}  // namespace keyrig::keypoints
