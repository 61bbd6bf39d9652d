#include "keyrig/demo/synthetic_rig.hpp"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/skeleton/pose.hpp"

namespace keyrig::demo {

namespace {

using math::Quat;
using math::Vec3;

struct Builder {
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Vec3> world;  // rest origins

  int add(const std::string& name, int parent, const Vec3& p) {
    names.push_back(name);
    parents.push_back(parent);
    world.push_back(p);
    return static_cast<int>(names.size()) - 1;
  }
  // A chain of `count` joints from `parent`, each `step` further, bending by `bend` (a small
  // rotation applied to the step after each joint). Returns the last joint.
  int chain(const std::string& prefix, int parent, int count, Vec3 step, const Quat& bend) {
    int j = parent;
    for (int i = 0; i < count; ++i) {
      j = add(prefix + std::to_string(i), j, world[static_cast<size_t>(j)] + step);
      step = bend * step;
    }
    return j;
  }
};

// A deterministic, joint-dependent unit axis (golden-angle spiral on the sphere).
Vec3 axis_of(int j) {
  const double z = 1.0 - 2.0 * std::fmod(0.5 + 0.618033988749895 * j, 1.0);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = 2.399963229728653 * j;
  return Vec3(r * std::cos(phi), z, r * std::sin(phi)).normalized();
}

// The tree: body, optional fingers/toes, marker joints, tail and an optional extra leaf.
Builder build_structure(bool fingers, bool toes, int tail, bool extra_leaf) {
  const Quat bend_fwd(Eigen::AngleAxisd(0.15, Vec3::UnitX()));
  const Quat bend_side(Eigen::AngleAxisd(0.15, Vec3::UnitZ()));
  Builder b;
  const int hips = b.add("hips", -1, Vec3(0, 1.0, 0));
  const int chest = b.add("chest", hips, Vec3(0, 1.4, 0.02));
  b.add("head", chest, Vec3(0, 1.65, 0.04));
  int hands[2], feet[2];
  for (int s = 0; s < 2; ++s) {
    const double x = s == 0 ? 1.0 : -1.0;  // left at +X
    const std::string side = s == 0 ? "left_" : "right_";
    hands[s] = b.chain(side + "arm", chest, 3, Vec3(x * 0.25, -0.02, 0), s == 0 ? bend_side : bend_side.conjugate());
    feet[s] = b.chain(side + "leg", hips, 3, Vec3(x * 0.1, -0.4, 0.02), bend_fwd.conjugate());
  }
  auto digits = [&](const int* ends, const std::string& kind, double dx, const Vec3& dir) {
    for (int s = 0; s < 2; ++s)
      for (int d = 0; d < 5; ++d) {
        const Vec3 spread = Quat(Eigen::AngleAxisd(0.2 * (d - 2), Vec3::UnitY())) * Vec3(s == 0 ? dx : -dx, dir.y(), dir.z());
        b.chain((s == 0 ? "left_" : "right_") + kind + std::to_string(d) + "_", ends[s], 2, spread, bend_fwd);
      }
  };
  if (fingers) digits(hands, "finger", 0.03, Vec3(0, 0, 0.005));
  if (toes) digits(feet, "toe", 0.005, Vec3(0, -0.005, 0.03));
  if (tail > 0) b.chain("tail", hips, tail, Vec3(0, -0.02, -0.08), bend_side);
  if (extra_leaf) b.add("hips_end", hips, Vec3(0, 0.9, -0.05));
  // Markers: a joint whose only child has children of its own gets a second, sideways leaf child
  // (a roll/helper bone, or a mocap marker on the segment), so that its twist is observable.
  const size_t structural = b.names.size();
  std::vector<int> child_count(structural, 0), only_child(structural, -1);
  for (size_t j = 0; j < structural; ++j)
    if (b.parents[j] >= 0) {
      ++child_count[static_cast<size_t>(b.parents[j])];
      only_child[static_cast<size_t>(b.parents[j])] = static_cast<int>(j);
    }
  for (size_t j = 0; j < structural; ++j) {
    if (child_count[j] != 1 || child_count[static_cast<size_t>(only_child[j])] == 0) continue;
    const Vec3 bone = b.world[static_cast<size_t>(only_child[j])] - b.world[j];
    Vec3 side = bone.cross(std::abs(bone.normalized().y()) < 0.9 ? Vec3::UnitY() : Vec3::UnitX()).normalized();
    b.add(b.names[j] + "_marker", static_cast<int>(j), b.world[j] + 0.05 * side);
  }
  return b;
}

// The layout with exactly `joint_count` joints: fingers and toes when they fit, then the tail
// and the extra leaf fill the remainder.
Builder build_layout(int joint_count) {
  const auto size_of = [](const Builder& b) { return static_cast<int>(b.names.size()); };
  const bool fingers = size_of(build_structure(true, false, 0, false)) <= joint_count;
  const bool toes = fingers && size_of(build_structure(true, true, 0, false)) <= joint_count;
  for (int tail = 0; tail <= joint_count; ++tail)
    for (bool leaf : {false, true}) {
      Builder b = build_structure(fingers, toes, tail, leaf);
      if (size_of(b) == joint_count) return b;
      if (size_of(b) > joint_count + 2) return b;  // cannot hit it exactly; the caller reports
    }
  return build_structure(fingers, toes, 0, false);
}

}  // namespace

Result<SyntheticRig> make_synthetic_rig(int joint_count, int frames, double fps) {
  if (joint_count < kSyntheticRigMinJoints || joint_count > kSyntheticRigMaxJoints)
    return make_error(ErrorCode::InvalidArgument,
                      "joint_count must be in [" + std::to_string(kSyntheticRigMinJoints) + ", " +
                          std::to_string(kSyntheticRigMaxJoints) + "], got " + std::to_string(joint_count),
                      "joint_count");
  if (frames < 1 || frames > 10'000'000)
    return make_error(ErrorCode::InvalidArgument, "frames must be in [1, 10^7], got " + std::to_string(frames),
                      "frames");
  if (!(fps > 0.0) || !std::isfinite(fps))
    return make_error(ErrorCode::InvalidArgument, "fps must be positive and finite", "fps");

  const Builder b = build_layout(joint_count);
  if (static_cast<int>(b.names.size()) != joint_count)
    return make_error(ErrorCode::InvalidArgument,
                      "no layout with exactly " + std::to_string(joint_count) + " joints", "joint_count");

  // Rest frames: joint-dependent rotations; locals follow from the world layout.
  const auto n = b.names.size();
  std::vector<Quat> world_rot(n);
  skeleton::SkeletonDesc desc;
  desc.where = "synthetic rig";
  for (size_t j = 0; j < n; ++j) {
    world_rot[j] = Quat(Eigen::AngleAxisd(0.3 + 0.7 * std::sin(1.3 * static_cast<double>(j)), axis_of(static_cast<int>(j) + 7)));
    skeleton::JointDesc jd;
    jd.name = b.names[j];
    jd.parent = b.parents[j];
    if (jd.parent < 0) {
      jd.rest_local.translation = b.world[j];
      jd.rest_local.rotation = world_rot[j];
    } else {
      const auto p = static_cast<size_t>(jd.parent);
      jd.rest_local.translation = world_rot[p].conjugate() * (b.world[j] - b.world[p]);
      jd.rest_local.rotation = (world_rot[p].conjugate() * world_rot[j]).normalized();
    }
    desc.joints.push_back(std::move(jd));
  }
  auto skel = skeleton::build_skeleton(desc);
  if (!skel) return skel.error();

  SyntheticRig out{std::move(*skel), {}, {}};
  const skeleton::Skeleton& s = out.skeleton;
  keypoints::KeypointClip& clip = out.clip;
  clip.layout = "custom";
  clip.names = s.names();
  clip.fps = fps;
  clip.source = "<synthetic rig " + std::to_string(joint_count) + ">";
  const auto nf = static_cast<size_t>(frames);
  clip.times_s.resize(nf);
  clip.positions.resize(nf * n);
  clip.confidence.assign(nf * n, 1.0f);
  skeleton::Pose pose = skeleton::rest_pose(s);
  std::vector<math::Mat4> world(n);
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  for (size_t f = 0; f < nf; ++f) {
    const double t = static_cast<double>(f) / fps;
    clip.times_s[f] = t;
    for (int j = 0; j < s.joint_count(); ++j) {
      const double freq = 0.3 + 0.05 * (j % 11);
      const double angle = 0.35 * std::sin(kTwoPi * freq * t + j);
      pose.local[static_cast<size_t>(j)].rotation =
          (Quat(Eigen::AngleAxisd(angle, axis_of(j))) * s.rest_local(j).rotation).normalized();
    }
    pose.local[0].translation = s.rest_local(0).translation + Vec3(0.3 * std::sin(kTwoPi * 0.2 * t), 0.05 * std::sin(kTwoPi * 0.5 * t), 0.2 * t / (1.0 + t));
    skeleton::compute_world(s, pose.local, world);
    for (size_t j = 0; j < n; ++j) clip.positions[f * n + j] = math::translation_of(world[j]);
  }

  out.map = keypoints::identity_map(s, clip.names);
  return out;
}

}  // namespace keyrig::demo
