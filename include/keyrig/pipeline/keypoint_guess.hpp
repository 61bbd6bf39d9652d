// keyrig/pipeline/keypoint_guess.hpp — a documented guess of a .npy keypoint file's length unit
// and up axis, which the format does not carry (video2bvh's lifter output is millimetres, Z-up;
// others are metres, Y-up).
//
// Units: the median over frames of each side's hip → knee → ankle length (file units; confidence
// > 0.5), averaged over the sides, must be a human leg of 0.6–1.2 m in exactly one of metres
// (0.6–1.2 units), centimetres (60–120), millimetres (600–1200); else metres are kept. Up: the
// median over frames of the hips' midpoint → shoulders' midpoint direction (file axes, unit
// vectors; their mean, normalised) rises along +Y or +Z (component > 0.5); else +Y is kept.
// Frames and units: the file's own (`raw` read with metres_per_unit 1 and up "+y").
#pragma once

#include <string>

#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::pipeline {

struct KeypointFrameGuess {
  double metres_per_unit = 1.0;
  std::string up = "+y";  // "+y" or "+z"
  std::string units_reason, up_reason;  // one line each for users
  bool up_from_data = false;  // the spine decided (else +Y was kept for want of one)
};

// Requires the layout's left_/right_ hip, knee, ankle and shoulder points (every built-in layout
// has them); without them (or confident frames) the defaults are kept, said in the reasons.
KeypointFrameGuess guess_keypoint_frame(const keypoints::KeypointClip& raw);

}  // namespace keyrig::pipeline
