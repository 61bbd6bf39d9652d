#include "keyrig/pipeline/rig_file.hpp"

#include <algorithm>

#include "keyrig/io/bvh.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"

namespace keyrig::pipeline {

Result<RigFile> read_rig_file(const std::string& path, const RigFileOptions& options) {
  RigFile out;
  out.path = path;
  if (io::file_extension(path) == ".bvh") {
    auto b = read_bvh_rig(path, options.bvh_units, options.bvh_up, &out.note);
    if (!b) return b.error();
    out.is_bvh = true;
    out.skeleton = std::move(b->skeleton);
    out.animations.push_back(std::move(b->animation));
    return out;
  }
  auto m = io::load_gltf(path);
  if (!m) return m.error();
  out.skeleton = std::move(m->skeleton);
  out.meshes = std::move(m->meshes);
  out.animations = std::move(m->animations);
  return out;
}

Result<std::vector<skeleton::Pose>> sample_last_animation(const skeleton::Skeleton& rig,
                                                          const RigFile& animated,
                                                          std::span<const double> times_s,
                                                          double time_offset_s) {
  if (animated.animations.empty())
    return make_error(ErrorCode::NotFound, "the file has no animation to evaluate", animated.path);
  const skeleton::Skeleton& src = animated.skeleton;
  std::vector<int> from(static_cast<size_t>(rig.joint_count()));
  for (int j = 0; j < rig.joint_count(); ++j) {
    from[static_cast<size_t>(j)] = src.find(rig.name(j));
    if (from[static_cast<size_t>(j)] < 0)
      return make_error(ErrorCode::NotFound,
                        "the animated file has no joint '" + rig.name(j) +
                            "' of the model: ANIMATED must be the model or a file written from it",
                        animated.path);
  }
  // Local transforms only mean the same thing on the same rest pose: a BVH that `keyrig pose`
  // wrote from another rig has other rest rotations and offsets (and another up axis).
  double size = 1e-9;
  for (int j = 0; j < rig.joint_count(); ++j)
    size = std::max(size, rig.rest_local(j).translation.norm());
  for (int j = 0; j < rig.joint_count(); ++j) {
    const math::Transform& a = rig.rest_local(j);
    const math::Transform& b = src.rest_local(from[static_cast<size_t>(j)]);
    const bool root = rig.parent(j) < 0;
    const bool differs =
        a.rotation.angularDistance(b.rotation) > 1e-3 ||
        (!root && (a.translation - b.translation).norm() > 1e-3 * size) ||
        (root && !rig.world_from_root_parent(j).isApprox(
                     src.world_from_root_parent(from[static_cast<size_t>(j)]), 1e-6));
    if (differs)
      return make_error(
          ErrorCode::Format,
          "joint '" + rig.name(j) +
              "' has another rest pose here than in the model (a file written from another rig, or "
              "other --model-units/--model-up?): give this file as MODEL too",
          animated.path);
  }
  const skeleton::Animation& anim = animated.animations.back();
  const skeleton::Pose base = skeleton::rest_pose(src);
  skeleton::Pose sampled = base;
  std::vector<skeleton::Pose> out(times_s.size(), skeleton::rest_pose(rig));
  for (size_t f = 0; f < times_s.size(); ++f) {
    skeleton::sample_animation(src, anim, times_s[f] - time_offset_s, base, sampled);
    for (int j = 0; j < rig.joint_count(); ++j)
      out[f].local[static_cast<size_t>(j)] =
          sampled.local[static_cast<size_t>(from[static_cast<size_t>(j)])];
  }
  return out;
}

}  // namespace keyrig::pipeline
