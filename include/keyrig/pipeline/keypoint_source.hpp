// keyrig/pipeline/keypoint_source.hpp — a keypoint clip from any file `keyrig pose` accepts:
// keyrig JSON, MediaPipe world landmarks (JSON/JSONL), wide CSV, .npy (layout given by the
// caller; units and up axis given, else guessed: pipeline/keypoint_guess.hpp) or a .bvh clip (its joints by name when they match the rig, else a
// humanoid's joints as Human3.6M-17 points: pipeline::humanoid_as_h36m).
// Frames and units: converted by each reader to keyrig's frame (metres, +Y up).
// (The same rules as tools/cli/cmd_pose.cpp's reader, shared here by `keyrig eval`/`render`.)
#pragma once

#include <optional>
#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::pipeline {

struct KeypointSourceOptions {
  std::string layout = "h36m17";  // .npy: h36m17, coco17 or mediapipe33
  std::string units;  // m, cm, mm or metres per unit; empty: m (.csv), guessed (.npy, .bvh)
  std::string up;     // "+y" or "+z"; empty: the format's default (+y; .c3d +z), guessed (.npy, .bvh)
  std::optional<double> fps;      // overrides the file's frame rate
};

// Metres per unit from a --units string; `fallback` when empty. Errors: InvalidArgument
// (`where` = "--units") for anything but m, cm, mm or a positive number.
Result<double> parse_units(const std::string& units, double fallback);

// A BVH file in `units` (as parse_units) with `up` ("+y"/"+z"). Empty units: the unit
// pipeline::guess_bvh_units picks from its skeleton; empty up: pipeline::guess_bvh_up's. Each
// guess is described in `*note` (when given; one line per guess, '\n'-separated, each starting
// with `path`) for the caller to print; an up guess of +y read from the rest pose is not said.
Result<io::BvhClip> read_bvh_in_units(const std::string& path, const std::string& units,
                                      const std::string& up = {}, std::string* note = nullptr);

// A BVH file as a rig: read_bvh_in_units, then its skeleton given a standing rest pose where its
// own does not stand (pipeline::bvh_rig_skeleton; said in `*note` too). For `keyrig pose` and
// friends when MODEL is a .bvh.
Result<io::BvhClip> read_bvh_rig(const std::string& path, const std::string& units, const std::string& up = {},
                                 std::string* note = nullptr);

// `*note` (when given) receives the BVH guesses, if any were made (read_bvh_in_units' lines), for
// the caller to print.
// Reads `path` (see above); `rig` decides between BVH joint names and Human3.6M-17 points.
// Errors: those of the readers and parse_units.
Result<keypoints::KeypointClip> read_keypoint_source(const std::string& path,
                                                     const KeypointSourceOptions& options,
                                                     const skeleton::Skeleton& rig,
                                                     std::string* note = nullptr);

}  // namespace keyrig::pipeline
