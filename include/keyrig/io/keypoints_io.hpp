// keyrig/io/keypoints_io.hpp — readers for keypoint clips.
//
// Formats (docs/formats.md has the full description):
//  1. keyrig keypoints JSON: {"format": "keyrig.keypoints", "version": 1, "layout":
//     "mediapipe33"|"h36m17"|"coco17"|"custom", "names": [...] (custom only), "fps": N,
//     "units": "m"|"cm"|"mm"|<metres per unit>, "up": "+y"|"+z", "frames": [{"t": s, "points":
//     [[x,y,z] | [x,y,z,c] | null, ...]}]}. "+z" up is converted to +Y up by the right-handed
//     rotation (x, y, z) → (x, z, −y).
//  2. MediaPipe Pose world landmarks: a JSON array of frames (each 33 {x, y, z, visibility
//     [, presence]}), or {"fps": N, "frames": [...]}, or JSON Lines with one frame per line.
//     MediaPipe's axes (metres, origin between the hips, x right, y down, z away from the camera)
//     become keyrig's by (x, y, z) → (x, −y, −z), a proper rotation: a subject facing the camera
//     faces +Z with its left at +X. Confidence = visibility (× presence when given). The clip is
//     then shifted up so that its lowest confident foot point over the clip is at y = 0.
//  3. Wide CSV: header `frame,time,<name>_x,<name>_y,<name>_z[,<name>_c]...`, metres, +Y up
//     unless the caller overrides units/up. Empty cells mean a missing point.
// Output: metres, +Y up (keypoints/keypoint_clip.hpp). Every reader rejects NaN/Inf, wrong point
// counts, non-increasing times and oversized input with one Error naming the file and location
// (`clip.json: /frames/12/points/4`, `clip.csv:14:7`). Safe on untrusted input.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/io/limits.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::io {

enum class KeypointFormat { Auto, KeyrigJson, MediaPipeJson, Csv };

struct KeypointReadOptions {
  KeypointFormat format = KeypointFormat::Auto;  // Auto: by content/extension
  std::optional<double> fps = std::nullopt;      // overrides the file's rate (and times)
  // CSV only (other formats state their own): metres per unit and up axis ("+y" or "+z").
  double csv_metres_per_unit = 1.0;
  std::string csv_up = "+y";
  Limits limits{};
};

Result<keypoints::KeypointClip> read_keypoints(const std::string& path,
                                               const KeypointReadOptions& options = {});
Result<keypoints::KeypointClip> read_keypoints_from_memory(std::span<const std::byte> bytes,
                                                           const std::string& name,
                                                           const KeypointReadOptions& options = {});

// Writes a clip as keyrig keypoints JSON (metres, "+y"), atomically. Used by tests and the demo.
Status write_keypoints_json(const keypoints::KeypointClip& clip, const std::string& path);
std::string keypoints_to_json(const keypoints::KeypointClip& clip);

}  // namespace keyrig::io
