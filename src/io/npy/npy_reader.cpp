#include <cmath>

#include "keyrig/io/file.hpp"
#include "keyrig/io/npy_io.hpp"
#include "io/keypoints/keypoints_detail.hpp"
#include "io/npy/npy_header.hpp"

namespace keyrig::io {

namespace {

Error fail(ErrorCode code, const std::string& name, const std::string& msg) { return make_error(code, msg, name); }

}  // namespace

Result<keypoints::KeypointClip> read_npy_keypoints_from_memory(std::span<const std::byte> bytes, const std::string& name,
                                                               const NpyKeypointOptions& options) {
  if (options.layout == keypoints::Layout::Custom)
    return fail(ErrorCode::InvalidArgument, name, "a .npy file has no point names: choose a layout (h36m17, coco17, body25, mediapipe33)");
  if (!(options.metres_per_unit > 0.0) || !std::isfinite(options.metres_per_unit))
    return fail(ErrorCode::InvalidArgument, name, "units must be a positive number of metres per unit");
  if (options.up != "+y" && options.up != "+z")
    return fail(ErrorCode::InvalidArgument, name, "up must be \"+y\" or \"+z\", got \"" + options.up + "\"");
  if (!(options.fps > 0.0) || !std::isfinite(options.fps))
    return fail(ErrorCode::InvalidArgument, name, "fps must be a positive number");
  auto header = npy_detail::parse_npy_header(bytes, name, options.limits);
  if (!header) return header.error();
  const std::vector<long long>& shape = header->shape;
  const auto names = keypoints::layout_name_strings(options.layout);
  if (shape.size() != 3)
    return fail(ErrorCode::Format, name, "expected a 3-dimensional array (frames, points, 3), got " +
                                             std::to_string(shape.size()) + " dimensions");
  if (shape[2] == 2)
    return fail(ErrorCode::Unsupported, name,
                "this array holds 2D points (frames, points, 2); keyrig needs 3D keypoints (frames, points, 3) "
                "(2D image points go with them as --image-points)");
  if (shape[2] != 3) return fail(ErrorCode::Format, name, "expected 3 numbers per point, got " + std::to_string(shape[2]));
  if (shape[1] != static_cast<long long>(names.size()))
    return fail(ErrorCode::Format, name,
                "layout " + std::string(keypoints::layout_id(options.layout)) + " has " + std::to_string(names.size()) +
                    " points, the array has " + std::to_string(shape[1]));
  if (shape[0] <= 0) return fail(ErrorCode::Format, name, "the array has no frames");
  if (shape[0] > options.limits.max_frames) return fail(ErrorCode::Limit, name, "too many frames");
  const auto frames = static_cast<size_t>(shape[0]);
  const size_t count = frames * names.size() * 3;
  if (!npy_detail::npy_has_elements(bytes, *header, count))
    return fail(ErrorCode::Parse, name, "truncated data: expected " + std::to_string(count * header->element_bytes) +
                                            " bytes after the header, found " +
                                            std::to_string(bytes.size() - header->data_start));
  keypoints::KeypointClip clip;
  clip.layout = std::string(keypoints::layout_id(options.layout));
  clip.names = names;
  clip.fps = options.fps;
  clip.source = name;
  clip.positions.reserve(frames * names.size());
  clip.confidence.assign(frames * names.size(), 1.0f);
  for (size_t f = 0; f < frames; ++f) {
    clip.times_s.push_back(static_cast<double>(f) / options.fps);
    for (size_t p = 0; p < names.size(); ++p) {
      double v[3];
      for (size_t k = 0; k < 3; ++k) {
        v[k] = npy_detail::npy_element(bytes, *header, (f * names.size() + p) * 3 + k);
        if (!std::isfinite(v[k]))
          return fail(ErrorCode::Format, name,
                      "non-finite value at frame " + std::to_string(f) + ", point " + std::to_string(p) + " (" +
                          names[p] + ")");
      }
      clip.positions.push_back(
          keypoints_detail::to_keyrig_axes(v[0], v[1], v[2], options.metres_per_unit, options.up == "+z"));
    }
  }
  return clip;
}

Result<keypoints::KeypointClip> read_npy_keypoints(const std::string& path, const NpyKeypointOptions& options) {
  auto bytes = read_file(path, options.limits.max_file_bytes);
  if (!bytes) return bytes.error();
  return read_npy_keypoints_from_memory(*bytes, path, options);
}

}  // namespace keyrig::io
