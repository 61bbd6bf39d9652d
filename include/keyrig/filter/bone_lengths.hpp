// keyrig/filter/bone_lengths.hpp — robust per-bone length estimates from a keypoint clip.
//
// For each (parent, child) point pair, the segment length |p_child − p_parent| (metres, any frame
// as long as it is one rigid frame per sample) is collected over the frames where both points are
// confident; lengths further than `mad_k` scaled MADs from the median are rejected as outliers
// (swaps, glitches), and the estimate is the `quantile` of the rest. The median (quantile 0.5)
// is right for noise that lengthens and shortens bones alike; a higher quantile is right for
// monocular input whose depth is compressed, where measured segments are never longer than the
// bone except by noise.
#pragma once

#include <utility>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::filter {

struct BoneLengthParams {
  // Points below this confidence do not count; [0, 1]. Default 0.5.
  double min_confidence = 0.5;
  // Outlier rejection: |l − median| > mad_k · 1.4826 · MAD is dropped; > 0. Default 3.
  double mad_k = 3.0;
  // Quantile of the kept lengths used as the estimate; [0, 1]. Default 0.5 (the median).
  double quantile = 0.5;
  // Threads calibrating bones in parallel (0: one per hardware thread); default 1. The result does
  // not depend on it.
  int threads = 1;
  // Errors (InvalidArgument): a value outside its range, threads negative.
  [[nodiscard]] Status validate() const;
};

struct BoneLengths {
  std::vector<std::pair<int, int>> bones;  // (parent point, child point), as given
  std::vector<double> length_m;            // per bone; NaN when no frame had both points confident
  std::vector<int> samples;                // per bone: lengths kept after outlier rejection
};

// Estimates every bone of `bones` over the whole clip. Point indices must be < point_count
// (asserted). Allocates; safe on any clip (non-finite positions are skipped).
BoneLengths calibrate_bone_lengths(const keypoints::KeypointClip& clip,
                                   const std::vector<std::pair<int, int>>& bones,
                                   const BoneLengthParams& params = {});

}  // namespace keyrig::filter
