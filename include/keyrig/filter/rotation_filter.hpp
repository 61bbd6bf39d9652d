// keyrig/filter/rotation_filter.hpp — smoothing of solved joint rotations, with swing and twist
// filtered separately: twist (the turn about the bone's own axis) comes from the noisiest
// references (bend planes, shoulder lines), swing (where the bone points) from the best ones.
//
// Frames and units: rotations are local (parent_from_joint) unit quaternions of the joints
// listed, per frame; times in seconds; cut-offs in Hz; One Euro betas in Hz per rad/s.
// Decomposition, per joint j with rest local rotation R (rest_local(j).rotation) and rest bone
// axis a (the unit direction of tail_local(j) in j's own frame; +Y when the bone has no length):
// the rest-relative rotation r = R⁻¹ · q is split as r = swing · twist, twist = the rotation
// about a (the projection of r's vector part on a, normalised), swing = r · twist⁻¹ (its axis is
// perpendicular to a). Swing is filtered as a quaternion (4 components, sign-continuous, then
// normalised), twist as an unwrapped angle; the result is R · swing' · twist'.
// Why rest-relative: the split is singular where the swing is a half-turn. Split on q itself, a
// bone whose rest rotation is near a half-turn (legs hanging from a body bone pointing up, e.g.
// the Quaternius robot's UpperLeg.L, 170°) sits next to that singularity at rest, its twist angle
// sweeps hundreds of degrees over a few frames, and filtering swing and twist at different
// cut-offs swung the legs by up to 50°. Relative to rest, the singularity is where the bone
// points opposite to its rest direction, which a limb does not reach in ordinary motion; the
// split, and so the filter, then does not depend on how the rig's joint frames are chosen.
// Sign continuity: every input quaternion is flipped to the hemisphere of the previous frame's
// before decomposition, so q and −q (the same rotation) never average to garbage, and outputs
// are sign-continuous too (glTF players interpolate component-wise).
// Strength per bone: a joint's cut-offs are divided by its strength (2 = twice as smooth);
// strength 0 leaves the joint untouched.
#pragma once

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/filter/one_euro.hpp"
#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::filter {

struct RotationFilterParams {
  // Streaming (One Euro on each part; beta per rad/s of angular speed; lag compensation off, as
  // it would amplify the solve's noise). The keypoints are already smoothed in stream mode, so
  // swing is only lightly touched (every causal stage adds lag); twist gets more.
  OneEuroParams stream_swing{8.0, 2.0, 1.0, 0.0};
  OneEuroParams stream_twist{3.0, 2.0, 1.0, 0.0};
  // Streaming: the filtered twist turns at most this fast (degrees per second; default 720, two
  // turns a second, 24° a frame at 30 fps; +inf: no limit). A twist the references cannot pin
  // down (an elbow just past straight, a lifter's elbow plane that flips) jumps 60–180° in one
  // frame, and the One Euro filter, fast when the input is, passes most of it; a limb turns about
  // itself that fast only in a throw. Not divided by a bone's strength. The filtered twist then
  // takes the short way round to the raw one, and the One Euro speed estimate is capped at it too.
  double stream_max_twist_speed_dps = 720.0;
  // Offline (zero-phase Butterworth, filter/zero_phase.hpp).
  double offline_swing_hz = 6.0;
  double offline_twist_hz = 3.0;
  double default_strength = 1.0;                             // ≥ 0
  std::vector<std::pair<std::string, double>> strength;      // joint name → strength ≥ 0
  // Offline only: threads filtering joints in parallel (0: one per hardware thread); default 1.
  // The result does not depend on it.
  int threads = 1;

  double strength_of(const std::string& joint_name) const;
  // InvalidArgument naming the field (cut-offs finite > 0, strengths finite ≥ 0, threads ≥ 0,
  // twist speed > 0).
  [[nodiscard]] Status validate() const;
};

// The rest bone axis of `joint` used for the swing/twist split (unit, joint frame).
math::Vec3 bone_axis(const skeleton::Skeleton& skel, int joint);
// The rest local rotation (parent_from_joint) the split is taken relative to (unit).
math::Quat rest_rotation(const skeleton::Skeleton& skel, int joint);

// Swing-twist split about unit axis `axis` (both in the rotation's own frame): q = swing · twist.
struct SwingTwist {
  math::Quat swing;
  math::Quat twist;
};
SwingTwist swing_twist(const math::Quat& q, const math::Vec3& axis);

// Streaming rotation filter for a fixed list of joints; causal, no allocation per frame.
class RotationFilter {
 public:
  RotationFilter(const skeleton::Skeleton& skel, std::vector<int> joints, const RotationFilterParams& params = {});
  // Filters one frame in place: `rotations[k]` is joint joints[k]'s local rotation (size asserted).
  void filter(double t_s, std::span<math::Quat> rotations);
  void reset();

 private:
  struct State {
    math::Vec4 swing = math::Vec4::Zero(), dswing = math::Vec4::Zero();
    double twist = 0.0, dtwist = 0.0, raw_twist = 0.0;
    math::Quat previous = math::Quat::Identity();
    double t_s = 0.0;
    bool ready = false;
  };
  std::vector<int> joints_;
  std::vector<math::Vec3> axes_;
  std::vector<math::Quat> rest_;
  std::vector<double> strength_;
  RotationFilterParams params_;
  double max_twist_speed_radps_;  // params_.stream_max_twist_speed_dps in rad/s
  std::vector<State> state_;
};

// Offline, zero-phase: `rotations` is frame-major [frame * joints.size() + k], `times_s` one per
// frame. In place; outputs are unit and sign-continuous. Errors: params.validate(), and
// InvalidArgument when the sizes do not match.
Status smooth_rotations_zero_phase(const skeleton::Skeleton& skel, std::span<const int> joints,
                                   std::span<const double> times_s, std::vector<math::Quat>& rotations,
                                   const RotationFilterParams& params = {});

}  // namespace keyrig::filter
