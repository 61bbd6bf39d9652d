// MediaPipe image landmarks as 2D image points (io/image_points_io.hpp).
#include "keyrig/io/image_points_io.hpp"
#include "keyrig/io/keypoints_io.hpp"
#include "keyrig/keypoints/layouts.hpp"

namespace keyrig::io {

Result<keypoints::ImagePoints> read_mediapipe_image_points(const std::string& path,
                                                           const keypoints::KeypointClip& clip,
                                                           const ImagePointOptions& options) {
  if (options.width_px <= 0 || options.height_px <= 0)
    return make_error(ErrorCode::InvalidArgument, "the image size must be positive", path);
  if (clip.layout != keypoints::layout_id(keypoints::Layout::MediaPipe33))
    return make_error(ErrorCode::InvalidArgument,
                      "MediaPipe image landmarks pair with MediaPipe-33 keypoints, not '" + clip.layout + "'", path);
  KeypointReadOptions read;
  read.format = KeypointFormat::MediaPipeJson;
  read.mediapipe_image_landmarks = true;
  read.limits = options.limits;
  auto landmarks = read_keypoints(path, read);
  if (!landmarks) return landmarks.error();
  keypoints::ImagePoints out;
  out.width_px = options.width_px;
  out.height_px = options.height_px;
  out.point_count = landmarks->point_count();
  out.source = path;
  out.confidence = landmarks->confidence;
  out.pixels.reserve(landmarks->positions.size());
  for (const math::Vec3& p : landmarks->positions)
    out.pixels.emplace_back(p.x() * options.width_px, p.y() * options.height_px);
  KEYRIG_TRY_STATUS(keypoints::check_image_points(out, clip));
  return out;
}

}  // namespace keyrig::io
