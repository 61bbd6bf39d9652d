// keyrig/pipeline/bvh_units.hpp — a documented guess of a BVH file's length unit.
//
// BVH files do not say their unit. When the user gives none, keyrig measures the rest leg of a
// humanoid skeleton (hips → upper leg → lower leg → foot joint origins, summed, in file units;
// axis-free, so Z-up files work) and picks the one unit that makes it a human leg of 0.6–1.2 m:
//   metres (0.6–1.2 units), CMU units of 1/0.45 inch = 0.056444 m (10.6–21.3), inches (23.6–47.2),
//   centimetres (60–120), millimetres (600–1200).
// These ranges do not overlap. Anything else (not a humanoid, or a leg outside every range) keeps
// centimetres, the Bandai Namco / Mixamo convention. Callers print the choice (never silent).
#pragma once

#include <optional>
#include <span>
#include <string>

#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::pipeline {

struct BvhUnitsGuess {
  double metres_per_unit = 0.01;
  std::string unit = "cm";      // "m", "CMU units", "inches", "cm", "mm"
  double leg_length_units = 0;  // measured leg, 0 when the skeleton is not a humanoid
  std::string reason;           // one line for users
};

// `raw` is the skeleton read with metres_per_unit = 1 (file units).
BvhUnitsGuess guess_bvh_units(const skeleton::Skeleton& raw);

// The rule both guesses share (this one and pipeline/keypoint_guess.hpp's for .npy): the one unit
// of `units` that makes a leg of `leg_units` file units 0.6–1.2 m long; empty when none does.
struct LegUnit {
  const char* name;
  double metres_per_unit;
};
inline constexpr LegUnit kBvhLegUnits[] = {
    {"m", 1.0}, {"CMU units", 0.0254 / 0.45}, {"inches", 0.0254}, {"cm", 0.01}, {"mm", 0.001}};
inline constexpr LegUnit kMetricLegUnits[] = {{"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}};
std::optional<LegUnit> unit_for_leg(double leg_units, std::span<const LegUnit> units);

}  // namespace keyrig::pipeline
