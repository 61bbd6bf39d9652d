#include "keyrig/filter/ground_placement.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace keyrig::filter {

Status GroundPlacementParams::validate() const {
  if (!(quantile >= 0.0 && quantile <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "quantile must be in [0, 1], got " + std::to_string(quantile),
                      "GroundPlacementParams");
  return Ok{};
}

double lowest_rest_foot_height(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs) {
  double lowest = std::numeric_limits<double>::quiet_NaN();
  for (const LegChain& l : legs) {
    const double y = math::translation_of(skel.rest_world()[static_cast<size_t>(l.foot)]).y();
    if (std::isfinite(y) && !(y >= lowest)) lowest = y;  // also replaces the initial NaN
  }
  return lowest;
}

std::vector<bool> foot_joints(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs) {
  std::vector<bool> feet(static_cast<size_t>(skel.joint_count()), false);
  for (const LegChain& l : legs) feet[static_cast<size_t>(l.foot)] = true;
  for (int j = 0; j < skel.joint_count(); ++j)  // parents first: whole subtrees
    if (skel.parent(j) >= 0 && feet[static_cast<size_t>(skel.parent(j))]) feet[static_cast<size_t>(j)] = true;
  return feet;
}

double standing_foot_height(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs,
                            std::optional<double> rest_sole_height_m) {
  const double lowest = lowest_rest_foot_height(skel, legs);
  if (std::isnan(lowest)) return lowest;
  return rest_sole_height_m ? lowest - *rest_sole_height_m : 0.0;
}

double ground_offset(const std::vector<std::vector<math::Vec3>>& tracks, double standing_height_m,
                     const GroundPlacementParams& params) {
  if (tracks.empty()) return 0.0;
  const size_t frames = tracks.front().size();
  std::vector<double> lowest;
  lowest.reserve(frames);
  for (size_t f = 0; f < frames; ++f) {
    double low = std::numeric_limits<double>::infinity();
    for (const auto& track : tracks) {
      assert(track.size() == frames);
      const double y = track[f].y();
      if (std::isfinite(y)) low = std::min(low, y);
    }
    if (std::isfinite(low)) lowest.push_back(low - standing_height_m);
  }
  if (lowest.empty() || !std::isfinite(standing_height_m)) return 0.0;
  const double q = std::clamp(params.quantile, 0.0, 1.0);
  const auto k = static_cast<size_t>(q * static_cast<double>(lowest.size() - 1));
  std::nth_element(lowest.begin(), lowest.begin() + static_cast<std::ptrdiff_t>(k), lowest.end());
  return -lowest[k];
}

std::vector<double> held_ground_offsets(const std::vector<std::vector<math::Vec3>>& tracks, double standing_height_m,
                                        std::span<const double> lift, double scale) {
  const size_t frames = tracks.empty() ? 0 : tracks.front().size();
  assert(lift.size() == frames);
  std::vector<double> offsets(frames, 0.0);
  double last = 0.0;
  size_t first = frames;  // the first frame with an offset of its own
  for (size_t f = 0; f < frames; ++f) {
    double low = std::numeric_limits<double>::infinity();
    for (const auto& track : tracks) {
      assert(track.size() == frames);
      if (std::isfinite(track[f].y())) low = std::min(low, track[f].y());
    }
    const double target = standing_height_m + scale * lift[f];
    if (std::isfinite(low) && std::isfinite(target)) {
      last = target - low;
      first = std::min(first, f);
    }
    offsets[f] = last;
  }
  if (first == frames) return {};
  std::fill(offsets.begin(), offsets.begin() + static_cast<std::ptrdiff_t>(first), offsets[first]);
  return offsets;
}

std::vector<double> ankle_lift(const keypoints::KeypointClip& clip, double min_confidence,
                               const GroundPlacementParams& params) {
  const int left = clip.find("left_ankle"), right = clip.find("right_ankle");
  if (left < 0 || right < 0) return {};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> lowest(static_cast<size_t>(clip.frame_count()), nan);
  std::vector<double> seen;
  for (int f = 0; f < clip.frame_count(); ++f) {
    double low = std::numeric_limits<double>::infinity();
    for (int p : {left, right})
      if (clip.conf(f, p) >= min_confidence && clip.position(f, p).allFinite()) low = std::min(low, clip.position(f, p).y());
    if (!std::isfinite(low)) continue;
    lowest[static_cast<size_t>(f)] = low;
    seen.push_back(low);
  }
  if (seen.empty()) return lowest;
  const double q = std::clamp(params.quantile, 0.0, 1.0);
  const auto k = static_cast<size_t>(q * static_cast<double>(seen.size() - 1));
  std::nth_element(seen.begin(), seen.begin() + static_cast<std::ptrdiff_t>(k), seen.end());
  for (double& y : lowest) y -= seen[k];  // NaN stays NaN
  return lowest;
}

math::Vec3 local_shift(const math::Mat4& world_from_parent, const math::Vec3& world_shift) {
  return world_from_parent.block<3, 3>(0, 0).inverse() * world_shift;
}

std::vector<int> joints_moved_by_root_offset(const skeleton::Skeleton& skel, int root, std::span<const int> translated) {
  auto moves_with_root = [&](int j) {
    for (int a = skel.parent(j); a >= 0; a = skel.parent(a))
      if (a == root || std::find(translated.begin(), translated.end(), a) != translated.end()) return true;
    return false;
  };
  std::vector<int> out{root};
  for (int j : translated)
    if (j != root && !moves_with_root(j)) out.push_back(j);
  return out;
}

math::Mat4 rest_world_from_parent(const skeleton::Skeleton& skel, int joint) {
  const int p = skel.parent(joint);
  return p >= 0 ? skel.rest_world()[static_cast<size_t>(p)] : skel.world_from_root_parent(joint);
}

}  // namespace keyrig::filter
