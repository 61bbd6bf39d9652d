// Private to src/io/keypoints: shared pieces of the keypoint readers.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>
#include <simdjson.h>

#include "keyrig/core/result.hpp"
#include "keyrig/io/keypoints_io.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::io::keypoints_detail {

using Json = nlohmann::json;

// Maps a JSON pointer inside the parsed text to an Error::where string
// ("clip.json: /frames/3" or, for JSON Lines, "clip.jsonl:7: /3/x").
using WhereFn = std::function<std::string(const std::string& pointer)>;

// Parses `text` as one JSON value, enforcing `max_depth` (Limit). Syntax errors return Parse with
// nlohmann's message and byte position, located at `name:line:column` (lines counted from
// `first_line`); a number that overflows to infinity returns Format located by its JSON pointer.
Result<Json> parse_json(std::string_view text, const std::string& name, int max_depth,
                        int first_line = 1);

// "name: pointer" (pointer "" becomes "/").
std::string json_where(const std::string& name, const std::string& pointer);
// Appends one reference token to a JSON pointer (escaping '~' and '/').
std::string pointer_join(const std::string& pointer, std::string_view token);
std::string pointer_join(const std::string& pointer, std::size_t index);
// Short description of a JSON value for "found ..." in messages: `string "NaN"`, `null`, ...
std::string describe(const Json& v);

// Skips an UTF-8 byte order mark.
std::string_view strip_bom(std::string_view text);

// Source-to-keyrig axis conversion for "+y"/"+z" up sources given in metres-per-unit `scale`:
// "+z" up uses the right-handed rotation (x, y, z) → (x, z, −y).
inline math::Vec3 to_keyrig_axes(double x, double y, double z, double scale, bool z_up) {
  if (z_up) return math::Vec3(x * scale, z * scale, -y * scale);
  return math::Vec3(x * scale, y * scale, z * scale);
}

// Format readers. Each fills a complete, validated clip (times strictly increasing, finite
// values, confidence in [0, 1]); read_keypoints_from_memory applies options.fps afterwards.
Result<keypoints::KeypointClip> read_keyrig_json(const Json& doc, const std::string& name,
                                                 const KeypointReadOptions& options);
// `text` is a JSON document or JSON Lines (detected as described in docs/formats.md).
Result<keypoints::KeypointClip> read_mediapipe(std::string_view text, const std::string& name,
                                               const KeypointReadOptions& options);
// Same, from an already parsed JSON document (Auto detection parses once).
Result<keypoints::KeypointClip> read_mediapipe_doc(const Json& doc, const std::string& name,
                                                   const KeypointReadOptions& options);
// simdjson fast paths. Each returns std::nullopt whenever the general (nlohmann) reader must
// decide, which includes every input that is not read successfully, so errors and `where`
// values are always the general reader's; a clip they return is the one it would return.
// parse_fast: simdjson DOM of `text` (valid until the next parse_fast on this thread).
bool parse_fast(std::string_view text, simdjson::dom::element& doc);
// MediaPipe landmarks documents (not JSON Lines) in the common shapes.
std::optional<keypoints::KeypointClip> mediapipe_fast_from_dom(simdjson::dom::element doc, const std::string& name,
                                                               const KeypointReadOptions& options);
std::optional<keypoints::KeypointClip> read_mediapipe_fast(std::string_view text, const std::string& name,
                                                           const KeypointReadOptions& options);
// keyrig keypoints JSON: the header through read_keyrig_json's own checks, the frames walked here.
std::optional<keypoints::KeypointClip> keyrig_fast_from_dom(simdjson::dom::element doc, const std::string& name,
                                                            const KeypointReadOptions& options);
// True when `text` is JSON Lines: at least two non-blank lines and the first parses on its own.
bool looks_like_json_lines(std::string_view text, int max_depth);
// TRC marker trajectories (src/io/keypoints/trc.cpp); looks_like_trc: starts with "PathFileType".
bool looks_like_trc(std::string_view text);
Result<keypoints::KeypointClip> read_trc(std::string_view text, const std::string& name,
                                         const KeypointReadOptions& options);
Result<keypoints::KeypointClip> read_csv(std::string_view text, const std::string& name,
                                         const KeypointReadOptions& options);

}  // namespace keyrig::io::keypoints_detail
