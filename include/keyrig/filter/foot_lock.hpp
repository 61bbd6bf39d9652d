// keyrig/filter/foot_lock.hpp — keeps a foot where it landed while it is in contact, by two-bone
// IK on its leg (solve/two_bone_ik.hpp), and lets it go smoothly after contact ends.
//
// During contact the foot joint's world position is held at the position it had on the first
// contact frame; the upper and lower leg rotate (knee on the leg's current bend plane) and the
// foot keeps its world orientation. After release, the remaining offset to the locked position
// fades out over `release_frames` frames (smoothstep), so the foot does not pop. A target out of
// reach is approached as far as the leg allows (straight leg); the foot then rises with the body,
// which is how jumps leave the ground.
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

struct FootLockParams {
  FootContactParams contact;
  int release_frames = 6;  // frames over which a released foot returns to its solved position
  [[nodiscard]] Status validate() const;
};

// Frame-by-frame lock: feed each frame's pose and each leg's contact flag (from a
// FootContactDetector, or from detect_contacts offline). `pose` is edited in place (the legs'
// upper, lower and foot local rotations; a detached foot's local translation). Allocates only in
// the constructor.
class FootLocker {
 public:
  FootLocker(const skeleton::Skeleton& skel, std::vector<LegChain> legs, int release_frames);
  // `contact` has one flag per leg (asserted); reuse it between frames to avoid allocating.
  void apply(const std::vector<bool>& contact, skeleton::Pose& pose);
  // Foot world positions of the last pose given to apply, before locking (per leg).
  const std::vector<math::Vec3>& solved_feet() const { return solved_feet_; }

 private:
  struct LegState {
    bool locked = false;
    math::Vec3 target = math::Vec3::Zero();
    math::Vec3 release_offset = math::Vec3::Zero();
    int release_left = 0;
  };
  const skeleton::Skeleton* skel_;
  std::vector<LegChain> legs_;
  int release_frames_;
  std::vector<LegState> state_;
  std::vector<math::Mat4> world_;
  std::vector<math::Vec3> solved_feet_;
};

struct FootLockReport {
  std::vector<std::vector<bool>> contact;  // per leg, per frame
};

// Offline: foot tracks from FK, contacts per leg (detect_contacts, floor per foot =
// floor_height_of its track), then FootLocker over the frames. `poses` edited in place.
// Errors: those of params.validate(); InvalidArgument when times and poses differ in size.
Result<FootLockReport> lock_feet(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs,
                                 std::span<const double> times_s, std::vector<skeleton::Pose>& poses,
                                 const FootLockParams& params = {});

}  // namespace keyrig::filter
