// keyrig/filter/foot_lock.hpp — keeps a foot where it landed while it is in contact, by two-bone
// IK on its leg (solve/two_bone_ik.hpp), and lets it go smoothly after contact ends.
//
// During contact the foot joint's world position is held at the position it had on the first
// contact frame, except its height when the leg's floor is known (FootLocker::set_floor; lock_feet
// and the stream give it): contact begins anywhere within the entry height above the floor (up to
// 5 cm, 10 cm on a rig twice a person's size), so the held height eases onto the floor over the
// first frames of the contact (the same smoothstep and rate limit as the release fade); the upper
// and lower leg rotate (knee on the leg's current bend plane) and the
// foot keeps its world orientation. After release, the remaining offset to the locked position
// fades out over `release_frames` frames or more (smoothstep, longer for a larger offset: at most
// `max_release_step_m` added per frame), so the foot does not pop; and its distance from the hip
// is the one the knee's bend asks for: the solved leg's bend less the gap the lock left, closing by
// at most `max_release_bend_step_rad` a frame, so that a leg held straight does not fold in a few
// frames. A contact that begins during a release holds the solved foot (the knee takes the solved
// bend at once). A target out of
// the straight leg's reach is lifted straight up (+Y) onto it, keeping its horizontal place (the
// heel rising at push-off; when even that is out of reach, the straight leg points at it); the
// foot then rises with the body, which is how jumps leave the ground.
// Poses are parent_from_joint (metres, keyrig frame); FK from the skeleton.
#pragma once

#include <span>
#include <vector>

#include "keyrig/filter/foot_contact.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::filter {

struct LegChain {
  int upper = -1, lower = -1, foot = -1;  // joints: hip (upper leg), knee (lower leg), ankle (foot)
  // The foot is not below the lower leg (an IK target, keypoints::detached_leg_bones) but moves
  // with it rigidly: the lock moves its origin with the lower leg (local translation) too.
  bool foot_detached = false;
};

// Both legs of a humanoid (left, right) when upper leg, lower leg and foot were all found, the
// lower leg a child of the upper leg and the foot a child of the lower leg or detached from it
// (neither below the upper leg nor above it). Else empty.
std::vector<LegChain> humanoid_legs(const skeleton::Skeleton& skel, const keypoints::HumanoidMatch& match);

// Mean rest length of the legs, hip → knee → foot joint (metres); 0 without legs.
double leg_length(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs);

struct FootLockParams {
  // Defaults tuned for a human-sized leg; see for_rig.
  FootContactParams contact;
  int release_frames = 6;  // at least this many frames for a released foot to return to its solved position
  // Default 0.5 m/s: the fade after release adds at most this speed to the foot's way back to its
  // solved place (a longer fade for a larger offset, so the foot does not pop); 0 = always
  // release_frames. With max_release_bend_speed_dps the foot's distance from the hip is the knee
  // bend's instead, so its speed towards the hip follows that limit.
  double max_release_speed_mps = 0.5;
  // Default 150°/s: after release the knee follows the solved leg's bend less the gap the lock
  // left, the gap closing at most this fast; 0 = the foot's position fade alone. For a foot that
  // is not a child of the lower leg (an IK target) the bend is that of the hip-knee-foot triangle.
  double max_release_bend_speed_dps = 150.0;
  [[nodiscard]] Status validate() const;
  // The defaults for a rig: the contact thresholds scaled by leg_length / kReferenceLegLengthM when
  // the rig's legs are longer than that (the retargeted motion is scaled with the rig: the
  // Quaternius robot, leg 1.54 m, lifts and moves its feet about twice as far as a person, and with
  // the human thresholds its lock found contact on 50 of 686 foot-frames of CMU 02_01). Shorter
  // legs keep them (they were tuned on CesiumMan, leg 0.54 m).
  static FootLockParams for_rig(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs);
};
inline constexpr double kReferenceLegLengthM = 0.8;  // hip → ankle of an adult

// Frame-by-frame lock: feed each frame's pose and each leg's contact flag (from a
// FootContactDetector, or from detect_contacts offline). `pose` is edited in place (the legs'
// upper, lower and foot local rotations; a detached foot's local translation). Allocates only in
// the constructor.
class FootLocker {
 public:
  // `max_release_step_m`: the most the release fade may add to the foot's step per frame (metres;
  // lock_feet passes max_release_speed_mps × the frame time); `max_release_bend_step_rad` the most
  // it may add to the knee's bend per frame (radians; max_release_bend_speed_dps × the frame
  // time). 0 = no such limit (fade over release_frames).
  FootLocker(const skeleton::Skeleton& skel, std::vector<LegChain> legs, int release_frames,
             double max_release_step_m = 0.0, double max_release_bend_step_rad = 0.0);
  // `contact` has one flag per leg (asserted); reuse it between frames to avoid allocating.
  void apply(const std::vector<bool>& contact, skeleton::Pose& pose);
  // The height (+Y, metres) a locked foot joint settles to on leg `leg`: lock_feet and the stream
  // give both legs lowest_floor of their foot joints' floors (floor_height_of each track offline;
  // a running estimate of it in a stream). Until it is set, or while it is NaN, a locked foot
  // keeps its held height. May change between frames: each change is taken up by a fade of its
  // own (at most max_release_step_m per frame), never a jump.
  void set_floor(size_t leg, double floor_height_m);
  // Foot world positions of the last pose given to apply, before locking (per leg).
  const std::vector<math::Vec3>& solved_feet() const { return solved_feet_; }

 private:
  // A smoothstep fade over frames + 1 steps: each advance() returns the eased progress of the
  // next frame, S(1/(n+1)), S(2/(n+1)), …, S(1) = 1, where the fade ends.
  struct Fade {
    int frames = 0, step = 0;
    bool active = false;
    void start(int n) { frames = n, step = 0, active = true; }
    double advance();
  };
  struct LegState {
    bool locked = false;
    math::Vec3 target = math::Vec3::Zero();  // where the lock began, its height settling on the floor
    Fade settle;                              // the held height from settle_from onto settle_to
    double settle_from = 0.0, settle_to = 0.0;
    math::Vec3 applied = math::Vec3::Zero();  // the target actually given to the IK last frame
    double applied_bend = 0.0;                // the knee's bend (radians) that target asks for
    Fade release;                             // the offset below fading out after release
    math::Vec3 release_offset = math::Vec3::Zero();
    double release_gap = 0.0;                 // after release: the solved leg's bend − the knee's (radians)
    bool bend_catching = false;
    // The solved leg's bend plane normal on the last frame it was bent by at least asin
    // kBendKnownSin, in the upper leg's frame (the IK's hint for a nearly straight leg).
    math::Vec3 bend_normal_in_upper = math::Vec3::Zero();
    bool bend_known = false;
  };
  static constexpr double kBendKnownSin = 0.34;  // sin 20°
  static constexpr double kHintOffsetM = 0.01;   // the IK offset over which the kept plane takes over
  int fade_frames(double distance_m) const;  // frames of a fade over this distance (release_frames or more)

  const skeleton::Skeleton* skel_;
  std::vector<LegChain> legs_;
  int release_frames_;
  double max_release_step_m_ = 0.0;
  double max_release_bend_step_rad_ = 0.0;
  std::vector<LegState> state_;
  std::vector<double> floors_;  // per leg, NaN = not known
  std::vector<math::Mat4> world_;
  std::vector<math::Vec3> solved_feet_;
};

// The lowest finite value of `floors` (one per leg), NaN when none is finite: the floor both feet
// are held on.
double lowest_floor(std::span<const double> floors);

struct FootLockReport {
  std::vector<std::vector<bool>> contact;  // per leg, per frame
};

// Offline: foot tracks from FK, contacts per leg (detect_contacts, floor per foot =
// floor_height_of its track), then FootLocker over the frames, locked feet settling on the lower
// of the two floors. `poses` edited in place.
// Errors: those of params.validate(); InvalidArgument when times and poses differ in size.
Result<FootLockReport> lock_feet(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs,
                                 std::span<const double> times_s, std::vector<skeleton::Pose>& poses,
                                 const FootLockParams& params = {});

}  // namespace keyrig::filter
