#include "keyrig/keypoints/image_points.hpp"

#include <algorithm>

namespace keyrig::keypoints {

Status check_image_points(const ImagePoints& image, const KeypointClip& clip) {
  const std::string where = image.source.empty() ? "<image points>" : image.source;
  if (image.width_px <= 0 || image.height_px <= 0)
    return make_error(ErrorCode::InvalidArgument, "the image size is not set (pass --image-size WxH)", where);
  const size_t n = static_cast<size_t>(image.point_count) * static_cast<size_t>(std::max(0, image.frame_count()));
  if (image.point_count <= 0 || image.pixels.size() != n || image.confidence.size() != n)
    return make_error(ErrorCode::InvalidArgument, "malformed image points (one pixel and one confidence per point and frame)",
                      where);
  if (image.point_count != clip.point_count())
    return make_error(ErrorCode::InvalidArgument,
                      "image points have " + std::to_string(image.point_count) + " points per frame, the keypoints (" +
                          clip.source + ") have " + std::to_string(clip.point_count()),
                      where);
  if (image.frame_count() != clip.frame_count())
    return make_error(ErrorCode::InvalidArgument,
                      "image points have " + std::to_string(image.frame_count()) + " frames, the keypoints (" +
                          clip.source + ") have " + std::to_string(clip.frame_count()),
                      where);
  return Ok{};
}

}  // namespace keyrig::keypoints
