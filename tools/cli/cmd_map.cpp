#include <cstdio>

#include "cli.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/io/joint_map_io.hpp"
#include "keyrig/keypoints/humanoid.hpp"

namespace keyrig::cli {

int run_map(const std::string& path, const std::string& layout) {
  auto model = io::load_gltf(path);
  if (!model) return report(model.error());
  const auto m = keypoints::match_humanoid(model->skeleton);
  if (!m.is_humanoid())
    std::fprintf(stderr, "keyrig: %s: not recognised as a humanoid (%d of %d bones found); the map is partial\n",
                 path.c_str(), m.found_count(), keypoints::kHumanBoneCount);
  const auto map = keypoints::humanoid_map(model->skeleton, m, *keypoints::layout_from_id(layout));
  std::fputs(io::joint_map_to_json(map).c_str(), stdout);
  return kExitOk;
}

}  // namespace keyrig::cli
