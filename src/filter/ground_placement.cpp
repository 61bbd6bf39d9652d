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

namespace {

// The lowest finite height of the tracks at frame f (+inf when none).
double lowest_track(const std::vector<std::vector<math::Vec3>>& tracks, size_t f) {
  double low = std::numeric_limits<double>::infinity();
  for (const auto& track : tracks) {
    assert(track.size() == tracks.front().size());
    if (std::isfinite(track[f].y())) low = std::min(low, track[f].y());
  }
  return low;
}

// The `q` quantile (clamped to [0, 1]) of non-empty `values`, reordering them.
double low_quantile(std::vector<double>& values, double q) {
  const auto k = static_cast<size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

}  // namespace

double ground_offset(const std::vector<std::vector<math::Vec3>>& tracks, double standing_height_m,
                     const GroundPlacementParams& params) {
  if (tracks.empty()) return 0.0;
  const size_t frames = tracks.front().size();
  std::vector<double> lowest;
  lowest.reserve(frames);
  for (size_t f = 0; f < frames; ++f)
    if (const double low = lowest_track(tracks, f); std::isfinite(low)) lowest.push_back(low - standing_height_m);
  if (lowest.empty() || !std::isfinite(standing_height_m)) return 0.0;
  return -low_quantile(lowest, params.quantile);
}

std::vector<double> held_ground_offsets(const std::vector<std::vector<math::Vec3>>& tracks, double standing_height_m,
                                        std::span<const double> lift, double scale) {
  const size_t frames = tracks.empty() ? 0 : tracks.front().size();
  assert(lift.size() == frames);
  std::vector<double> offsets(frames, 0.0);
  double last = 0.0;
  size_t first = frames;  // the first frame with an offset of its own
  for (size_t f = 0; f < frames; ++f) {
    const double low = lowest_track(tracks, f), target = standing_height_m + scale * lift[f];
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

std::array<int, 2> ankle_points(const std::vector<std::string>& names) {
  auto find = [&](const char* name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  };
  return {find("left_ankle"), find("right_ankle")};
}

double lowest_ankle(std::span<const math::Vec3> points, std::span<const float> confidence, std::array<int, 2> ankles,
                    double min_confidence) {
  double low = std::numeric_limits<double>::infinity();
  for (int a : ankles) {
    if (a < 0) continue;
    const size_t i = static_cast<size_t>(a);
    if (confidence[i] >= min_confidence && points[i].allFinite()) low = std::min(low, points[i].y());
  }
  return std::isfinite(low) ? low : std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> ankle_lift(const keypoints::KeypointClip& clip, double min_confidence,
                               const GroundPlacementParams& params) {
  const std::array<int, 2> ankles = ankle_points(clip.names);
  if (ankles[0] < 0 || ankles[1] < 0) return {};
  const size_t n = static_cast<size_t>(clip.point_count());
  std::vector<double> lowest(static_cast<size_t>(clip.frame_count()));
  std::vector<double> seen;
  for (size_t f = 0; f < lowest.size(); ++f) {
    lowest[f] = lowest_ankle(std::span<const math::Vec3>(clip.positions).subspan(f * n, n),
                             std::span<const float>(clip.confidence).subspan(f * n, n), ankles, min_confidence);
    if (!std::isnan(lowest[f])) seen.push_back(lowest[f]);
  }
  if (seen.empty()) return lowest;
  const double standing = low_quantile(seen, params.quantile);
  for (double& y : lowest) y -= standing;  // NaN stays NaN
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
