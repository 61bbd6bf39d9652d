#include "keyrig/pipeline/bvh_units.hpp"

#include <cstdio>

#include "keyrig/keypoints/humanoid.hpp"

namespace keyrig::pipeline {

BvhUnitsGuess guess_bvh_units(const skeleton::Skeleton& raw) {
  BvhUnitsGuess g;
  const auto m = keypoints::match_humanoid(raw);
  using keypoints::HumanBone;
  auto pos = [&](HumanBone b) { return math::translation_of(raw.rest_world()[static_cast<size_t>(m[b])]); };
  double leg = 0.0;
  int sides = 0;
  for (int s = 0; s < 2; ++s) {
    const HumanBone ul = s == 0 ? HumanBone::LeftUpperLeg : HumanBone::RightUpperLeg;
    const HumanBone ll = s == 0 ? HumanBone::LeftLowerLeg : HumanBone::RightLowerLeg;
    const HumanBone ft = s == 0 ? HumanBone::LeftFoot : HumanBone::RightFoot;
    if (m[HumanBone::Hips] < 0 || m[ul] < 0 || m[ll] < 0 || m[ft] < 0) continue;
    leg += (pos(ul) - pos(HumanBone::Hips)).norm() + (pos(ll) - pos(ul)).norm() + (pos(ft) - pos(ll)).norm();
    ++sides;
  }
  if (sides == 0) {
    g.reason = "no humanoid legs found to measure: assuming centimetres";
    return g;
  }
  leg /= sides;
  g.leg_length_units = leg;
  char buf[160];
  if (const auto u = unit_for_leg(leg, kBvhLegUnits)) {
    g.metres_per_unit = u->metres_per_unit;
    g.unit = u->name;
    std::snprintf(buf, sizeof buf, "leg length %.4g units: assuming %s (%.6g m per unit, leg %.2f m)", leg, u->name,
                  u->metres_per_unit, leg * u->metres_per_unit);
    g.reason = buf;
    return g;
  }
  std::snprintf(buf, sizeof buf, "leg length %.4g units fits no usual unit: assuming centimetres", leg);
  g.reason = buf;
  return g;
}

std::optional<LegUnit> unit_for_leg(double leg_units, std::span<const LegUnit> units) {
  for (const LegUnit& u : units)
    if (leg_units * u.metres_per_unit >= 0.6 && leg_units * u.metres_per_unit <= 1.2) return u;
  return std::nullopt;
}

}  // namespace keyrig::pipeline
