// keyrig/skeleton/animation.hpp — keyframed joint animation (what glTF animations hold).
// Values are in each joint's parent frame (parent_from_joint components), metres, radians via
// unit quaternions. Times in seconds.
#pragma once

#include <string>
#include <vector>

#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::skeleton {

enum class ChannelPath { Translation, Rotation, Scale };
enum class Interpolation { Linear, Step, CubicSpline };

struct Channel {
  int joint = -1;  // Skeleton joint index
  ChannelPath path = ChannelPath::Rotation;
  Interpolation interpolation = Interpolation::Linear;
  std::vector<double> times_s;  // strictly increasing... (readers validate non-decreasing)
  // Per key: 3 numbers (T, S) or 4 (R, stored x, y, z, w). CubicSpline keys hold in-tangent,
  // value, out-tangent (glTF layout), i.e. 3× as many numbers.
  std::vector<double> values;
};

struct Animation {
  std::string name;
  std::vector<Channel> channels;
  double duration_s() const;
  // Sorted union of all channels' key times.
  std::vector<double> key_times() const;
};

// Writes the pose at time t_s (clamped to each channel's range) into out_pose: joints without
// a channel keep their value in `base` (normally the rest pose). Quaternions are interpolated
// by shortest-path slerp (glTF's rule for LINEAR rotation) and normalised.
void sample_animation(const Skeleton& skel, const Animation& anim, double t_s, const Pose& base,
                      Pose& out_pose);

}  // namespace keyrig::skeleton
