// keyrig/filter/foot_contact.hpp — when a foot stands on the floor: height and speed with
// hysteresis, per foot, offline (centred speed window) or causal (trailing window, frame by frame).
//
// A foot enters contact when it is within `enter_height_m` of the floor and slower than
// `enter_speed_mps`; it leaves when it rises above `exit_height_m` or moves faster than
// `exit_speed_mps` (exit thresholds ≥ enter thresholds, so the state does not flicker). A jump
// leaves the ground by itself: both feet rise above the exit height. Speed is the 3D distance
// travelled over `speed_window_s` divided by that time, which averages tracker jitter out.
// The causal detector enters on the horizontal (x, z) speed over a short trailing window instead
// (`stream_enter_window_s`, below `stream_enter_speed_mps`): a trailing 0.1 s window still holds
// the landing's fast frames and engaged 9–12 frames (at 120 fps) into a contact while the foot
// slid; the vertical speed of a landing foot is not skating. It leaves as offline (3D speed over
// `speed_window_s`), so noise on the short window does not release a planted foot.
// Positions in metres, keyrig frame (+Y up); heights measured along +Y from `floor_height_m`.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

struct FootContactParams {
  double enter_height_m = 0.05;   // default 5 cm above the floor
  double exit_height_m = 0.09;    // default 9 cm
  double enter_speed_mps = 0.35;  // default 0.35 m/s
  double exit_speed_mps = 0.7;    // default 0.7 m/s
  double speed_window_s = 0.1;    // default 0.1 s
  // Causal detector only (FootContactDetector): entry on horizontal speed over this trailing
  // window (at least the previous frame), default 0.025 s, below this speed, default 0.6 m/s.
  double stream_enter_window_s = 0.025;
  double stream_enter_speed_mps = 0.6;
  // Errors (InvalidArgument): non-positive values, exit thresholds below enter thresholds (the
  // stream entry speed too).
  [[nodiscard]] Status validate() const;
  // The heights and speeds multiplied by `factor` (windows kept): for a rig `factor` times the size
  // of the one they were tuned for.
  [[nodiscard]] FootContactParams scaled(double factor) const;
};

// The floor under one foot track: the 5th percentile of its heights (y), robust to a few
// glitches below the floor. 0 for an empty track.
double floor_height_of(std::span<const math::Vec3> track);

// Offline: contact flags for one foot track (`times_s` strictly increasing, same size), with
// the speed taken over a window centred on each frame.
std::vector<bool> detect_contacts(std::span<const math::Vec3> track, std::span<const double> times_s,
                                  const FootContactParams& params, double floor_height_m);

// Causal: one foot, frame by frame; enters on the horizontal speed over the short trailing
// window, leaves on the 3D speed over the trailing `speed_window_s`. Does not allocate after
// construction (the history is a fixed ring of kHistory samples).
class FootContactDetector {
 public:
  FootContactDetector(const FootContactParams& params, double floor_height_m);
  // Feeds the foot position at `time_s` (increasing) and returns whether it is in contact.
  bool update(double time_s, const math::Vec3& position);
  bool in_contact() const { return contact_; }
  // Moves the floor (metres, +Y), e.g. to a running estimate from the frames seen so far.
  void set_floor(double floor_height_m) { floor_ = floor_height_m; }

 private:
  double trailing_speed(double window_s, bool horizontal) const;

  static constexpr int kHistory = 64;
  FootContactParams params_;
  double floor_ = 0.0;
  std::array<double, kHistory> times_{};
  std::array<math::Vec3, kHistory> positions_{};
  int count_ = 0, head_ = 0;
  bool contact_ = false;
};

}  // namespace keyrig::filter
