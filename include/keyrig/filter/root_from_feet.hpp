// keyrig/filter/root_from_feet.hpp — root motion for keypoints that have none.
//
// MediaPipe's world landmarks are centred between the hips and root-relative pose lifters
// (video2bvh's Human3.6M-17) keep the pelvis in one place, so a subject who walks walks on the
// spot and its standing foot slides backwards under it. RootFromFeet moves every point of a frame
// along the floor by the step that keeps the standing foot where it was. Per frame, each foot
// point (ankles, heels, toes) moves by Δ relative to the body's centre (pelvis, mid_hip or the
// hips' midpoint) since the previous frame; a point counts by how near it is to the lowest one's
// height above the floor (stance_band_m) and by how still it would stand in the world if the body
// kept its last velocity (speed_sigma_mps; a swing foot comes down to the stance foot's height
// while still moving fast), and the body moves by −(weighted mean Δ) across the floor (x, z),
// smoothed over smoothing_s: in early stance the heel or ankle decides, in late stance the toe.
// The floor may slope in the tracker's frame (a camera pitched by θ sees it tilted by θ, and a
// walk along it rises by tan θ per metre): its slope is the regression of the still foot points'
// rise on their run (every point weighted by its stillness alone, so that the heel rising at the
// end of a stance is offset by the other foot landing), shrunk towards level (slope_prior_m2_s),
// and each step rises along it; the floor fit after this stage then sees the tilted floor and
// levels it (filter/ground.hpp). While
// the lowest foot point is more than flight_height_m above the floor (the running 5th percentile
// of the lowest foot point's height) the body keeps its last velocity, fading with coast_time_s. Speeds are shrunk
// smoothly near min_speed_mps (slower steps are taken as tracker noise, so a subject who stands
// still does not drift). The motion accumulates: there is no correction of drift. Metres, keyrig
// frame (+Y up), seconds. Causal, frame by frame (streams); allocates per frame only while the
// floor's running quantile grows (filter/running_quantile.hpp).
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/filter/running_quantile.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::filter {

struct RootFromFeetParams {
  // A foot point this far above the lowest one no longer counts as standing (metres; default 0.03).
  double stance_band_m = 0.03;
  // A foot point counts less the faster it would move in the world if the body kept its last
  // velocity: weight exp(−½ (speed / speed_sigma_mps)²) (metres per second; default 0.5). A swing
  // foot comes down to the stance foot's height at 3–4 m/s.
  double speed_sigma_mps = 0.5;
  // The lowest foot point this far above the floor: both feet are off it (metres; default 0.15).
  double flight_height_m = 0.15;
  // Off the floor the body's last velocity fades with this time constant (seconds; default 0.3).
  double coast_time_s = 0.3;
  // The body's velocity from the feet is smoothed with this time constant (seconds; default
  // 0.1): a step's velocity is smooth, the tracker's noise is not.
  double smoothing_s = 0.1;
  // Speeds well below this are taken as tracker noise: the body moves by its velocity × s² / (s²
  // + this²), s the speed of the velocity averaged over gate_time_s (metres per second, default
  // 0.15; seconds, default 0.3). Noise averages out over that time, a walk does not.
  double min_speed_mps = 0.15;
  double gate_time_s = 0.3;
  // The floor's slope is shrunk towards level as if this much walking had shown it level (Σ
  // gated speed² × time over the steps, m²/s; default 0.25, a quarter of a second at 1 m/s). The
  // slope is capped at tan 0.6 (the floor fit's largest tilt, filter::GroundParams).
  double slope_prior_m2_s = 0.25;
  // Points below this confidence do not count.
  double min_confidence = 0.5;
  // Errors (InvalidArgument): a non-positive band, speed sigma, flight height, coast time,
  // smoothing, gate time or slope prior, a negative min_speed_mps, a confidence outside [0, 1].
  [[nodiscard]] Status validate() const;
};

// How a source holds its body centre (FixedRootWatch), which decides what RootFromFeet adds.
enum class HeldCentre : unsigned char {
  None,    // the source moves its root itself: no new motion (the offset so far stays)
  Across,  // held in place across the floor (x, z), its height its own: steps along the floor
  Full,    // held in 3D (MediaPipe's hips, root-relative lifters): the height comes from the feet too
};

// Whether a source has no root motion of its own, causally, frame by frame on the input as the
// source gives it (before cleaning, depth repair and levelling, which move the centre): whether
// its body centre (its `pelvis` or `mid_hip` point, else the midpoint of `left_hip` and
// `right_hip`) has stayed within
// `tolerance_m` of where it was first seen, across the floor (x, z), up to and including this
// frame. Once it has moved, it stays false. True while the centre has not been seen; false from
// the start when the names have no centre. held(): Full while its height has stayed within the
// tolerance too (once it moved, Across for as long as it stays fixed across).
class FixedRootWatch {
 public:
  explicit FixedRootWatch(const std::vector<std::string>& point_names, double tolerance_m = 0.01,
                          double min_confidence = 0.5);
  bool observe(std::span<const math::Vec3> points, std::span<const float> confidence);
  bool fixed() const { return fixed_; }
  HeldCentre held() const { return !fixed_ ? HeldCentre::None : height_fixed_ ? HeldCentre::Full : HeldCentre::Across; }

 private:
  std::vector<int> centre_;
  double tolerance_m_, min_confidence_;
  bool have_first_ = false, fixed_ = true, height_fixed_ = true;
  math::Vec3 first_ = math::Vec3::Zero();
};

// FixedRootWatch over every frame of `clip`: how the source holds its centre over the whole clip.
HeldCentre watch_held_centre(const keypoints::KeypointClip& clip, double min_confidence = 0.5);

class RootFromFeet {
 public:
  // Finds each side's foot points by name (left_/right_ ankle, heel, foot_index). The floor's
  // quantile holds at most `memory_frames` values (0: unbounded; RunningQuantile). Allocates.
  RootFromFeet(const std::vector<std::string>& point_names, RootFromFeetParams params = {},
               std::size_t memory_frames = 0);
  // Both sides have foot points (else push leaves frames alone).
  bool usable() const { return has_left_ && has_right_; }
  // One frame, `dt_s` after the previous one (> 0; the first frame's is unused): adds the motion
  // so far to every finite point, in place. `points` and `confidence` have one entry per point name.
  // `held` (FixedRootWatch::held): None, a source that moves its root itself: the offset so far is
  // added, no new motion; Across: steps along the floor; Full: steps along the floor, and the
  // height set so that the lowest foot point stays at the height it had on the floor (above the
  // sloped floor through the centre; held while no foot point is seen), so that a squat goes down
  // and a walk's pelvis bobs (without it the feet rise in a squat and the floor fit reads the
  // rise as a tilt). `depth_gain` (> 0): the foot points' motion along keyrig Z (a monocular
  // tracker's camera depth, filter/depth_repair.hpp) is multiplied by it, so that a walk towards
  // the camera is measured with the depth the repair will give it (filter/depth_gain.hpp; the
  // depth scale in Scale mode), not with the tracker's compressed one.
  void push(double dt_s, std::span<math::Vec3> points, std::span<const float> confidence,
            HeldCentre held = HeldCentre::Across, double depth_gain = 1.0);
  // The offset added to the last frame pushed (metres; it rises along the floor's slope, and with
  // HeldCentre::Full follows the feet's height).
  math::Vec3 offset() const { return offset_ + math::Vec3(0.0, height_, 0.0); }
  // The floor's slope so far: its rise per metre along x and along z (z after the depth gain).
  const Eigen::Vector2d& floor_slope() const { return slope_; }
  // Uses `slope` from now on instead of estimating it (add_root_from_feet: from a first pass).
  void set_floor_slope(const Eigen::Vector2d& slope) {
    slope_ = slope;
    slope_fixed_ = true;
  }
  // The distance the body was moved so far (metres, summed per frame).
  double travelled_m() const { return travelled_m_; }

 private:
  RootFromFeetParams params_;
  std::size_t memory_frames_ = 0;
  std::vector<int> feet_;  // foot points, both sides
  bool has_left_ = false, has_right_ = false;
  std::vector<int> centre_;           // the body centre's points (relative to it, when seen)
  bool had_centre_ = false;
  bool had_full_ = false;             // the last frame was held in 3D (heights relative to the centre)
  std::vector<math::Vec3> previous_;  // each foot point in the previous frame, from the centre
  std::vector<bool> seen_;            // ... and whether it was confident there
  math::Vec3 offset_ = math::Vec3::Zero();  // the steps (along the floor)
  double height_ = 0.0;                      // HeldCentre::Full: the height from the feet
  double height_reference_ = 0.0;            // ... the lowest foot point's height it keeps
  bool have_height_reference_ = false;
  math::Vec3 velocity_ = math::Vec3::Zero();  // the body's, last frame (metres per second)
  math::Vec3 slow_velocity_ = math::Vec3::Zero();  // averaged over gate_time_s
  math::Vec3 still_velocity_ = math::Vec3::Zero();  // −Δ of the still foot points, smoothed (3D)
  Eigen::Matrix2d run_run_ = Eigen::Matrix2d::Zero();  // the slope's normal equations
  Eigen::Vector2d run_rise_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d slope_ = Eigen::Vector2d::Zero();
  bool slope_fixed_ = false;
  RunningQuantile floor_;
  double travelled_m_ = 0.0;
};

// The whole clip in place, frame by frame (times from clip.times_s), held as `held` says (how the
// source holds its centre: FixedRootWatch over the clip as given; pose_clip watches the frames
// before their cleaning), or as FixedRootWatch says over all of `clip` itself when empty; offline
// the verdict is the whole clip's (a source whose centre moves at all moves it itself; a stream
// decides frame by frame). `always`: at least Across. Offline, it also looks ahead: a first pass
// over the whole clip estimates the floor's slope, which the steps then use from the first frame
// (a stream's slope starts level). `depth_gain` as push. Returns the distance moved
// (RootFromFeet::travelled_m; 0 when nothing is added). Errors: params.validate().
Result<double> add_root_from_feet(keypoints::KeypointClip& clip, const RootFromFeetParams& params = {},
                                  bool always = false, double depth_gain = 1.0,
                                  std::optional<HeldCentre> held = std::nullopt);

}  // namespace keyrig::filter
