// keyrig/filter/balance.hpp — which way is up, read from a subject who stands still.
//
// A subject standing still on straight legs keeps its centre of mass above its feet: gravity
// makes the direction from the feet to the centre of mass vertical. A camera pitched by θ turns
// that direction by θ, so it measures the pitch where the floor fit (filter/ground.hpp) cannot:
// feet that do not travel cover no area of the floor.
//
// The centre of mass is the segment model of de Leva (1996, "Adjustments to Zatsiorsky–Seluyanov's
// segment inertia parameters", male): mass fractions head 6.94 %, trunk 43.46 %, upper arm 2.71 %,
// forearm 1.62 %, hand 0.61 %, thigh 14.16 %, shank 4.33 %, foot 1.37 %; each segment's centre a
// fixed fraction along it. The support is where quiet standing keeps the centre of mass, between
// both feet: 44 % of the way from heel to toe where the layout has them, else the ankles moved
// forward by a twentieth of the leg (about 5 cm), forward being the hip line turned about the
// legs. Segments a frame lacks (points below `min_confidence`, non-finite) are left out of the
// sum; the trunk, thighs and shanks are required.
//
// Metres, keyrig frame (+Y up is what this estimates: the input may be tilted). Unit vectors.
#pragma once

#include <span>
#include <vector>

#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

struct BalanceParams {
  // The knee may bend by at most this much (radians, between thigh and shank) on both legs.
  double max_knee_bend_rad = 0.35;
  // Each leg (hip → ankle) must hang within this angle (radians) of the direction found.
  double max_leg_angle_rad = 0.35;
  // And the direction must lie within this angle (radians, below π/2) of the input's +Y: no camera is
  // tilted that far, and the legs a seated subject stretches out in front are straight and hang
  // along the direction from the feet to its centre of mass too.
  double max_tilt_rad = 0.6;
  double min_confidence = 0.5;
};

// Indices of the points the balance uses, found by the built-in layouts' names (-1: absent).
struct BalancePoints {
  int hip[2] = {-1, -1}, knee[2] = {-1, -1}, ankle[2] = {-1, -1};
  int heel[2] = {-1, -1}, toe[2] = {-1, -1};
  int shoulder[2] = {-1, -1}, elbow[2] = {-1, -1}, wrist[2] = {-1, -1};
  int ear[2] = {-1, -1};
  int head_top = -1, neck = -1, nose = -1;
  // Hips, knees, ankles and shoulders on both sides: the layout can show a balance.
  [[nodiscard]] bool usable() const;
};

// [0] left, [1] right. MediaPipe-33, Human3.6M-17, COCO-17, BODY_25 (and any clip that uses
// their names; the pipeline levels only the built-in layouts, which have a point tree).
BalancePoints balance_points(const std::vector<std::string>& names);

// The direction from the support to the centre of mass on one frame (`points`, `confidence`:
// the frame's points, indexed like the clip) when the frame shows straight legs hanging along it;
// else NaN. Whether the feet stand still is the caller's to check (it needs neighbouring frames).
math::Vec3 balance_direction(const BalancePoints& at, std::span<const math::Vec3> points,
                             std::span<const float> confidence, const BalanceParams& params = {});

// balance_direction of every frame of `clip`.
std::vector<math::Vec3> balance_directions(const keypoints::KeypointClip& clip, const BalanceParams& params = {});

}  // namespace keyrig::filter
