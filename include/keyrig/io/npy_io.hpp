// keyrig/io/npy_io.hpp — NumPy .npy arrays of 3D keypoints (pose-lifter output).
//
// Accepts NumPy format 1.0–3.0 files holding a C-order array of shape (frames, points, 3) with
// dtype '<f4' or '<f8'. The file carries no names, units, axes or rate, so the caller states
// them: `layout` (which gives the names and the point count, e.g. Human3.6M-17 for
// VideoPose3D-style lifters), `metres_per_unit` (0.001 for millimetres) and `up` ("+y", or "+z"
// mapped to +Y by (x, y, z) → (x, z, −y)). Output: metres, +Y up; confidence 1 for every point
// (the format has none). Shape (frames, points, 2) holds 2D image points, which are not 3D
// keypoints: rejected as Unsupported. Errors name the file (Parse for a bad header, Format for a
// wrong shape or dtype, NaN/Inf, Limit for sizes over io::Limits). Safe on untrusted input.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/io/limits.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/keypoints/layouts.hpp"

namespace keyrig::io {

struct NpyKeypointOptions {
  keypoints::Layout layout = keypoints::Layout::H36M17;  // names and point count
  double metres_per_unit = 1.0;                          // 0.001 for millimetres
  std::string up = "+y";                                 // "+y" or "+z"
  double fps = 30.0;                                     // frames per second (> 0)
  Limits limits{};
};

Result<keypoints::KeypointClip> read_npy_keypoints(const std::string& path, const NpyKeypointOptions& options = {});
Result<keypoints::KeypointClip> read_npy_keypoints_from_memory(std::span<const std::byte> bytes,
                                                               const std::string& name,
                                                               const NpyKeypointOptions& options = {});

}  // namespace keyrig::io
