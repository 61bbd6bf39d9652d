// keyrig/filter/outliers.hpp — outliers and gaps in keypoint tracks: left/right swaps repaired,
// teleporting points gated, missing points filled (short gaps interpolated, long gaps held and
// blended back).
//
// Frames and units: points in keyrig's internal frame (metres, +Y up); times in seconds; speeds
// in m/s. A sample is *missing* when its confidence is below `min_confidence`.
//
// Per frame, causally (OutlierFilter; clean_outliers runs the same pass over a clip):
//  1. prediction: each point's last accepted position, carried along by the body's motion since
//     then (the mean frame-to-frame displacement of the points present in both frames), so a
//     held wrist moves with a walking body instead of staying behind in the world;
//  2. swaps: for every mirror pair (keypoints::mirror_pairs) with both points present, the pair is
//     exchanged (positions and confidences) when the swapped assignment is closer to the
//     predictions: d_swap < swap_ratio · d_keep and d_keep − d_swap > swap_margin_m, with
//     d = |l − pred_l| + |r − pred_r|; when only one of the pair is present, the same test on that
//     point alone moves it to the other slot. The first frame of a clip is taken as correctly sided;
//  3. velocity gate: a present point farther than max_speed_mps · Δt + gate_margin_m from its
//     prediction (Δt since it was last accepted) is marked missing (confidence 0). The allowance
//     grows while a point stays gated, so a point that really moved is re-acquired;
//  4. (streaming, hold_gaps) a missing point is held at its prediction with confidence
//     held_confidence; when it comes back after m missing frames it is blended from the held
//     track to its measurement over min(m, blend_s·fps) frames (linear weights).
// clean_outliers (offline) replaces step 4 by fill_gaps after the pass: gaps of up to short_gap_s
// between two present samples are linearly interpolated (confidence filled_confidence); longer
// gaps, and gaps at the clip's ends, hold the last (or, at the start, the first) present sample
// carried by the body's motion (held_confidence) and blend back as in step 4.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

struct OutlierParams {
  double min_confidence = 0.5;   // below: missing, [0, 1]
  bool repair_swaps = true;      // step 2 on/off
  double swap_ratio = 0.5;       // (0, 1]
  double swap_margin_m = 0.03;   // metres, ≥ 0
  bool gate = true;              // step 3 on/off
  double max_speed_mps = 8.0;    // fastest believable point speed (a punch's fist), > 0
  double gate_margin_m = 0.1;    // allowance for tracker noise (metres), ≥ 0
  double short_gap_s = 0.25;     // longest gap interpolated offline (seconds), ≥ 0
  double blend_s = 0.2;          // blend back after a hold (seconds), ≥ 0
  float filled_confidence = 0.75f;  // confidence of interpolated samples, [0, 1]
  float held_confidence = 0.5f;     // confidence of held samples, [0, 1]

  [[nodiscard]] Status validate() const;  // InvalidArgument naming the field
};

struct OutlierReport {
  int swaps_repaired = 0;  // pair-frames exchanged
  int gated = 0;           // samples rejected by the velocity gate
  int filled = 0;          // samples interpolated (offline short gaps)
  int held = 0;            // samples held (long gaps, or every gap when streaming)
  OutlierReport& operator+=(const OutlierReport& o);
};

// Streaming outlier handling for one subject; causal. Allocates only in the constructor.
class OutlierFilter {
 public:
  OutlierFilter(const std::vector<std::string>& point_names, const OutlierParams& params, bool hold_gaps);

  // Processes one frame in place (steps 1–4). `points` and `confidence` have one entry per point
  // name (asserted); `t_s` increases from call to call.
  void process(double t_s, std::span<math::Vec3> points, std::span<float> confidence);

  const OutlierReport& report() const { return report_; }
  void reset();

 private:
  struct Track {
    math::Vec3 last = math::Vec3::Zero();  // last accepted measurement
    double last_t_s = 0.0;
    math::Vec3 body_at_last = math::Vec3::Zero();
    bool ready = false;
    int missing = 0;        // frames missing since last accepted
    int blend_left = 0, blend_total = 0;
    math::Vec3 hold_from = math::Vec3::Zero(), body_at_hold = math::Vec3::Zero();
  };
  OutlierParams params_;
  bool hold_gaps_;
  std::vector<std::pair<int, int>> pairs_;
  std::vector<Track> tracks_;
  std::vector<math::Vec3> previous_;      // previous frame's accepted points
  std::vector<bool> previous_valid_;
  std::vector<math::Vec3> prediction_;
  std::vector<bool> valid_;
  math::Vec3 body_ = math::Vec3::Zero();  // cumulative body displacement
  double previous_t_s_ = 0.0;
  bool started_ = false;
  OutlierReport report_;
};

// Offline gap filling (see the header comment), in place. Errors: params.validate().
Result<OutlierReport> fill_gaps(keypoints::KeypointClip& clip, const OutlierParams& params);

// The offline outlier pass: OutlierFilter without holding (steps 1–3) over the clip, then
// fill_gaps. In place. Errors: params.validate().
Result<OutlierReport> clean_outliers(keypoints::KeypointClip& clip, const OutlierParams& params);

}  // namespace keyrig::filter
