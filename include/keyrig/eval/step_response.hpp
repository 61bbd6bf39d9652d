// keyrig/eval/step_response.hpp — how a filter follows a step: delay (frames to half-way),
// rise time and overshoot, from the filter's output along the step's direction.
//
// Units: `response` is one value per frame (any unit, e.g. metres along the step), sampled at the
// clip's frames; results are in frames and as a fraction of the step. The step goes from
// `before` to `after` between frames step_frame − 1 and step_frame (the input is `before` up to
// step_frame − 1 and `after` from step_frame on).
#pragma once

#include <span>

#include "keyrig/core/result.hpp"

namespace keyrig::eval {

struct StepResponse {
  // Frames from the step to the output's half-way crossing (linear interpolation between frames),
  // counted so that the input itself has 0 (its crossing is midway between step_frame − 1 and
  // step_frame) and a pure k-frame delay has k — the same scale as lag_frames.
  double delay_frames = 0.0;
  double rise_frames = 0.0;  // frames from the 10 % to the 90 % crossing
  double overshoot = 0.0;    // max(0, largest normalised output − 1) after the step (0.2 = 20 %)
};

// Errors: InvalidArgument when before == after, step_frame is not inside (0, size), or the output
// never reaches 90 % of the step.
Result<StepResponse> step_response(std::span<const double> response, int step_frame, double before, double after);

}  // namespace keyrig::eval
