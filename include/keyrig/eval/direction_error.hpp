// keyrig/eval/direction_error.hpp — how well a posed rig follows its keypoints, per map
// reference: the angle between the rig's world direction of each reference and the keypoints'
// direction for it.
//
// For every Points reference of a compiled solve::SolvePlan (bones "A -> B", hip and shoulder
// lines, facing directions; Bend references are left out), the rig's direction is
// world rotation of the joint × Ref::rest_dir_local, and the keypoint direction is
// mean(points `to`) − mean(points `from`). Both in keyrig's world frame (metres, +Y up); the
// angle is in degrees, in [0, 180]. Scale-free, so it compares rigs and subjects of any size.
// A sample is NaN when a point involved has confidence below `min_confidence` or the keypoint
// direction has zero length.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"
#include "keyrig/solve/solve.hpp"

namespace keyrig::eval {

struct DirectionErrors {
  std::vector<int> refs;            // indices into plan.refs (the Points references), in plan order
  std::vector<int> joints;          // the joint each reference orients
  std::vector<std::string> labels;  // plan.refs[...].label
  int frame_count = 0;
  std::vector<double> error_deg;  // [frame * refs.size() + k]; NaN when not measurable
  double at(int frame, int k) const {
    return error_deg[static_cast<size_t>(frame) * refs.size() + static_cast<size_t>(k)];
  }
};

// Preconditions (asserted): clip.point_count() == plan.point_count, poses.size() ==
// clip.frame_count(), every pose has skel.joint_count() transforms, plan compiled for `skel`.
// Allocates the result only.
DirectionErrors direction_errors(const skeleton::Skeleton& skel, const solve::SolvePlan& plan,
                                 const keypoints::KeypointClip& clip,
                                 std::span<const skeleton::Pose> poses,
                                 double min_confidence = 0.5);

// Order statistics of the finite values (NaNs are ignored); all NaN with count 0 when none.
struct Summary {
  double mean = 0.0, median = 0.0, p95 = 0.0, max = 0.0;
  long count = 0;
};
Summary summarize(std::span<const double> values);

}  // namespace keyrig::eval
