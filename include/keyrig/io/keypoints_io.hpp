// keyrig/io/keypoints_io.hpp — readers for keypoint clips.
//
// Formats (docs/formats.md has the full description):
//  1. keyrig keypoints JSON: {"format": "keyrig.keypoints", "version": 1, "layout":
//     "mediapipe33"|"h36m17"|"coco17"|"body25"|"custom", "names": [...] (required for custom; optional for a
//     named layout, and then equal to its names), "fps": N, "units": "m"|"cm"|"mm"|<metres per
//     unit>, "up": "+y"|"+z", "frames": [{"t": s, "points": [[x,y,z] | [x,y,z,c] | null, ...]}]}.
//     "+z" up is converted to +Y up by the right-handed rotation (x, y, z) → (x, z, −y). Either
//     every frame has "t" or none does (then t = frame / fps).
//  2. MediaPipe Pose world landmarks: a JSON array of frames (each 33 {x, y, z, visibility
//     [, presence]}), or {"fps": N, "frames": [...]}, or JSON Lines with one frame per line; a
//     frame may also be {"t": s | "timestamp_ms": ms, "landmarks": [...]}, and [] or null is a
//     frame with no pose (all points missing). MediaPipe's axes (metres, origin between the hips,
//     x right, y down, z away from the camera) become keyrig's by (x, y, z) → (x, −y, −z), a proper
//     rotation: a subject facing the camera faces +Z with its left at +X. Confidence = visibility
//     (× presence when given), clamped to [0, 1]. The clip is then shifted along Y so that its
//     lowest confident (≥ 0.5) foot point (ankles, heels, foot_index) over the clip is at y = 0.
//     fps: the file's, else estimated from timestamps, else 30.
//  3. Wide CSV: header `frame,time,<name>_x,<name>_y,<name>_z[,<name>_c]...`, metres, +Y up
//     unless the caller overrides units/up. Empty cells mean a missing point. Names equal to a
//     built-in layout's give that layout, else "custom". fps is estimated from the time column.
//  4. C3D motion capture (.c3d, binary; io/c3d_io.hpp has the details): marker labels as names,
//     POINT:UNITS to metres, the lab's +Z up (or options.marker_up) to +Y up.
//  5. OpenSim/OpenCap TRC marker trajectories (.trc, tab-separated, "PathFileType" first): Units
//     to metres, +Y up (OpenSim's) unless options.marker_up says "+z"; empty cells = missing.
//  Marker clips (4, 5) have layout "custom": no built-in humanoid map applies (marker sets vary).
// Output: metres, +Y up (keypoints/keypoint_clip.hpp). Every reader rejects NaN/Inf, wrong point
// counts, non-increasing times, zero frames and oversized input (ErrorCode::Limit, io::Limits)
// with one Error naming the file and location (`clip.json: /frames/12/points/4`, `clip.csv:14:7`,
// `clip.jsonl:3`). Safe on untrusted input: never throws, never reads out of bounds; memory use is
// proportional to the input size.

#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/io/limits.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::io {

enum class KeypointFormat { Auto, KeyrigJson, MediaPipeJson, Csv, C3d, Trc };

struct KeypointReadOptions {
  KeypointFormat format = KeypointFormat::Auto;  // Auto: by content/extension
  std::optional<double> fps = std::nullopt;      // overrides the file's rate (and times)
  // CSV only (other formats state their own): metres per unit and up axis ("+y" or "+z").
  double csv_metres_per_unit = 1.0;
  std::string csv_up = "+y";
  // Marker files: the lab's up axis, "+y" or "+z"; empty = the format's default (C3D "+z", TRC "+y").
  std::string marker_up;
  // C3D: keep the complete frames of a file whose data ends early (else Parse).
  bool c3d_allow_truncated = false;
  // MediaPipe JSON only: read each frame object's *image* landmarks instead of its world ones
  // ("image_landmarks", "pose_landmarks", or "landmarks" next to "worldLandmarks": MediaPipe
  // Tasks' PoseLandmarkerResult), as read: x, y normalized to [0, 1] of the image's width and height
  // (origin top-left, y down), z as given; no axis change, no floor shift. Bare-array frames (world
  // landmarks only) are a Format error. See io/image_points_io.hpp.
  bool mediapipe_image_landmarks = false;
  Limits limits{};
};

// Reads the file at `path` (Io when it cannot; Limit above limits.max_file_bytes) and parses it
// like read_keypoints_from_memory, naming it `path` in errors and in clip.source.
Result<keypoints::KeypointClip> read_keypoints(const std::string& path,
                                               const KeypointReadOptions& options = {});
// Parses `bytes` (not retained) in options.format, or detects it (a ".c3d" extension → C3D; content
// first: "PathFileType" → TRC, "frame," → CSV, JSON object with "format" → keyrig JSON, other JSON
// or JSON Lines → MediaPipe; then the extension of `name`). `name` is used in Error::where and clip.source ("<memory>" when empty).
// options.fps, when set, must be positive (InvalidArgument) and replaces rate and times.
Result<keypoints::KeypointClip> read_keypoints_from_memory(std::span<const std::byte> bytes,
                                                           const std::string& name,
                                                           const KeypointReadOptions& options = {});

// Writes a clip as keyrig keypoints JSON (metres, "+y", names, fps and every frame's "t"),
// atomically (io::write_file_atomic). Points are [x, y, z, confidence]; a point with confidence 0
// at the origin is written null. Reading the file back gives bit-identical values. The layout is
// written when the names are exactly that layout's, else "custom". Errors: InvalidArgument for an
// inconsistent clip (array sizes, non-finite values, confidence outside [0, 1], times not
// increasing, fps not positive), Io. Used by tests and the demo.
Status write_keypoints_json(const keypoints::KeypointClip& clip, const std::string& path);
// The text write_keypoints_json writes. Precondition (asserted): a consistent clip as above.
std::string keypoints_to_json(const keypoints::KeypointClip& clip);

}  // namespace keyrig::io
