// keyrig/keypoints/layouts.hpp — point names of the built-in keypoint layouts.
// Names are snake_case and shared between layouts where they mean the same anatomical point
// (left_shoulder is the subject's own left shoulder in every layout).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace keyrig::keypoints {

// Body25: OpenPose BODY_25 (COCO-18 order plus mid_hip and six foot points).
enum class Layout { MediaPipe33, H36M17, Coco17, Body25, Custom };

// "mediapipe33", "h36m17", "coco17", "body25", "custom".
std::string_view layout_id(Layout layout);
std::optional<Layout> layout_from_id(std::string_view id);

// The point names of a layout in its source order (empty for Custom).
std::span<const std::string_view> layout_names(Layout layout);

// Convenience: layout_names as std::string.
std::vector<std::string> layout_name_strings(Layout layout);

}  // namespace keyrig::keypoints
