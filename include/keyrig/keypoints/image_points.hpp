// keyrig/keypoints/image_points.hpp — 2D image points paired with a keypoint clip: where a
// monocular tracker saw each 3D keypoint in the image (filter/camera.hpp, filter/camera_depth.hpp).
//
// Image frame: pixels, origin at the top-left corner of the image, u (x) to the right, v (y)
// down; the image is width_px × height_px. Readers of normalized coordinates (MediaPipe's image
// landmarks, x and y in [0, 1]) multiply by the image size. Point p of frame f is the image of
// point p of frame f of the paired KeypointClip (same point order; a reader maps other layouts,
// e.g. OpenPose BODY_25 detections onto Human3.6M-17 keypoints). Confidence in [0, 1]; 0 = missing
// (that point's pixel is meaningless).
#pragma once

#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::keypoints {

struct ImagePoints {
  int width_px = 0, height_px = 0;  // image size in pixels, > 0
  int point_count = 0;
  std::vector<math::Vec2> pixels;  // frame-major: [frame * point_count + point]
  std::vector<float> confidence;   // same indexing
  std::string source;              // file name for messages

  int frame_count() const { return point_count > 0 ? static_cast<int>(pixels.size()) / point_count : 0; }
  const math::Vec2& pixel(int frame, int point) const {
    return pixels[static_cast<size_t>(frame) * static_cast<size_t>(point_count) + static_cast<size_t>(point)];
  }
  float conf(int frame, int point) const {
    return confidence[static_cast<size_t>(frame) * static_cast<size_t>(point_count) + static_cast<size_t>(point)];
  }
};

// InvalidArgument (naming image.source) unless `image` has a positive size, one pixel and one
// confidence per point and frame, and as many points and frames as `clip`.
Status check_image_points(const ImagePoints& image, const KeypointClip& clip);

}  // namespace keyrig::keypoints
