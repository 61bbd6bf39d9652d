// Entry points of the keypoint readers: limits, format detection, the fps override.
#include "keyrig/io/keypoints_io.hpp"

#include <cmath>
#include <exception>
#include <new>

#include "keypoints_detail.hpp"
#include "keyrig/io/c3d_io.hpp"
#include "keyrig/io/file.hpp"

namespace keyrig::io {

namespace {

using keypoints::KeypointClip;
namespace kd = keypoints_detail;

std::string_view skip_space(std::string_view s) {
  const std::size_t i = s.find_first_not_of(" \t\r\n");
  return i == std::string_view::npos ? std::string_view() : s.substr(i);
}

Result<KeypointClip> read_json_doc(std::string_view text, const std::string& name,
                                   const KeypointReadOptions& options) {
  // Through simdjson when the fast paths can; unusual shapes and every error through the general
  // readers below.
  if (simdjson::dom::element fast_doc; kd::parse_fast(text, fast_doc)) {
    simdjson::dom::object top;
    const bool keyrig = fast_doc.get_object().get(top) == simdjson::SUCCESS && top["format"].error() == simdjson::SUCCESS;
    std::optional<KeypointClip> fast = keyrig ? kd::keyrig_fast_from_dom(fast_doc, name, options)
                                              : kd::mediapipe_fast_from_dom(fast_doc, name, options);
    if (fast) return std::move(*fast);
  }
  Result<kd::Json> doc = kd::parse_json(text, name, options.limits.max_json_depth);
  if (!doc) return doc.error();
  // An object naming a "format" is ours (and the reader reports a wrong one); anything else
  // is MediaPipe landmarks.
  if (doc->is_object() && doc->contains("format")) return kd::read_keyrig_json(*doc, name, options);
  return kd::read_mediapipe_doc(*doc, name, options);
}

Result<KeypointClip> detect_and_read(std::string_view text, const std::string& name,
                                     const KeypointReadOptions& options) {
  const std::string_view head = skip_space(text);
  if (kd::looks_like_trc(text)) return kd::read_trc(text, name, options);
  if (head.rfind("frame,", 0) == 0) return kd::read_csv(text, name, options);
  const std::string ext = file_extension(name);
  if (!head.empty() && (head.front() == '{' || head.front() == '[')) {
    if (kd::looks_like_json_lines(text, options.limits.max_json_depth))
      return kd::read_mediapipe(text, name, options);
    return read_json_doc(text, name, options);
  }
  // Content did not decide: let the extension pick the reader, which reports what it expected.
  if (ext == ".csv") return kd::read_csv(text, name, options);
  if (ext == ".trc") return kd::read_trc(text, name, options);
  if (ext == ".json" || ext == ".jsonl") return read_json_doc(text, name, options);
  return make_error(ErrorCode::Unsupported,
                    "cannot detect the keypoint format: expected JSON ('{' or '['), JSON Lines, "
                    "CSV starting with \"frame,\", TRC starting with \"PathFileType\" or a .c3d file, found " +
                        (head.empty() ? std::string("an empty file")
                                      : "'" + std::string(head.substr(0, 1)) + "'"),
                    name);
}

Result<KeypointClip> read_c3d_clip(std::span<const std::byte> bytes, const std::string& name,
                                   const KeypointReadOptions& options) {
  C3dReadOptions co;
  if (!options.marker_up.empty()) co.up = options.marker_up;
  co.allow_truncated = options.c3d_allow_truncated;
  co.limits = options.limits;
  auto r = read_c3d_from_memory(bytes, name, co);
  if (!r) return r.error();
  return std::move(r->clip);
}

Result<KeypointClip> read_impl(std::span<const std::byte> bytes, const std::string& name,
                               const KeypointReadOptions& options) {
  if (bytes.size() > options.limits.max_file_bytes)
    return make_error(ErrorCode::Limit,
                      "input is " + std::to_string(bytes.size()) + " bytes, limit is " +
                          std::to_string(options.limits.max_file_bytes),
                      name);
  if (options.fps && (!std::isfinite(*options.fps) || !(*options.fps > 0.0)))
    return make_error(ErrorCode::InvalidArgument,
                      "options.fps must be a positive finite number, found " +
                          std::to_string(*options.fps),
                      name);
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  Result<KeypointClip> clip = [&]() -> Result<KeypointClip> {
    switch (options.format) {
      case KeypointFormat::KeyrigJson: {
        if (simdjson::dom::element fast_doc; kd::parse_fast(kd::strip_bom(text), fast_doc))
          if (std::optional<KeypointClip> fast = kd::keyrig_fast_from_dom(fast_doc, name, options))
            return std::move(*fast);
        Result<kd::Json> doc = kd::parse_json(kd::strip_bom(text), name, options.limits.max_json_depth);
        if (!doc) return doc.error();
        return kd::read_keyrig_json(*doc, name, options);
      }
      case KeypointFormat::MediaPipeJson: return kd::read_mediapipe(text, name, options);
      case KeypointFormat::Csv: return kd::read_csv(text, name, options);
      case KeypointFormat::Trc: return kd::read_trc(kd::strip_bom(text), name, options);
      case KeypointFormat::C3d: return read_c3d_clip(bytes, name, options);
      case KeypointFormat::Auto: break;
    }
    // C3D is binary with only a one-byte key: the extension decides.
    if (file_extension(name) == ".c3d") return read_c3d_clip(bytes, name, options);
    return detect_and_read(kd::strip_bom(text), name, options);
  }();
  if (!clip) return clip;
  if (options.fps) {
    clip->fps = *options.fps;
    for (std::size_t f = 0; f < clip->times_s.size(); ++f)
      clip->times_s[f] = static_cast<double>(f) / *options.fps;
  }
  return clip;
}

}  // namespace

Result<KeypointClip> read_keypoints_from_memory(std::span<const std::byte> bytes,
                                                const std::string& name,
                                                const KeypointReadOptions& options) {
  try {
    return read_impl(bytes, name.empty() ? std::string("<memory>") : name, options);
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::Limit, "out of memory while reading keypoints", name);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::Parse, std::string("unexpected error while reading keypoints: ") + e.what(),
                      name);
  }
}

Result<KeypointClip> read_keypoints(const std::string& path, const KeypointReadOptions& options) {
  Result<std::vector<std::byte>> bytes = read_file(path, options.limits.max_file_bytes);
  if (!bytes) return bytes.error();
  // Messages name the file as given by the caller, so the user can find it.
  return read_keypoints_from_memory(*bytes, path, options);
}

}  // namespace keyrig::io
