// BVH helpers shared by reader and writer: channel names, Euler angles, poses from a clip.
#include <cmath>

#include "bvh_internal.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::io {

const char* to_string(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::Xposition:
      return "Xposition";
    case BvhChannel::Yposition:
      return "Yposition";
    case BvhChannel::Zposition:
      return "Zposition";
    case BvhChannel::Xrotation:
      return "Xrotation";
    case BvhChannel::Yrotation:
      return "Yrotation";
    case BvhChannel::Zrotation:
      return "Zrotation";
  }
  return "?";
}

namespace bvh_detail {

int rotation_axis(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::Xrotation:
      return 0;
    case BvhChannel::Yrotation:
      return 1;
    case BvhChannel::Zrotation:
      return 2;
    default:
      return -1;
  }
}

int position_axis(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::Xposition:
      return 0;
    case BvhChannel::Yposition:
      return 1;
    case BvhChannel::Zposition:
      return 2;
    default:
      return -1;
  }
}

math::Quat axis_rotation(int axis, double angle_rad) {
  math::Vec3 a = math::Vec3::Zero();
  a[axis] = 1.0;
  return math::Quat(Eigen::AngleAxisd(angle_rad, a));
}

std::array<double, 3> intrinsic_euler_from_matrix(const math::Mat3& r, int i, int j, int k) {
  // Shoemake's Tait-Bryan extraction for R = R_i(a) R_j(b) R_k(c): with s = +1 for a cyclic
  // (i, j, k) and -1 otherwise, R(i,k) = s·sin b, and the first row/last column give a and c.
  // cos b is taken from the row (always ≥ 0), which is better conditioned than acos/asin.
  const bool cyclic = (j == (i + 1) % 3) && (k == (j + 1) % 3);
  const double s = cyclic ? 1.0 : -1.0;
  const double cos_b = std::hypot(r(i, i), r(i, j));
  const double b = std::atan2(s * r(i, k), cos_b);
  double a = 0.0;
  double c = 0.0;
  if (cos_b > 1e-9) {
    a = std::atan2(-s * r(j, k), r(k, k));
    c = std::atan2(-s * r(i, j), r(i, i));
  } else {
    // Gimbal lock: only a ± c is defined. Put it all in a (c = 0): R e_j = R_i(a) e_j, whose
    // j and k components are cos a and s·sin a.
    a = std::atan2(s * r(k, j), r(j, j));
  }
  return {a, b, c};
}

}  // namespace bvh_detail

std::vector<skeleton::Pose> bvh_frame_poses(const BvhClip& clip) {
  const skeleton::Pose rest = skeleton::rest_pose(clip.skeleton);
  std::vector<skeleton::Pose> poses(static_cast<std::size_t>(clip.frame_count), rest);
  for (const skeleton::Channel& ch : clip.animation.channels) {
    const auto joint = static_cast<std::size_t>(ch.joint);
    const std::size_t width = ch.path == skeleton::ChannelPath::Rotation ? 4 : 3;
    const std::size_t keys = ch.values.size() / width;
    for (std::size_t f = 0; f < poses.size() && f < keys; ++f) {
      const double* v = ch.values.data() + f * width;
      math::Transform& t = poses[f].local[joint];
      if (ch.path == skeleton::ChannelPath::Rotation) {
        t.rotation = math::quat_from_xyzw(v[0], v[1], v[2], v[3]);
      } else if (ch.path == skeleton::ChannelPath::Translation) {
        t.translation = math::Vec3(v[0], v[1], v[2]);
      } else {
        t.scale = math::Vec3(v[0], v[1], v[2]);
      }
    }
  }
  return poses;
}

keypoints::KeypointClip bvh_to_keypoints(const BvhClip& clip) {
  keypoints::KeypointClip out;
  out.layout = "custom";
  out.names = clip.skeleton.names();
  out.fps = clip.fps();
  out.source = clip.path;
  const std::vector<skeleton::Pose> poses = bvh_frame_poses(clip);
  const auto n = static_cast<std::size_t>(clip.skeleton.joint_count());
  out.times_s.reserve(poses.size());
  out.positions.reserve(poses.size() * n);
  std::vector<math::Mat4> world(n);
  for (std::size_t f = 0; f < poses.size(); ++f) {
    out.times_s.push_back(static_cast<double>(f) * clip.frame_time_s);
    skeleton::compute_world(clip.skeleton, poses[f].local, world);
    for (const math::Mat4& m : world) out.positions.push_back(math::translation_of(m));
  }
  out.confidence.assign(out.positions.size(), 1.0f);
  return out;
}

}  // namespace keyrig::io
