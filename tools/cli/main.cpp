// keyrig — pose a character's armature from tracked 3D keypoints.
#include <CLI/CLI.hpp>

#include "cli.hpp"

int main(int argc, char** argv) {
  using namespace keyrig::cli;
  CLI::App app{"keyrig: pose a 3D character's armature from tracked 3D keypoints"};
  app.footer(kExitCodeHelp);
  app.require_subcommand(1);

  PoseArgs pose;
  auto* p = app.add_subcommand("pose", "Solve a keypoint clip onto a rig and write it as a new animation");
  p->add_option("model", pose.model, "Rigged model (.glb/.gltf), or a .bvh whose skeleton is the rig")->required();
  p->add_option("keypoints", pose.keypoints,
                "Keypoints: keyrig JSON, MediaPipe world landmarks (JSON/JSONL), wide CSV, .npy, a .bvh clip, "
                "or mocap markers (.c3d, .trc; these need --map)")->required();
  p->add_option("-o,--output", pose.output, "Output .glb, .gltf or .bvh (written atomically)")->required();
  p->add_option("--map", pose.map, "Map file (JSON); default: identity or the built-in humanoid map");
  p->add_option("--fps", pose.fps, "Override the clip's frame rate (frames per second)")->check(CLI::PositiveNumber);
  p->add_option("--confidence", pose.confidence, "Points below this confidence do not drive bones [0, 1]")
      ->capture_default_str();
  p->add_option("--layout", pose.layout, "Point layout of a .npy file")
      ->check(CLI::IsMember({"h36m17", "coco17", "body25", "mediapipe33"}))->capture_default_str();
  p->add_option("--units", pose.units,
                "Units of a .npy/.csv (default m) or .bvh file (default: guessed from its leg length, "
                "printed): m, cm, mm or metres per unit");
  p->add_option("--up", pose.up, "Up axis of a .npy, .csv or .trc file (default +y) or a .c3d lab (default +z)")
      ->check(CLI::IsMember({"+y", "+z"}));
  p->add_option("--filter", pose.filter,
                "Motion cleaning: none, stream (causal, frame by frame, as live use) or offline (looks ahead; "
                "zero-phase); both repair left/right swaps, gate teleports and fill gaps (docs/filtering.md)")
      ->check(CLI::IsMember({"none", "stream", "offline"}))->capture_default_str();

  std::string info_model;
  auto* i = app.add_subcommand("info", "Print the skeleton tree, rest bone directions and the humanoid bones found");
  i->add_option("model", info_model, "Rigged model (.glb/.gltf)")->required();

  ExplainArgs ex;
  auto* e = app.add_subcommand("explain", "Explain one joint's motion at one frame as a matrix and in words");
  e->add_option("model", ex.model, "Rigged model giving the rest pose")->required();
  e->add_option("animated", ex.animated, "Animated file (default: MODEL); its last animation is used");
  e->add_option("--joint", ex.joint, "Joint name")->required();
  e->add_option("--frame", ex.frame, "Frame index (keyframe of the animation)")->capture_default_str();

  std::string demo_dir = "keyrig-demo";
  auto* d = app.add_subcommand("demo", "Pose the built-in character from a built-in MediaPipe clip (no files needed)");
  d->add_option("-o,--output-dir", demo_dir, "Folder for the demo files")->capture_default_str();

  std::string map_model, map_layout = "mediapipe33";
  auto* m = app.add_subcommand("map", "Print the map keyrig finds for a model, as editable JSON");
  std::string map_units;
  m->add_option("model", map_model, "Rigged model (.glb/.gltf), or a .bvh whose skeleton is the rig")->required();
  m->add_option("--units", map_units, "Units of a .bvh model: m, cm, mm or metres per unit (default: guessed, printed)");
  m->add_option("--layout", map_layout, "Keypoint layout")->check(CLI::IsMember({"mediapipe33", "h36m17", "coco17", "body25"}))->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& err) {
    return app.exit(err);
  } catch (const CLI::CallForAllHelp& err) {
    return app.exit(err);
  } catch (const CLI::ParseError& err) {
    app.exit(err);
    return kExitUsage;
  }
  if (*p) return run_pose(pose);
  if (*i) return run_info(info_model);
  if (*e) return run_explain(ex);
  if (*d) return run_demo(demo_dir);
  if (*m) return run_map(map_model, map_layout, map_units);
  return kExitUsage;
}
