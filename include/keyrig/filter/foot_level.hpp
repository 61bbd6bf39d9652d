// keyrig/filter/foot_level.hpp — a foot with no keypoints of its own (no heel or toe point: BVH
// and Human3.6M-17 clips end at the ankle) kept level instead of swinging with its shin.
//
// A foot the map does not drive keeps its rest rotation relative to its lower leg (or, for an IK
// -target foot, follows the lower leg rigidly: solve::attach_joints), so it pitches with the shin:
// in a stride the toes point down and the heel up by the shin's swing. On a rig with a long foot
// that puts the sole far through the floor (the Quaternius robot's 30 cm feet: 0.2–0.4 m below
// the foot joint on CMU 02_01). FootLeveller gives such a foot its rest-pose world orientation
// turned about world +Y by the lower leg's heading (the twist about +Y of the lower leg's world
// rotation relative to its rest): the foot points where the knee points and stays flat. Meant for
// feet that stand in the rest pose (the pipeline levels only those).
// Poses are parent_from_joint (metres, keyrig frame, +Y up).
#pragma once

#include <span>
#include <vector>

#include "keyrig/filter/foot_lock.hpp"
#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::filter {

// The rotation about world +Y in `q` (its twist about +Y); identity when `q` has none (a half
// turn about a horizontal axis).
math::Quat heading_of(const math::Quat& q);

// Sets, for each leg with `level[leg]` (sizes equal, asserted), the foot joint's local rotation
// as above; the foot's translation and every other joint are unchanged. World rotations are
// composed from the pose's local rotations (scales are uniform: skeleton.hpp), no FK matrices.
class FootLeveller {
 public:
  // Allocates here only.
  FootLeveller(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs, const std::vector<bool>& level);
  // `pose.local` has joint_count entries (asserted). No allocation; const, so one leveller can
  // serve several threads.
  void apply(skeleton::Pose& pose) const;
  bool empty() const { return legs_.empty(); }

 private:
  struct Chain {
    math::Quat above = math::Quat::Identity();  // rotation of the scene above the chain's root
    std::vector<int> joints;                    // root … joint
  };
  struct Leg {
    int foot = -1;
    Chain lower, parent;                         // to the lower leg; to the foot's parent (may be empty)
    math::Quat rest_lower_inverse, rest_foot;    // world rotations at rest
  };
  math::Quat world_rotation(const Chain& chain, const skeleton::Pose& pose) const;
  std::vector<Leg> legs_;
};

}  // namespace keyrig::filter
