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

  // Options `bench` and `batch` share with `pose`: how to read the keypoints and the map.
  auto add_reading_options = [](CLI::App* sub, PoseArgs& args) {
    sub->add_option("--map", args.map, "Map file (JSON); default: identity or the built-in humanoid map");
    sub->add_option("--fps", args.fps, "Override the clip's frame rate (frames per second)")->check(CLI::PositiveNumber);
    sub->add_option("--confidence", args.confidence, "Points below this confidence do not drive bones [0, 1]")
        ->capture_default_str();
    sub->add_option("--layout", args.layout, "Point layout of a .npy file")
        ->check(CLI::IsMember({"h36m17", "coco17", "body25", "mediapipe33"}))->capture_default_str();
    sub->add_option("--units", args.units,
                    "Units of a .npy/.csv (default m) or .bvh file (default: guessed from its leg length, "
                    "printed): m, cm, mm or metres per unit");
    sub->add_option("--up", args.up, "Up axis of a .npy, .csv or .trc file (default +y) or a .c3d lab (default +z)")
        ->check(CLI::IsMember({"+y", "+z"}));
  };

  BenchArgs bench;
  auto* b = app.add_subcommand("bench", "Time the per-frame solve over a keypoint clip (µs per frame, frames per second)");
  b->add_option("keypoints", bench.pose.keypoints, "Keypoints, as for pose")->required();
  b->add_option("--model", bench.pose.model, "Rig (.glb/.gltf/.bvh); default: the built-in demo humanoid");
  b->add_option("--filter", bench.filter, "Temporal filter run before each frame's solve")
      ->check(CLI::IsMember(kBenchFilterNames))->capture_default_str();
  b->add_option("--min-time", bench.min_time_s, "Seconds of timed passes over the clip (after one warm-up pass)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  add_reading_options(b, bench.pose);

  BatchArgs batch;
  auto* bt = app.add_subcommand("batch", "Pose several clips onto one model in parallel, one output per clip");
  bt->add_option("model", batch.options.model, "Rigged model (.glb/.gltf)")->required();
  bt->add_option("clips", batch.clips, "Keypoint clips, as for pose (their file names give the outputs' names)")->required();
  bt->add_option("-o,--output-dir", batch.out_dir, "Folder for OUTDIR/<clip stem>.glb (created if needed)")->required();
  bt->add_option("--format", batch.format, "Output kind")->check(CLI::IsMember({".glb", ".gltf"}))->capture_default_str();
  bt->add_option("-j,--jobs", batch.jobs, "Clips posed at once (0: one per hardware thread)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  add_reading_options(bt, batch.options);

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
  if (*b) return run_bench(bench);
  if (*bt) return run_batch(batch);
  return kExitUsage;
}
