#include "keyrig/eval/step_response.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

namespace keyrig::eval {

namespace {

// First (interpolated) frame at or after `from` where the normalised output reaches `level`.
std::optional<double> crossing(std::span<const double> y, int from, double level) {
  for (size_t f = static_cast<size_t>(from); f < y.size(); ++f) {
    if (y[f] < level) continue;
    const double prev = y[f - 1];
    if (prev >= level) return static_cast<double>(f) - 1.0;  // already there
    return static_cast<double>(f) - 1.0 + (level - prev) / (y[f] - prev);
  }
  return std::nullopt;
}

}  // namespace

Result<StepResponse> step_response(std::span<const double> response, int step_frame, double before, double after) {
  if (!(std::abs(after - before) > 0.0) || !std::isfinite(after - before))
    return make_error(ErrorCode::InvalidArgument, "step_response: the step must be non-zero and finite");
  if (step_frame < 1 || static_cast<size_t>(step_frame) >= response.size())
    return make_error(ErrorCode::InvalidArgument, "step_response: step_frame outside the response");
  std::vector<double> y(response.size());
  for (size_t f = 0; f < y.size(); ++f) y[f] = (response[f] - before) / (after - before);
  const auto half = crossing(y, step_frame, 0.5);
  const auto lo = crossing(y, step_frame, 0.1);
  const auto hi = crossing(y, step_frame, 0.9);
  if (!half || !lo || !hi)
    return make_error(ErrorCode::InvalidArgument, "step_response: the output never reaches 90 % of the step");
  StepResponse r;
  r.delay_frames = *half - (static_cast<double>(step_frame) - 0.5);
  r.rise_frames = *hi - *lo;
  const double peak = *std::max_element(y.begin() + step_frame, y.end());
  r.overshoot = std::max(0.0, peak - 1.0);
  return r;
}

}  // namespace keyrig::eval
