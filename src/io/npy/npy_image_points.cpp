#include <cmath>
#include <cstdlib>

#include "io/npy/npy_header.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/image_points_io.hpp"
#include "keyrig/keypoints/layouts.hpp"

namespace keyrig::io {

namespace {

// For each clip point, the index of its BODY_25 point, or -1.
std::vector<int> body25_sources(const keypoints::KeypointClip& clip) {
  const auto body25 = keypoints::layout_names(keypoints::Layout::Body25);
  auto index_of = [&](std::string_view n) {
    for (size_t i = 0; i < body25.size(); ++i)
      if (body25[i] == n) return static_cast<int>(i);
    return -1;
  };
  const bool h36m = clip.layout == "h36m17";
  std::vector<int> out;
  for (const std::string& name : clip.names) {
    std::string_view from = name;
    if (h36m && name == "pelvis") from = "mid_hip";
    if (h36m && name == "thorax") from = "neck";
    if (h36m && name == "neck") from = "nose";
    out.push_back(index_of(from));
  }
  return out;
}

}  // namespace

Result<std::pair<int, int>> parse_image_size(const std::string& text) {
  auto bad = [&] {
    return make_error(ErrorCode::InvalidArgument, "expected WIDTHxHEIGHT in pixels (e.g. 1920x1080), got '" + text + "'",
                      "--image-size");
  };
  size_t sep = text.find('x');
  size_t sep_len = 1;
  if (sep == std::string::npos) sep = text.find('X');
  if (sep == std::string::npos) {
    sep = text.find("\xC3\x97");  // ×
    sep_len = 2;
  }
  if (sep == std::string::npos) return bad();
  const std::string w = text.substr(0, sep), h = text.substr(sep + sep_len);
  char* end = nullptr;
  const long wv = std::strtol(w.c_str(), &end, 10);
  if (w.empty() || *end != '\0') return bad();
  const long hv = std::strtol(h.c_str(), &end, 10);
  if (h.empty() || *end != '\0') return bad();
  if (wv <= 0 || hv <= 0 || wv > 1'000'000 || hv > 1'000'000) return bad();
  return std::pair<int, int>{static_cast<int>(wv), static_cast<int>(hv)};
}

Result<keypoints::ImagePoints> read_npy_image_points_from_memory(std::span<const std::byte> bytes,
                                                                 const std::string& name,
                                                                 const keypoints::KeypointClip& clip,
                                                                 const ImagePointOptions& options) {
  auto fail = [&](ErrorCode code, const std::string& msg) { return make_error(code, msg, name); };
  if (options.width_px <= 0 || options.height_px <= 0)
    return fail(ErrorCode::InvalidArgument, "the image size is needed for image points (pass --image-size WxH)");
  auto header = npy_detail::parse_npy_header(bytes, name, options.limits);
  if (!header) return header.error();
  const std::vector<long long>& shape = header->shape;
  if (shape.size() != 3 || (shape[2] != 2 && shape[2] != 3))
    return fail(ErrorCode::Format, "expected an array of 2D image points (frames, points, 2) or (frames, points, 3)");
  if (shape[0] > options.limits.max_frames) return fail(ErrorCode::Limit, "too many frames");
  if (shape[0] != clip.frame_count())
    return fail(ErrorCode::InvalidArgument, "the image points have " + std::to_string(shape[0]) +
                                                " frames, the keypoints (" + clip.source + ") have " +
                                                std::to_string(clip.frame_count()));
  const auto points = static_cast<size_t>(shape[1]);
  const auto width = static_cast<size_t>(shape[2]);
  std::vector<int> source(clip.names.size());
  if (shape[1] == clip.point_count()) {
    for (size_t i = 0; i < source.size(); ++i) source[i] = static_cast<int>(i);
  } else if (shape[1] == 25) {
    source = body25_sources(clip);
  } else {
    return fail(ErrorCode::InvalidArgument, "the image points have " + std::to_string(shape[1]) +
                                                " points per frame: expected the keypoints' " +
                                                std::to_string(clip.point_count()) + " or OpenPose BODY_25's 25");
  }
  const auto frames = static_cast<size_t>(shape[0]);
  if (!npy_detail::npy_has_elements(bytes, *header, frames * points * width))
    return fail(ErrorCode::Parse, "truncated data: expected " + std::to_string(frames * points * width) +
                                      " numbers after the header");
  keypoints::ImagePoints out;
  out.width_px = options.width_px;
  out.height_px = options.height_px;
  out.point_count = clip.point_count();
  out.source = name;
  out.pixels.assign(frames * source.size(), math::Vec2::Zero());
  out.confidence.assign(frames * source.size(), 0.0f);
  for (size_t f = 0; f < frames; ++f)
    for (size_t i = 0; i < source.size(); ++i) {
      if (source[i] < 0) continue;
      const size_t base = (f * points + static_cast<size_t>(source[i])) * width;
      const double x = npy_detail::npy_element(bytes, *header, base);
      const double y = npy_detail::npy_element(bytes, *header, base + 1);
      const double c = width == 3 ? npy_detail::npy_element(bytes, *header, base + 2) : 1.0;
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(c))
        return fail(ErrorCode::Format, "non-finite value at frame " + std::to_string(f) + ", point " +
                                           std::to_string(source[i]));
      if (c < 0.0 || c > 1.0)
        return fail(ErrorCode::Format, "confidence " + std::to_string(c) + " outside [0, 1] at frame " +
                                           std::to_string(f) + ", point " + std::to_string(source[i]) +
                                           (std::abs(c) > 2.0 ? " (a (frames, points, 3) file holds x, y in pixels and a "
                                                                "confidence: 3D keypoints go as KEYPOINTS, not --image-points)"
                                                              : ""));
      const size_t k = f * source.size() + i;
      out.pixels[k] = math::Vec2(x, y);
      out.confidence[k] = (x == 0.0 && y == 0.0) ? 0.0f : static_cast<float>(c);
    }
  return out;
}

Result<keypoints::ImagePoints> read_npy_image_points(const std::string& path, const keypoints::KeypointClip& clip,
                                                     const ImagePointOptions& options) {
  auto bytes = read_file(path, options.limits.max_file_bytes);
  if (!bytes) return bytes.error();
  return read_npy_image_points_from_memory(*bytes, path, clip, options);
}

}  // namespace keyrig::io
