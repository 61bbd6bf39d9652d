#include <cstdio>

#include "cli.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/io/joint_map_io.hpp"
#include "keyrig/keypoints/humanoid.hpp"

namespace keyrig::cli {

int run_map(const std::string& path, const std::string& layout, const std::string& units) {
  // The rig: a glTF skin, or a BVH file's skeleton (in metres, so rig lengths in the map are).
  skeleton::Skeleton skel;
  if (io::file_extension(path) == ".bvh") {
    auto bvh = read_bvh_model(path, units);
    if (!bvh) return report(bvh.error());
    skel = std::move(bvh->skeleton);
  } else {
    auto model = io::load_gltf(path);
    if (!model) return report(model.error());
    skel = std::move(model->skeleton);
  }
  const auto m = keypoints::match_humanoid(skel);
  if (!m.is_humanoid())
    std::fprintf(stderr, "keyrig: %s: not recognised as a humanoid (%d of %d bones found); the map is partial\n",
                 path.c_str(), m.found_count(), keypoints::kHumanBoneCount);
  const auto map = keypoints::humanoid_map(skel, m, *keypoints::layout_from_id(layout));
  std::fputs(io::joint_map_to_json(map).c_str(), stdout);
  return kExitOk;
}

}  // namespace keyrig::cli
