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
  struct Unit {
    const char* name;
    double mpu;
  };
  constexpr Unit kUnits[] = {{"m", 1.0}, {"CMU units", 0.0254 / 0.45}, {"inches", 0.0254}, {"cm", 0.01}, {"mm", 0.001}};
  char buf[160];
  for (const Unit& u : kUnits) {
    const double metres = leg * u.mpu;
    if (metres >= 0.6 && metres <= 1.2) {
      g.metres_per_unit = u.mpu;
      g.unit = u.name;
      std::snprintf(buf, sizeof buf, "leg length %.4g units: assuming %s (%.6g m per unit, leg %.2f m)", leg, u.name,
                    u.mpu, metres);
      g.reason = buf;
      return g;
    }
  }
  std::snprintf(buf, sizeof buf, "leg length %.4g units fits no usual unit: assuming centimetres", leg);
  g.reason = buf;
  return g;
}

}  // namespace keyrig::pipeline
