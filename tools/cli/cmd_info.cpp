#include <cstdio>

#include "cli.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/keypoints/humanoid.hpp"

namespace keyrig::cli {

namespace {

void print_skeleton(const skeleton::Skeleton& skel) {
  std::printf("\nskeleton (world rest position in metres; bone = direction and length from the joint to its bone end):\n");
  for (int j = 0; j < skel.joint_count(); ++j) {
    int depth = 0;
    for (int p = skel.parent(j); p >= 0; p = skel.parent(p)) ++depth;
    const math::Mat4& w = skel.rest_world()[static_cast<size_t>(j)];
    const math::Vec3 pos = math::translation_of(w);
    const math::Vec3 bone = math::transform_point(w, skel.tail_local(j)) - pos;
    const math::Vec3 dir = bone.norm() > 0 ? math::Vec3(bone.normalized()) : math::Vec3::Zero();
    std::printf("  %*s%-*s pos (%7.3f %7.3f %7.3f)  bone (%6.3f %6.3f %6.3f) x %.3f\n", 2 * depth, "",
                std::max(1, 28 - 2 * depth), skel.name(j).c_str(), pos.x(), pos.y(), pos.z(), dir.x(), dir.y(),
                dir.z(), bone.norm());
  }
  const keypoints::HumanoidMatch m = keypoints::match_humanoid(skel);
  std::printf("\nhumanoid bones found: %d of %d (%s)\n", m.found_count(), keypoints::kHumanBoneCount,
              m.is_humanoid() ? "recognised as a humanoid: the built-in mediapipe33, h36m17, coco17 and body25 maps apply"
                              : "not a humanoid: keypoints named like its joints (identity) or --map are needed");
  for (int b = 0; b < keypoints::kHumanBoneCount; ++b) {
    const int j = m.joint[static_cast<size_t>(b)];
    std::printf("  %-14s %s\n", std::string(keypoints::human_bone_name(static_cast<keypoints::HumanBone>(b))).c_str(),
                j >= 0 ? skel.name(j).c_str() : "-");
  }
  for (const keypoints::DetachedBone& d : keypoints::detached_leg_bones(skel, m))
    std::printf("  %s is not below %s (an IK target?): keyrig pose moves it with %s\n", skel.name(d.joint).c_str(),
                skel.name(d.follows).c_str(), skel.name(d.follows).c_str());
}

}  // namespace

int run_info(const std::string& path, const std::string& units, const std::string& up) {
  if (io::file_extension(path) == ".bvh") {
    auto bvh = read_bvh_model(path, units, up);
    if (!bvh) return report(bvh.error());
    std::printf("%s: BVH, %d joints, %d frames at %.3f fps (%.2f s)\n", path.c_str(), bvh->skeleton.joint_count(),
                bvh->frame_count, bvh->fps(), bvh->frame_count * bvh->frame_time_s);
    print_skeleton(bvh->skeleton);
    return kExitOk;
  }
  auto model = io::load_gltf(path);
  if (!model) return report(model.error());
  const auto& skel = model->skeleton;
  std::printf("%s: skin %d, %d joints, %zu skinned primitives, %zu animations\n", path.c_str(), model->skin_index,
              skel.joint_count(), model->meshes.size(), model->animation_names.size());
  for (size_t i = 0; i < model->animation_names.size(); ++i)
    std::printf("  animation %zu: %s\n", i, model->animation_names[i].c_str());
  print_skeleton(skel);
  return kExitOk;
}

}  // namespace keyrig::cli
