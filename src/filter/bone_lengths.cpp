#include "keyrig/filter/bone_lengths.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "keyrig/core/parallel.hpp"

namespace keyrig::filter {

namespace {

// The q-quantile (linear interpolation between order statistics, as of a sorted copy) of `v`,
// reordering `v`: the same value as sorting and interpolating, found with nth_element.
double quantile_of(std::vector<double>& v, double q) {
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  const double t = pos - static_cast<double>(lo);
  const auto lo_it = v.begin() + static_cast<std::ptrdiff_t>(lo);
  std::nth_element(v.begin(), lo_it, v.end());
  const double v_lo = *lo_it;
  const double v_hi = hi == lo ? v_lo : *std::min_element(lo_it + 1, v.end());
  return v_lo * (1.0 - t) + v_hi * t;
}

}  // namespace

Status BoneLengthParams::validate() const {
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "min_confidence must be in [0, 1]", "BoneLengthParams");
  if (!(mad_k > 0.0) || !std::isfinite(mad_k))
    return make_error(ErrorCode::InvalidArgument, "mad_k must be positive", "BoneLengthParams");
  if (!(quantile >= 0.0 && quantile <= 1.0))
    return make_error(ErrorCode::InvalidArgument, "quantile must be in [0, 1]", "BoneLengthParams");
  if (threads < 0) return make_error(ErrorCode::InvalidArgument, "threads must be >= 0", "BoneLengthParams");
  return Ok{};
}

BoneLengths calibrate_bone_lengths(const keypoints::KeypointClip& clip,
                                   const std::vector<std::pair<int, int>>& bones,
                                   const BoneLengthParams& params) {
  BoneLengths out;
  out.bones = bones;
  out.length_m.assign(bones.size(), std::numeric_limits<double>::quiet_NaN());
  out.samples.assign(bones.size(), 0);
  // Bones are independent: each range of bones is calibrated with its own scratch.
  parallel_for(bones.size(), params.threads, [&](size_t begin, size_t end) {
    std::vector<double> lengths, deviations;
    for (size_t i = begin; i < end; ++i) {
      const auto [a, b] = bones[i];
      assert(a >= 0 && b >= 0 && a < clip.point_count() && b < clip.point_count());
      lengths.clear();
      for (int f = 0; f < clip.frame_count(); ++f) {
        if (clip.conf(f, a) < params.min_confidence || clip.conf(f, b) < params.min_confidence) continue;
        const double l = (clip.position(f, b) - clip.position(f, a)).norm();
        if (std::isfinite(l)) lengths.push_back(l);
      }
      if (lengths.empty()) continue;  // NaN, 0 samples
      const double median = quantile_of(lengths, 0.5);
      deviations.clear();
      for (double l : lengths) deviations.push_back(std::abs(l - median));
      const double mad = quantile_of(deviations, 0.5);
      const double limit = params.mad_k * 1.4826 * mad;
      std::erase_if(lengths, [&](double l) { return std::abs(l - median) > limit; });
      if (lengths.empty()) lengths.push_back(median);  // MAD 0 with outliers only: keep the median
      out.samples[i] = static_cast<int>(lengths.size());
      out.length_m[i] = quantile_of(lengths, params.quantile);
    }
  });
  return out;
}

}  // namespace keyrig::filter
