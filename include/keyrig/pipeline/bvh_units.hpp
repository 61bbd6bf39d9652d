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

}  // namespace keyrig::pipeline
