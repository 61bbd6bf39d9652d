// keyrig/filter/zero_phase.hpp — offline, zero-phase low-pass for whole clips: a 2nd-order
// Butterworth run forward and then backward (filtfilt), so the result has no delay.
//
// Units: cut-offs in Hz, sample rate in Hz (frames per second), times in seconds; positions in
// keyrig's internal frame (metres, +Y up), filtered per coordinate (any fixed frame works).
// Running the filter twice squares its magnitude response: the combined response is 4th-order,
// −6 dB (×0.5) at the cut-off, with no phase shift.
// Sample rate: the clip's real rate, 1 / median(times_s[f+1] − times_s[f]) (keypoints::sample_fps), not the
// file's nominal fps. The filter assumes uniform steps; for the small timing jitter of real
// recordings that is accurate enough (docs/filtering.md).
// Cut-offs at or above 0.45 × fps are clamped to 0.45 × fps (the digital design stops working at
// Nyquist).
// Edges: the signal is extended at each end by its odd reflection (2·x₀ − x_k, as scipy's
// filtfilt), over max(3, 3·fps/cutoff) samples (at most n − 1), and the filter starts in its
// steady state for the first extended sample, so ends neither droop to zero nor ring.
// Confidence: samples below `min_confidence` are bridged by linear interpolation between the
// neighbouring confident samples (held at the ends) before filtering, so missing points are
// never smoothed in as zeros; their confidence is left as it was. A point with no confident
// sample is left untouched.
#pragma once

#include <span>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/body_parts.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"

namespace keyrig::filter {

// Cut-off per body part (Hz). Defaults: 4 Hz, 5 Hz for hands and feet (flicks and foot strikes).
// Biomechanics often uses 6 Hz for markers (Winter); on our measurements (docs/filtering.md) 4–5 Hz
// gave the lowest MPJPE on 30 fps input and the same on 120 fps, with far less jitter.
struct ZeroPhaseParams {
  double torso_hz = 4.0;
  double head_hz = 4.0;
  double arm_hz = 4.0;
  double hand_hz = 5.0;
  double leg_hz = 4.0;
  double foot_hz = 5.0;
  double min_confidence = 0.5;  // samples below are bridged, [0, 1]
  // Threads filtering points in parallel (0: one per hardware thread); default 1. The result
  // does not depend on it.
  int threads = 1;

  double cutoff_hz(keypoints::BodyPart part) const;
  // InvalidArgument naming the field: a cut-off not finite and > 0, min_confidence outside [0, 1],
  // threads negative.
  [[nodiscard]] Status validate() const;
};

// Zero-phase low-pass of one uniformly sampled signal, in place. No-op for fewer than 2 samples.
// Allocates scratch of about n + 2·pad samples.
void filtfilt_lowpass(std::span<double> signal, double cutoff_hz, double fps);
// The same with caller-owned scratch, reused from call to call (no allocation once it has grown
// to n + 2·pad samples).
void filtfilt_lowpass(std::span<double> signal, double cutoff_hz, double fps, std::vector<double>& scratch);

// Filters every point of the clip in place with its body part's cut-off, at keypoints::sample_fps(times).
// Errors: those of params.validate().
Status smooth_clip_zero_phase(keypoints::KeypointClip& clip, const ZeroPhaseParams& params = {});

}  // namespace keyrig::filter
