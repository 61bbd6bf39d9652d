// keyrig/io/image_points_io.hpp — 2D image points (keypoints/image_points.hpp) from a NumPy .npy
// file, paired with the 3D keypoint clip a lifter made from them (e.g. video2bvh's 2d_pose.npy
// with its 3d_pose.npy), or from MediaPipe's image landmarks (below).
//
// .npy: accepts a C-order '<f4'/'<f8' array of shape (frames, points, 2) — pixel x (right), y (down),
// origin at the image's top-left corner — or (frames, points, 3) with a confidence in [0, 1]
// third (OpenPose's own output). (0, 0) marks a missing point (OpenPose's convention) and gets
// confidence 0. The points are matched to the clip's: the same count as the clip is taken in the
// clip's order; 25 points are OpenPose BODY_25, matched by name to the clip's layout, and for
// Human3.6M-17 keypoints pelvis ← mid_hip, thorax ← neck (BODY_25's neck is the shoulders' middle),
// neck (H36M's neck/nose) ← nose; H36M's spine and head_top have no BODY_25 counterpart and are
// missing. The frame count must be the clip's. Errors name the file (Parse, Format, Limit as
// read_npy_keypoints; InvalidArgument for an image size that is not positive or a point count
// that matches neither rule).
#pragma once

#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/io/limits.hpp"
#include "keyrig/keypoints/image_points.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::io {

struct ImagePointOptions {
  int width_px = 0, height_px = 0;  // the image size (the file does not hold it); > 0
  Limits limits{};
};

Result<keypoints::ImagePoints> read_npy_image_points(const std::string& path, const keypoints::KeypointClip& clip,
                                                     const ImagePointOptions& options);
Result<keypoints::ImagePoints> read_npy_image_points_from_memory(std::span<const std::byte> bytes,
                                                                 const std::string& name,
                                                                 const keypoints::KeypointClip& clip,
                                                                 const ImagePointOptions& options);

// MediaPipe Pose JSON (io/keypoints_io.hpp, mediapipe_image_landmarks): each frame's normalized
// image landmarks times the image size → pixels; confidence visibility × presence, a frame with no
// pose → confidence 0. The file is often the clip's own (world and image landmarks side by side);
// its frame count must be the clip's, and the clip must be MediaPipe-33. Errors name the file
// (those of read_keypoints; InvalidArgument for an image size that is not positive or a clip of
// another layout or length).
Result<keypoints::ImagePoints> read_mediapipe_image_points(const std::string& path,
                                                           const keypoints::KeypointClip& clip,
                                                           const ImagePointOptions& options);

// Parses "WxH" (also "W×H", "WXH") into positive pixel counts; InvalidArgument otherwise, where "--image-size".
Result<std::pair<int, int>> parse_image_size(const std::string& text);

}  // namespace keyrig::io
