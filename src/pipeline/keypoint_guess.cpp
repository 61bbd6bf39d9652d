#include "keyrig/pipeline/keypoint_guess.hpp"

#include "keyrig/pipeline/bvh_units.hpp"

#include <algorithm>
#include <cstdio>
#include <vector>

namespace keyrig::pipeline {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

KeypointFrameGuess guess_keypoint_frame(const keypoints::KeypointClip& raw) {
  KeypointFrameGuess g;
  auto idx = [&](const char* side, const char* part) { return raw.find(std::string(side) + part); };
  const int lh = idx("left_", "hip"), rh = idx("right_", "hip"), ls = idx("left_", "shoulder"),
            rs = idx("right_", "shoulder");
  auto ok = [&](int f, int p) { return p >= 0 && raw.conf(f, p) > 0.5f; };
  // Units: each side's thigh + shin.
  double leg = 0.0;
  int sides = 0;
  for (const char* side : {"left_", "right_"}) {
    const int h = idx(side, "hip"), k = idx(side, "knee"), a = idx(side, "ankle");
    std::vector<double> lengths;
    for (int f = 0; f < raw.frame_count(); ++f)
      if (ok(f, h) && ok(f, k) && ok(f, a))
        lengths.push_back((raw.position(f, k) - raw.position(f, h)).norm() +
                          (raw.position(f, a) - raw.position(f, k)).norm());
    if (lengths.empty()) continue;
    leg += median(std::move(lengths));
    ++sides;
  }
  char buf[192];
  if (sides == 0) {
    g.units_reason = "no confident hip, knee and ankle points to measure a leg: assuming metres";
  } else {
    leg /= sides;
    if (const auto u = unit_for_leg(leg, kMetricLegUnits)) {
      g.metres_per_unit = u->metres_per_unit;
      std::snprintf(buf, sizeof buf, "leg (hip to knee to ankle) %.4g units: assuming %s (leg %.2f m)", leg, u->name,
                    leg * u->metres_per_unit);
    } else {
      std::snprintf(buf, sizeof buf, "leg (hip to knee to ankle) %.4g units fits no usual unit: assuming metres", leg);
    }
    g.units_reason = buf;
  }
  // Up: hips' midpoint → shoulders' midpoint.
  math::Vec3 sum = math::Vec3::Zero();
  int n = 0;
  for (int f = 0; f < raw.frame_count(); ++f) {
    if (!(ok(f, lh) && ok(f, rh) && ok(f, ls) && ok(f, rs))) continue;
    const math::Vec3 d = 0.5 * (raw.position(f, ls) + raw.position(f, rs) - raw.position(f, lh) - raw.position(f, rh));
    if (d.norm() > 1e-12) sum += d.normalized(), ++n;
  }
  if (n == 0 || sum.norm() < 1e-9) {
    g.up_reason = "no confident hip and shoulder points to find the spine: assuming +y up";
    return g;
  }
  const math::Vec3 spine = sum.normalized();
  g.up_from_data = spine.y() > 0.5 || spine.z() > 0.5;
  if (spine.z() > 0.5 && spine.z() > spine.y()) g.up = "+z";
  std::snprintf(buf, sizeof buf, "the spine (hips to shoulders, mean over %d frames) runs along (%.2f %.2f %.2f): %s",
                n, spine.x(), spine.y(), spine.z(),
                g.up == "+z" ? "reading as +z up" : g.up_from_data ? "reading as +y up" : "along neither +Y nor +Z, assuming +y up");
  g.up_reason = buf;
  return g;
}

}  // namespace keyrig::pipeline
