// keyrig/eval/noise_model.hpp — makes a tracker-like noisy copy of a clean keypoint clip, to
// measure filters against the clean original (docs/filtering.md).
//
// Frames and units: the clip is in keyrig's internal frame (metres, +Y up). The "camera" looks
// along `camera_axis` (a unit world direction; default +Z, a camera in front of or behind the
// subject): depth is the coordinate along that axis. Every random draw comes from one
// std::mt19937_64 seeded with `seed`, in a documented order (frame by frame, point by point), so a
// seed gives the same noise on every run with the same standard library (libstdc++; the C++
// standard fixes mt19937_64's output but not normal_distribution's algorithm).
//
// Stages, in this order for every frame f and point p (each stage off when its parameter is 0):
//  1. depth scale and bias: d' = c_f + depth_scale·(d − c_f) + depth_bias_m, where d is the
//     point's depth and c_f the mean depth of frame f's points (a monocular lifter's flattened or
//     stretched depth; depth_scale = 0.4 is a typical hand-tuned factor);
//  2. Gaussian noise: N(0, position_sigma_m²) on each of x, y, z, plus N(0, depth_sigma_m²)
//     along the camera axis;
//  3. left/right swaps: with probability swap_probability per frame (when no swap runs), every
//     mirror pair (keypoints::mirror_pairs) exchanges positions and confidences for swap_frames
//     frames;
//  4. teleports: with probability teleport_probability per point and frame, the point jumps by
//     teleport_distance_m in a uniformly random direction for that frame (confidence unchanged:
//     the tracker is sure and wrong);
//  5. dropouts: with probability dropout_probability per point and frame (when the point is not
//     already out), a run of U{1 … dropout_max_frames} frames starts in which the point has
//     confidence 0 and position (0, 0, 0) or, with dropout_garbage, a uniform random offset of up
//     to ±1 m from the true position.
// Allocates; the input is trusted (a clean clip built by the caller).
#pragma once

#include <cstdint>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::eval {

struct NoiseParams {
  std::uint64_t seed = 1;             // seed of the one std::mt19937_64
  double position_sigma_m = 0.01;     // per-axis Gaussian σ (metres); default 1 cm
  double depth_sigma_m = 0.0;         // extra σ along camera_axis (metres); default 0
  double depth_scale = 1.0;           // depth about the frame's mean depth; default 1 (none); > 0
  double depth_bias_m = 0.0;          // constant depth offset (metres); default 0
  math::Vec3 camera_axis = math::Vec3::UnitZ();  // depth direction (normalised here); default +Z
  double dropout_probability = 0.0;   // per point and frame, [0, 1]; default 0
  int dropout_max_frames = 1;         // longest dropout run (frames), ≥ 1; default 1
  bool dropout_garbage = false;       // dropped points get garbage instead of (0, 0, 0)
  double swap_probability = 0.0;      // per frame, [0, 1]; default 0
  int swap_frames = 3;                // frames a swap lasts, ≥ 1; default 3
  double teleport_probability = 0.0;  // per point and frame, [0, 1]; default 0
  double teleport_distance_m = 0.5;   // jump length (metres), ≥ 0; default 0.5

  // InvalidArgument naming the field: negative or non-finite σ, bias or distance, depth_scale not
  // > 0, a probability outside [0, 1], dropout_max_frames or swap_frames < 1, a zero camera axis.
  [[nodiscard]] Status validate() const;
};

// What the noise did, for tests that check a filter undid it.
struct NoiseLog {
  std::vector<bool> swapped;       // per frame: mirror pairs exchanged
  std::vector<bool> dropped;       // per sample [frame * points + point]: confidence set to 0
  std::vector<bool> teleported;    // per sample: moved by teleport_distance_m
  int swap_frame_count = 0;
  int dropout_count = 0;           // dropped samples
  int teleport_count = 0;
};

struct NoisyClip {
  keypoints::KeypointClip clip;  // same names, layout, times and fps as the input
  NoiseLog log;
};

// The noisy copy of `clean`. Points the clean clip already has at confidence 0 stay as they are.
// Errors: those of params.validate().
Result<NoisyClip> add_noise(const keypoints::KeypointClip& clean, const NoiseParams& params);

}  // namespace keyrig::eval
