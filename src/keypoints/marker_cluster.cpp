#include "keyrig/keypoints/marker_cluster.hpp"

#include <set>

namespace keyrig::keypoints {

bool has_marker_clusters(const JointMap& map) {
  for (const auto& jm : map.joints)
    if (!jm.cluster.empty()) return true;
  return false;
}

Result<JointMap> expand_marker_clusters(const JointMap& map, const KeypointClip& clip, double min_confidence) {
  if (!has_marker_clusters(map)) return map;
  const int cal = map.calibration_frame;
  if (cal < 0 || cal >= clip.frame_count())
    return make_error(ErrorCode::Format,
                      "calibration_frame " + std::to_string(cal) + " is outside the clip (frames 0 to " +
                          std::to_string(clip.frame_count() - 1) + ")",
                      map.source);
  JointMap out = map;
  for (auto& jm : out.joints) {
    if (jm.cluster.empty()) continue;
    const std::string what = "cluster of joint '" + jm.joint + "'";
    if (jm.cluster.size() < 3)
      return make_error(ErrorCode::Format, what + " has " + std::to_string(jm.cluster.size()) +
                                               " markers; a cluster needs at least 3",
                        map.source);
    std::set<std::string> names(jm.cluster.begin(), jm.cluster.end());
    if (names.size() != jm.cluster.size())
      return make_error(ErrorCode::Format, what + " names a marker twice", map.source);
    std::vector<math::Vec3> rest;
    for (const auto& m : jm.cluster) {
      const int p = clip.find(m);
      if (p < 0)
        return make_error(ErrorCode::NotFound, what + " uses marker '" + m + "' but the keypoints have no such point",
                          map.source);
      if (clip.conf(cal, p) < min_confidence)
        return make_error(ErrorCode::Format,
                          what + ": marker '" + m + "' is not seen at calibration frame " + std::to_string(cal) +
                              "; choose another calibration_frame",
                          map.source);
      rest.push_back(clip.position(cal, p));
    }
    struct Pair {
      size_t i, j;
      math::Vec3 d;
    };
    std::vector<Pair> pairs;
    double mean_sq = 0.0;
    for (size_t i = 0; i < rest.size(); ++i)
      for (size_t j = i + 1; j < rest.size(); ++j) {
        const math::Vec3 d = rest[j] - rest[i];
        if (d.norm() < 1e-9) continue;  // coincident markers say nothing about direction
        pairs.push_back({i, j, d});
        mean_sq += d.squaredNorm();
      }
    if (pairs.empty())
      return make_error(ErrorCode::Format, what + ": all markers are at the same place at calibration frame " +
                                               std::to_string(cal),
                        map.source);
    mean_sq /= static_cast<double>(pairs.size());
    for (const Pair& pr : pairs) {
      Reference r;
      r.rig.kind = RigVector::Kind::Direction;
      r.rig.direction = pr.d;
      r.points.from.mean_of = {jm.cluster[pr.i]};
      r.points.to.mean_of = {jm.cluster[pr.j]};
      r.weight = pr.d.squaredNorm() / mean_sq;
      jm.refs.push_back(std::move(r));
    }
    jm.cluster.clear();
  }
  return out;
}

}  // namespace keyrig::keypoints
