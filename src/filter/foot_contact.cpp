#include "keyrig/filter/foot_contact.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace keyrig::filter {

Status FootContactParams::validate() const {
  if (!(enter_height_m > 0.0 && enter_speed_mps > 0.0 && speed_window_s > 0.0 && stream_enter_window_s > 0.0 &&
        stream_enter_speed_mps > 0.0))
    return make_error(ErrorCode::InvalidArgument, "foot contact thresholds must be positive", "FootContactParams");
  if (!(exit_height_m >= enter_height_m && exit_speed_mps >= enter_speed_mps && exit_speed_mps >= stream_enter_speed_mps))
    return make_error(ErrorCode::InvalidArgument, "foot contact exit thresholds must not be below the enter ones",
                      "FootContactParams");
  return Ok{};
}

FootContactParams FootContactParams::scaled(double factor) const {
  FootContactParams s = *this;
  for (double* v : {&s.enter_height_m, &s.exit_height_m, &s.enter_speed_mps, &s.exit_speed_mps,
                    &s.stream_enter_speed_mps})
    *v *= factor;
  return s;
}

double floor_height_of(std::span<const math::Vec3> track) {
  std::vector<double> h;
  for (const math::Vec3& p : track)
    if (p.allFinite()) h.push_back(p.y());
  if (h.empty()) return 0.0;
  const size_t k = static_cast<size_t>(0.05 * static_cast<double>(h.size() - 1));
  std::nth_element(h.begin(), h.begin() + static_cast<long>(k), h.end());
  return h[k];
}

namespace {

bool next_state(bool contact, double height, double speed, const FootContactParams& p) {
  if (contact) return !(height > p.exit_height_m || speed > p.exit_speed_mps);
  return height < p.enter_height_m && speed < p.enter_speed_mps;
}

}  // namespace

std::vector<bool> detect_contacts(std::span<const math::Vec3> track, std::span<const double> times_s,
                                  const FootContactParams& params, double floor_height_m) {
  assert(track.size() == times_s.size());
  const size_t n = track.size();
  std::vector<bool> out(n, false);
  bool contact = false;
  size_t a = 0, b = 0;  // window [a, b] around f, moved monotonically
  for (size_t f = 0; f < n; ++f) {
    const double half = 0.5 * params.speed_window_s;
    while (a < f && times_s[a] < times_s[f] - half) ++a;
    if (b < f) b = f;
    while (b + 1 < n && times_s[b + 1] <= times_s[f] + half) ++b;
    size_t lo = a, hi = b;
    if (lo == hi) {  // window shorter than one frame step: use the neighbours
      lo = f > 0 ? f - 1 : f;
      hi = f + 1 < n ? f + 1 : f;
    }
    const double dt = times_s[hi] - times_s[lo];
    const double speed = dt > 0.0 ? (track[hi] - track[lo]).norm() / dt : 0.0;
    contact = next_state(contact, track[f].y() - floor_height_m, speed, params);
    out[f] = contact;
  }
  return out;
}

FootContactDetector::FootContactDetector(const FootContactParams& params, double floor_height_m)
    : params_(params), floor_(floor_height_m) {}

// Speed over the trailing `window_s` ending at the newest sample (at least the previous frame);
// `horizontal`: x and z only.
double FootContactDetector::trailing_speed(double window_s, bool horizontal) const {
  const double now = times_[static_cast<size_t>(head_)];
  int oldest = head_;
  for (int k = 1; k < count_; ++k) {
    const int i = (head_ - k + kHistory) % kHistory;
    oldest = i;
    if (now - times_[static_cast<size_t>(i)] >= window_s) break;
  }
  const double dt = now - times_[static_cast<size_t>(oldest)];
  if (!(dt > 0.0)) return 0.0;
  math::Vec3 d = positions_[static_cast<size_t>(head_)] - positions_[static_cast<size_t>(oldest)];
  if (horizontal) d.y() = 0.0;
  return d.norm() / dt;
}

bool FootContactDetector::update(double time_s, const math::Vec3& position) {
  head_ = (head_ + 1) % kHistory;
  times_[static_cast<size_t>(head_)] = time_s;
  positions_[static_cast<size_t>(head_)] = position;
  count_ = std::min(count_ + 1, kHistory);
  const double height = position.y() - floor_;
  if (contact_) {
    contact_ = !(height > params_.exit_height_m || trailing_speed(params_.speed_window_s, false) > params_.exit_speed_mps);
  } else {
    contact_ = height < params_.enter_height_m &&
               trailing_speed(params_.stream_enter_window_s, true) < params_.stream_enter_speed_mps;
  }
  return contact_;
}

}  // namespace keyrig::filter
