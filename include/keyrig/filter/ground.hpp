// keyrig/filter/ground.hpp — the floor under a keypoint clip, and the gravity prior that levels it.
//
// A camera that is tilted (or a lifter that guesses the camera pitch wrong) makes the whole body
// lean: the floor the feet stand on is not horizontal. estimate_ground fits a plane to the foot
// points of the frames where a foot stands still (the lowest foot point of the frame, slower than
// `max_speed_mps`), fitted again on the points near the first plane. Each foot point has its own
// height (ankle markers sit differently), so only their travel defines the tilt; slopes are shrunk towards
// level (a gravity prior, `prior_m`) so that only directions the feet actually cover are tilted.
// Level, or, where the subject stands still on straight legs (filter/balance.hpp), the tilt its
// balance shows: the direction from its feet to its centre of mass is vertical.
// level_ground rotates the clip about a horizontal axis so that the plane's normal becomes +Y,
// and moves it so that the plane is at y = 0. Metres, keyrig frame (+Y up).
#pragma once

#include <span>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

struct GroundParams {
  // A foot point counts as standing when it moves slower than this (m/s, over ±2 frames).
  double max_speed_mps = 0.2;
  // Plane fit inliers: within this distance of the plane (metres) on the second pass.
  double inlier_m = 0.03;
  // Ridge prior on the slopes (metres): directions the standing feet cover much less than this
  // stay level. Default 0.03 m.
  double prior_m = 0.03;
  // Directions the standing feet cover less than this (metres: the standard deviation of their
  // positions along it, each foot point about its own mean) are not read from them at all: that
  // spread is jitter, not travel (2.3 cm in depth on a standing subject with 1 cm tracker noise,
  // docs/feet-and-depth.md). Default 0.05 m.
  double coverage_m = 0.05;
  // Tilts larger than this are not believed (the clip is only moved to the floor). Radians.
  double max_tilt_rad = 0.6;
  // Points below this confidence do not count.
  double min_confidence = 0.5;
  [[nodiscard]] Status validate() const;
};

struct Ground {
  math::Vec3 normal = math::Vec3::UnitY();  // unit, pointing up (keyrig frame)
  double height_m = 0.0;                    // plane: normal · x = height_m
  int samples = 0;                          // foot points the fit used
  bool tilt_fitted = false;                 // false: too few samples or tilt not believed; normal = +Y
  int balance_frames = 0;                   // standing frames whose balance the prior took (0: fallback_up)
  math::Vec3 balance_up = math::Vec3::UnitY();  // the prior's up direction (unit): theirs, else fallback_up
};

// Fits the floor under the given foot points (indices into the clip, e.g. ankles, heels, toes).
// `balance`: empty, or per frame of `clip` the direction from the feet to the centre of mass
// (filter::balance_directions; NaN where the frame shows none; one per frame, asserted, else
// ignored); the slopes are shrunk towards the median tilt of those frames where every foot point
// seen stands still, when there are at least 10 (else towards level), itself shrunk towards level
// by its standard error. `fallback_up`: the prior's up direction when those frames are too few
// (unit, +Y default: level; a stream passes the balance_up of its last fit that had them, so that
// a squat does not undo what the standing frames before it showed).
Ground estimate_ground(const keypoints::KeypointClip& clip, const std::vector<int>& foot_points,
                       const GroundParams& params = {}, std::span<const math::Vec3> balance = {},
                       const math::Vec3& fallback_up = math::Vec3::UnitY());

// The rotation (about the horizontal axis normal × Y) and shift that put `ground` at y = 0, +Y up.
math::Transform level_transform(const Ground& ground);

// Applies level_transform(ground) to every point of every frame (a copy).
keypoints::KeypointClip level_ground(const keypoints::KeypointClip& clip, const Ground& ground);
// The same, in place.
void level_ground_in_place(keypoints::KeypointClip& clip, const Ground& ground);

// The foot points of a built-in layout: ankles, heels and toes where it has them.
std::vector<int> layout_foot_points(const keypoints::KeypointClip& clip);

}  // namespace keyrig::filter
