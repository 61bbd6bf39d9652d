#include <cmath>
#include <cstring>
#include <regex>

#include "keyrig/io/file.hpp"
#include "keyrig/io/npy_io.hpp"
#include "io/keypoints/keypoints_detail.hpp"

namespace keyrig::io {

namespace {

Error fail(ErrorCode code, const std::string& name, const std::string& msg) { return make_error(code, msg, name); }

}  // namespace

Result<keypoints::KeypointClip> read_npy_keypoints_from_memory(std::span<const std::byte> bytes, const std::string& name,
                                                               const NpyKeypointOptions& options) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t n = bytes.size();
  if (options.layout == keypoints::Layout::Custom)
    return fail(ErrorCode::InvalidArgument, name, "a .npy file has no point names: choose a layout (h36m17, coco17, body25, mediapipe33)");
  if (!(options.metres_per_unit > 0.0) || !std::isfinite(options.metres_per_unit))
    return fail(ErrorCode::InvalidArgument, name, "units must be a positive number of metres per unit");
  if (options.up != "+y" && options.up != "+z")
    return fail(ErrorCode::InvalidArgument, name, "up must be \"+y\" or \"+z\", got \"" + options.up + "\"");
  if (!(options.fps > 0.0) || !std::isfinite(options.fps))
    return fail(ErrorCode::InvalidArgument, name, "fps must be a positive number");
  if (n > options.limits.max_file_bytes) return fail(ErrorCode::Limit, name, "file too large");
  if (n < 10 || std::memcmp(b, "\x93NUMPY", 6) != 0)
    return fail(ErrorCode::Parse, name, "not a NumPy .npy file (no \\x93NUMPY magic)");
  const int major = b[6];
  size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = static_cast<size_t>(b[8]) | (static_cast<size_t>(b[9]) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (n < 12) return fail(ErrorCode::Parse, name, "truncated .npy header");
    header_len = static_cast<size_t>(b[8]) | (static_cast<size_t>(b[9]) << 8) | (static_cast<size_t>(b[10]) << 16) |
                 (static_cast<size_t>(b[11]) << 24);
    header_start = 12;
  } else {
    return fail(ErrorCode::Unsupported, name, "NumPy format version " + std::to_string(major) + " is not supported (1–3 are)");
  }
  if (header_len > 65536 || header_start + header_len > n) return fail(ErrorCode::Parse, name, "truncated .npy header");
  const std::string header(reinterpret_cast<const char*>(b + header_start), header_len);
  std::smatch m;
  if (!std::regex_search(header, m, std::regex(R"('descr'\s*:\s*'([^']*)')")))
    return fail(ErrorCode::Parse, name, "the .npy header has no 'descr'");
  const std::string descr = m[1];
  if (descr != "<f4" && descr != "<f8")
    return fail(ErrorCode::Format, name, "dtype '" + descr + "' is not supported (expected '<f4' or '<f8', little-endian floats)");
  if (!std::regex_search(header, m, std::regex(R"('fortran_order'\s*:\s*(True|False))")))
    return fail(ErrorCode::Parse, name, "the .npy header has no 'fortran_order'");
  if (m[1] == "True") return fail(ErrorCode::Format, name, "Fortran-order arrays are not supported (save with C order)");
  if (!std::regex_search(header, m, std::regex(R"('shape'\s*:\s*\(([^)]*)\))")))
    return fail(ErrorCode::Parse, name, "the .npy header has no 'shape'");
  std::vector<long long> shape;
  {
    const std::string dims = m[1];
    std::regex num(R"(\d+)");
    for (auto it = std::sregex_iterator(dims.begin(), dims.end(), num); it != std::sregex_iterator(); ++it) {
      if (it->str().size() > 12) return fail(ErrorCode::Limit, name, "array dimension too large");
      shape.push_back(std::stoll(it->str()));
    }
  }
  const auto names = keypoints::layout_name_strings(options.layout);
  if (shape.size() != 3)
    return fail(ErrorCode::Format, name, "expected a 3-dimensional array (frames, points, 3), got " +
                                             std::to_string(shape.size()) + " dimensions");
  if (shape[2] == 2)
    return fail(ErrorCode::Unsupported, name,
                "this array holds 2D points (frames, points, 2); keyrig needs 3D keypoints (frames, points, 3)");
  if (shape[2] != 3) return fail(ErrorCode::Format, name, "expected 3 numbers per point, got " + std::to_string(shape[2]));
  if (shape[1] != static_cast<long long>(names.size()))
    return fail(ErrorCode::Format, name,
                "layout " + std::string(keypoints::layout_id(options.layout)) + " has " + std::to_string(names.size()) +
                    " points, the array has " + std::to_string(shape[1]));
  if (shape[0] <= 0) return fail(ErrorCode::Format, name, "the array has no frames");
  if (shape[0] > options.limits.max_frames) return fail(ErrorCode::Limit, name, "too many frames");
  const size_t elem = descr == "<f4" ? 4 : 8;
  const auto frames = static_cast<size_t>(shape[0]);
  const size_t count = frames * names.size() * 3;
  const size_t data_start = header_start + header_len;
  if ((n - data_start) / elem < count)
    return fail(ErrorCode::Parse, name, "truncated data: expected " + std::to_string(count * elem) + " bytes, found " +
                                            std::to_string(n - data_start));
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
        const size_t off = data_start + ((f * names.size() + p) * 3 + k) * elem;
        if (elem == 4) {
          float x;
          std::memcpy(&x, b + off, 4);
          v[k] = x;
        } else {
          std::memcpy(&v[k], b + off, 8);
        }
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
