#include <cstdio>
#include <filesystem>

#include "cli.hpp"
#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/io/file.hpp"

namespace keyrig::cli {

int run_demo(const std::string& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return report(make_error(ErrorCode::Io, "cannot create the folder: " + ec.message(), out_dir), true);
  const std::string character = out_dir + "/demo_character.glb";
  const std::string landmarks = out_dir + "/demo_landmarks.json";
  const std::string posed = out_dir + "/demo_posed.glb";
  const std::vector<std::byte> glb = demo::build_humanoid_glb();
  if (auto s = io::write_file_atomic(character, glb); !s) return report(s.error(), true);
  const auto clip = demo::synthesize_mediapipe_clip({});
  if (auto s = io::write_file_atomic(landmarks, demo::to_mediapipe_world_json(clip)); !s) return report(s.error(), true);
  std::printf("keyrig demo: built a skinned character (%s) and %d frames of MediaPipe-33 world landmarks (%s)\n",
              character.c_str(), clip.frame_count(), landmarks.c_str());
  PoseArgs args;
  args.model = character;
  args.keypoints = landmarks;
  args.output = posed;
  const int rc = run_pose(args);
  if (rc == kExitOk)
    std::printf("keyrig demo: done. Open %s in Blender (File > Import > glTF 2.0) or any glTF viewer and play the\n"
                "animation 'demo_landmarks'. The same job on your own files: keyrig pose MODEL KEYPOINTS -o OUT.glb\n",
                posed.c_str());
  return rc;
}

}  // namespace keyrig::cli
