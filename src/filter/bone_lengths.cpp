#include "keyrig/filter/bone_lengths.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace keyrig::filter {

namespace {

double quantile_of_sorted(const std::vector<double>& v, double q) {
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  const double t = pos - static_cast<double>(lo);
  return v[lo] * (1.0 - t) + v[hi] * t;
}

}  // namespace

Status BoneLengthParams::validate() const {
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "min_confidence must be in [0, 1]", "BoneLengthParams");
  if (!(mad_k > 0.0) || !std::isfinite(mad_k))
    return make_error(ErrorCode::InvalidArgument, "mad_k must be positive", "BoneLengthParams");
  if (!(quantile >= 0.0 && quantile <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "quantile must be in [0, 1]", "BoneLengthParams");
  return Ok{};
}

BoneLengths calibrate_bone_lengths(const keypoints::KeypointClip& clip,
                                   const std::vector<std::pair<int, int>>& bones,
                                   const BoneLengthParams& params) {
  BoneLengths out;
  out.bones = bones;
  std::vector<double> lengths, deviations;
  for (const auto& [a, b] : bones) {
    assert(a >= 0 && b >= 0 && a < clip.point_count() && b < clip.point_count());
    lengths.clear();
    for (int f = 0; f < clip.frame_count(); ++f) {
      if (clip.conf(f, a) < params.min_confidence || clip.conf(f, b) < params.min_confidence) continue;
      const double l = (clip.position(f, b) - clip.position(f, a)).norm();
      if (std::isfinite(l)) lengths.push_back(l);
    }
    if (lengths.empty()) {
      out.length_m.push_back(std::numeric_limits<double>::quiet_NaN());
      out.samples.push_back(0);
      continue;
    }
    std::sort(lengths.begin(), lengths.end());
    const double median = quantile_of_sorted(lengths, 0.5);
    deviations.clear();
    for (double l : lengths) deviations.push_back(std::abs(l - median));
    std::sort(deviations.begin(), deviations.end());
    const double mad = quantile_of_sorted(deviations, 0.5);
    const double limit = params.mad_k * 1.4826 * mad;
    std::erase_if(lengths, [&](double l) { return std::abs(l - median) > limit; });
    if (lengths.empty()) lengths.push_back(median);  // MAD 0 with outliers only: keep the median
    out.length_m.push_back(quantile_of_sorted(lengths, params.quantile));
    out.samples.push_back(static_cast<int>(lengths.size()));
  }
  return out;
}

}  // namespace keyrig::filter
