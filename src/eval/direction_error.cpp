#include "keyrig/eval/direction_error.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "keyrig/core/result.hpp"
#include "keyrig/math/conventions.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Mean of a plan point slot; false when a point is below the confidence threshold.
bool slot_point(const solve::SolvePlan& plan, const solve::SolvePlan::PointSlot& s,
                const keypoints::KeypointClip& clip, int frame, double min_confidence,
                math::Vec3& out) {
  out = math::Vec3::Zero();
  for (int i = s.begin; i < s.begin + s.count; ++i) {
    const int p = plan.point_indices[static_cast<size_t>(i)];
    if (clip.conf(frame, p) < min_confidence) return false;
    out += clip.position(frame, p);
  }
  out /= static_cast<double>(s.count);
  return true;
}

}  // namespace

DirectionErrors direction_errors(const skeleton::Skeleton& skel, const solve::SolvePlan& plan,
                                 const keypoints::KeypointClip& clip,
                                 std::span<const skeleton::Pose> poses, double min_confidence) {
  assert((clip.point_count() == plan.point_count) && "clip and plan differ in point count");
  assert((static_cast<int>(poses.size()) == clip.frame_count()) && "one pose per keypoint frame");
  assert((static_cast<int>(plan.joints.size()) == skel.joint_count()) &&
         "plan compiled for another skeleton");
  DirectionErrors out;
  for (int j = 0; j < skel.joint_count(); ++j) {
    const auto& pj = plan.joints[static_cast<size_t>(j)];
    for (int r = pj.ref_begin; r < pj.ref_begin + pj.ref_count; ++r) {
      if (plan.refs[static_cast<size_t>(r)].bend) continue;
      out.refs.push_back(r);
      out.joints.push_back(j);
      out.labels.push_back(plan.refs[static_cast<size_t>(r)].label);
    }
  }
  out.frame_count = clip.frame_count();
  out.error_deg.assign(static_cast<size_t>(out.frame_count) * out.refs.size(), kNaN);
  std::vector<math::Mat4> world(static_cast<size_t>(skel.joint_count()));
  for (int f = 0; f < out.frame_count; ++f) {
    const auto& pose = poses[static_cast<size_t>(f)];
    assert((static_cast<int>(pose.local.size()) == skel.joint_count()) && "pose size");
    skeleton::compute_world(skel, pose.local, world);
    for (size_t k = 0; k < out.refs.size(); ++k) {
      const auto& ref = plan.refs[static_cast<size_t>(out.refs[k])];
      math::Vec3 from, to;
      if (!slot_point(plan, ref.from, clip, f, min_confidence, from) ||
          !slot_point(plan, ref.to, clip, f, min_confidence, to))
        continue;
      const math::Vec3 target = to - from;
      // The world linear part may carry a uniform scale (e.g. a scene node above the root);
      // only the direction matters.
      const math::Mat3 linear = world[static_cast<size_t>(out.joints[k])].topLeftCorner<3, 3>();
      const math::Vec3 rig = linear * ref.rest_dir_local;
      if (target.norm() < 1e-12 || rig.norm() < 1e-12) continue;
      const double c = std::clamp(rig.normalized().dot(target.normalized()), -1.0, 1.0);
      // atan2 of |cross| and dot is accurate near 0°, where acos is not.
      const double s = rig.normalized().cross(target.normalized()).norm();
      out.error_deg[static_cast<size_t>(f) * out.refs.size() + k] =
          math::deg_from_rad(std::atan2(s, c));
    }
  }
  return out;
}

Summary summarize(std::span<const double> values) {
  std::vector<double> v;
  v.reserve(values.size());
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  Summary s;
  s.count = static_cast<long>(v.size());
  if (v.empty()) {
    s.mean = s.median = s.p95 = s.max = kNaN;
    return s;
  }
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  // Linear interpolation between order statistics (numpy's default percentile).
  auto pct = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<size_t>(std::floor(pos));
    const size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  s.median = pct(0.5);
  s.p95 = pct(0.95);
  s.max = v.back();
  return s;
}

}  // namespace keyrig::eval
