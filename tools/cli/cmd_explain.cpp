#include <cstdio>

#include "cli.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/pipeline/explain.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::cli {

int run_explain(const ExplainArgs& a) {
  for (const std::string* f : {&a.model, &a.animated})
    if (io::file_extension(*f) == ".bvh")
      return report(make_error(ErrorCode::Unsupported,
                               "explain reads glTF files; a BVH joint's rotation is its channels, in the file", *f));
  auto model = io::load_gltf(a.model);
  if (!model) return report(model.error());
  const std::string animated_path = a.animated.empty() ? a.model : a.animated;
  auto animated = a.animated.empty() ? model : io::load_gltf(animated_path);
  if (!animated) return report(animated.error());
  const auto& skel = model->skeleton;
  const int joint = skel.find(a.joint);
  if (joint < 0)
    return report(make_error(ErrorCode::NotFound, "no joint named '" + a.joint + "' (see `keyrig info`)", a.model));
  if (animated->skeleton.find(a.joint) < 0)
    return report(make_error(ErrorCode::NotFound,
                             "no joint named '" + a.joint + "': ANIMATED must be MODEL or a file written from it",
                             animated_path));
  if (animated->animations.empty())
    return report(make_error(ErrorCode::NotFound, "the file has no animation", animated_path));
  // The last animation, with its channels moved onto MODEL's joints by name.
  skeleton::Animation anim = animated->animations.back();
  for (auto& c : anim.channels) c.joint = c.joint >= 0 ? skel.find(animated->skeleton.name(c.joint)) : -1;
  const std::vector<double> times = anim.key_times();
  if (a.frame < 0 || a.frame >= static_cast<int>(times.size()))
    return report(make_error(ErrorCode::InvalidArgument,
                             "frame " + std::to_string(a.frame) + " out of range: the animation '" +
                                 animated->animation_names.back() + "' has " + std::to_string(times.size()) +
                                 " keyframes (0.." + std::to_string(static_cast<int>(times.size()) - 1) + ")",
                             "--frame"));
  const double t = times[static_cast<size_t>(a.frame)];
  skeleton::Pose pose;
  skeleton::sample_animation(skel, anim, t, skeleton::rest_pose(skel), pose);
  const auto world = skeleton::compute_world(skel, pose);
  const pipeline::JointDifference d =
      pipeline::joint_difference(world[static_cast<size_t>(joint)], skel.rest_world()[static_cast<size_t>(joint)]);

  std::printf("joint '%s', animation '%s', frame %d (t = %.4f s)\n", a.joint.c_str(),
              animated->animation_names.back().c_str(), a.frame, t);
  std::printf("difference = world_posed * inverse(world_rest), rows:\n");
  for (int r = 0; r < 4; ++r)
    std::printf("  %10.6f %10.6f %10.6f %10.6f\n", d.difference(r, 0), d.difference(r, 1), d.difference(r, 2),
                d.difference(r, 3));
  std::printf("in words:\n");
  if (d.angle_deg < 1e-4)
    std::printf("  no rotation relative to the rest pose.\n");
  else
    std::printf("  rotates %.3f degrees about the world axis (%.4f, %.4f, %.4f) (right-hand rule).\n", d.angle_deg,
                d.axis.x(), d.axis.y(), d.axis.z());
  if (std::abs(d.scale - 1.0) > 1e-6) std::printf("  scales uniformly by %.6f.\n", d.scale);
  const math::Vec3 col = math::translation_of(d.difference);
  const math::Vec3 moved = d.posed_position - d.rest_position;
  std::printf("  the translation column (%.6f, %.6f, %.6f) = posed pivot - R * rest pivot: it carries the rest pivot\n"
              "  (%.4f, %.4f, %.4f) m, once rotated, to the posed joint position (%.4f, %.4f, %.4f) m;\n"
              "  the joint itself moved by (%.4f, %.4f, %.4f), %.4f m.\n",
              col.x(), col.y(), col.z(), d.rest_position.x(), d.rest_position.y(), d.rest_position.z(),
              d.posed_position.x(), d.posed_position.y(), d.posed_position.z(), moved.x(), moved.y(), moved.z(),
              moved.norm());
  return kExitOk;
}

}  // namespace keyrig::cli
