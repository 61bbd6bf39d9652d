// keyrig — pose a character's armature from tracked 3D keypoints.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <string>

#include "cli.hpp"

namespace {

// A finite number > 0 (CLI::PositiveNumber's message prints DBL_MAX's 309 digits).
const CLI::Validator kFinitePositive(
    [](std::string& text) -> std::string {
      double v = 0.0;
      if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v) || !(v > 0.0))
        return "expected a finite number > 0, got '" + text + "'";
      return {};
    },
    "POSITIVE");

}  // namespace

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
  p->add_option("--fps", pose.fps, "Override the clip's frame rate (frames per second)")->check(kFinitePositive);
  p->add_option("--confidence", pose.confidence, "Points below this confidence do not drive bones [0, 1]")
      ->capture_default_str();
  p->add_option("--layout", pose.layout, "Point layout of a .npy file")
      ->check(CLI::IsMember({"h36m17", "coco17", "body25", "mediapipe33"}))->capture_default_str();
  p->add_option("--units", pose.units,
                "Units of a .csv (default m), .npy or .bvh file (default: guessed from its leg length, "
                "printed): m, cm, mm or metres per unit");
  p->add_option("--up", pose.up, "Up axis of a .csv or .trc file (default +y), a .c3d lab (default +z), a .npy or .bvh file (default: guessed from its spine)")
      ->check(CLI::IsMember({"+y", "+z"}));
  p->add_option("--model-up", pose.model_up, "Up axis of a .bvh MODEL (default: guessed from its spine)")
      ->check(CLI::IsMember({"+y", "+z"}));
  p->add_option("--model-units", pose.model_units,
                "Units of a .bvh MODEL (default: guessed from its leg length and printed; --units is the keypoints')");
  p->add_option("--depth", pose.depth,
                "Monocular depth: auto (bone lengths restored where the depth is clear, measured depth kept near the "
                "camera plane, the tracker's compression undone; the floor levelled), none, or a factor "
                "for camera depth "
                "(default: auto for MediaPipe/H36M/COCO/BODY_25 keypoints, none for BVH, C3D/TRC and other clips)");
  p->add_option("--image-points", pose.image_points,
                "2D image points of the keypoints (.npy (frames, points, 2|3), pixels; 25 points = OpenPose BODY_25; "
                "or MediaPipe JSON image landmarks): --depth auto then repairs depth with a fitted pinhole camera "
                "(docs/feet-and-depth.md)");
  p->add_option("--image-size", pose.image_size,
                "Image size of the 2D points, WIDTHxHEIGHT in pixels; alone, with MediaPipe JSON keypoints that hold "
                "image landmarks next to their world landmarks, uses those");
  p->add_option("--camera-fov", pose.camera_fov, "Camera field of view across the longer image side, degrees")
      ->check(CLI::Range(1.0, 179.0))->capture_default_str();
  p->add_option("--feet", pose.feet, "Foot contact: lock (hold planted feet by leg IK) or free (default: lock with the built-in humanoid maps, free with the identity map and --map files)")
      ->check(CLI::IsMember({"lock", "free"}));
  p->add_option("--ground", pose.ground, "Root height: place (the rig's standing foot on its floor: one offset for the clip, a running one in a stream, per frame for keypoints whose hips are held in place in 3D) or keep (the subject's, scaled; default: place for keypoints and mocap through the built-in humanoid maps onto a rig with a mesh; keep otherwise)")
      ->check(CLI::IsMember({"place", "keep"}));
  p->add_option("--root-motion", pose.root_motion, "Root motion: auto (moved by the standing foot along the floor when the keypoints' hips stay in place, as MediaPipe world landmarks and root-relative lifters give them: the subject walks instead of walking on the spot, and held in 3D takes its height from the feet; default), feet (always) or keep (as given)")
      ->check(CLI::IsMember({"auto", "feet", "keep"}));
  p->add_option("--joint-limits", pose.joint_limits, "Humanoid joint limits while solving: hinges (knees and elbows never bent backwards), all (also cones and twist ranges about the rest pose for the other bones) or off (default: hinges with the built-in humanoid maps, off otherwise; docs/feet-and-depth.md)")
      ->check(CLI::IsMember({"hinges", "all", "off"}));
  p->add_option("--filter", pose.filter,
                "Motion cleaning: none, stream (causal, frame by frame, as live use) or offline (looks ahead; "
                "zero-phase); both repair left/right swaps, gate teleports and fill gaps (docs/filtering.md)")
      ->check(CLI::IsMember({"none", "stream", "offline"}))->capture_default_str();

  // Options `bench` and `batch` share with `pose`: how to read the keypoints and the map.
  auto add_reading_options = [](CLI::App* sub, PoseArgs& args) {
    sub->add_option("--map", args.map, "Map file (JSON); default: identity or the built-in humanoid map");
    sub->add_option("--fps", args.fps, "Override the clip's frame rate (frames per second)")->check(kFinitePositive);
    sub->add_option("--confidence", args.confidence, "Points below this confidence do not drive bones [0, 1]")
        ->capture_default_str();
    sub->add_option("--layout", args.layout, "Point layout of a .npy file")
        ->check(CLI::IsMember({"h36m17", "coco17", "body25", "mediapipe33"}))->capture_default_str();
    sub->add_option("--units", args.units,
                    "Units of a .csv (default m), .npy or .bvh file (default: guessed from its leg length, "
                    "printed): m, cm, mm or metres per unit");
    sub->add_option("--up", args.up, "Up axis of a .csv or .trc file (default +y), a .c3d lab (default +z), a .npy or .bvh file (default: guessed from its spine)")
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
  bt->add_option("--filter", batch.options.filter, "Motion cleaning, as for pose")
      ->check(CLI::IsMember({"none", "stream", "offline"}))->capture_default_str();
  bt->add_option("--depth", batch.options.depth, "Monocular depth, as for pose: auto, none or a factor");
  bt->add_option("--feet", batch.options.feet, "Foot contact, as for pose")->check(CLI::IsMember({"lock", "free"}));
  bt->add_option("--ground", batch.options.ground, "Root height, as for pose")->check(CLI::IsMember({"place", "keep"}));
  bt->add_option("--root-motion", batch.options.root_motion, "Root motion across the floor, as for pose")
      ->check(CLI::IsMember({"auto", "feet", "keep"}));
  bt->add_option("--joint-limits", batch.options.joint_limits, "Joint limits, as for pose")
      ->check(CLI::IsMember({"hinges", "all", "off"}));

  std::string info_model, info_units, info_up;
  auto* i = app.add_subcommand("info", "Print the skeleton tree, rest bone directions and the humanoid bones found");
  i->add_option("model", info_model, "Rigged model (.glb/.gltf), or a .bvh whose skeleton is the rig")->required();
  i->add_option("--units", info_units, "Units of a .bvh model: m, cm, mm or metres per unit (default: guessed, printed)");
  i->add_option("--up", info_up, "Up axis of a .bvh model (default: guessed from its spine)")
      ->check(CLI::IsMember({"+y", "+z"}));

  ExplainArgs ex;
  auto* e = app.add_subcommand("explain", "Explain one joint's motion at one frame as a matrix and in words");
  e->add_option("model", ex.model, "Rigged model giving the rest pose (.glb/.gltf)")->required();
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

  EvalArgs ev;
  auto* v = app.add_subcommand("eval", "Measure how closely an animation follows its keypoints (table, JSON, SVG plot)");
  v->add_option("model", ev.model, "Rigged model (.glb/.gltf) or a .bvh whose skeleton is the rig")->required();
  v->add_option("animated", ev.animated, "File with the animation to measure (its last one): MODEL, or `keyrig pose`'s output")->required();
  v->add_option("keypoints", ev.keypoints, "Keypoints, as for `keyrig pose`")->required();
  v->add_option("--json", ev.json, "Write the full report (per frame and summary) as JSON");
  v->add_option("--plot", ev.plot, "Write a chart of direction error and jitter over time (.svg, or .png through the renderer)");
  v->add_option("--map", ev.map, "Map file (JSON), as given to `keyrig pose`");
  v->add_option("--root-motion", ev.root_motion, "Keypoints without root motion moved by their feet first, as given to `keyrig pose` (default auto)")
      ->check(CLI::IsMember({"auto", "feet", "keep"}));
  v->add_option("--depth", ev.depth, "The --depth given to `keyrig pose` (auto, none or a factor; default as pose's): "
                                     "moving the keypoints by their feet undoes the same depth compression");
  v->add_option("--fps", ev.fps, "Override the keypoints' frame rate")->check(kFinitePositive);
  v->add_option("--confidence", ev.confidence, "Points below this confidence are not measured [0, 1]")->capture_default_str();
  v->add_option("--layout", ev.layout, "Point layout of a .npy file")
      ->check(CLI::IsMember({"h36m17", "coco17", "body25", "mediapipe33"}))->capture_default_str();
  v->add_option("--units", ev.units, "Units of the keypoint file, as for `keyrig pose`");
  v->add_option("--up", ev.up, "Up axis of the keypoint file, as for `keyrig pose` (also a .bvh keypoint file)")
      ->check(CLI::IsMember({"+y", "+z"}));
  v->add_option("--model-units", ev.model_units, "Units of a .bvh MODEL/ANIMATED (default: guessed, printed)");
  v->add_option("--model-up", ev.model_up, "Up axis of a .bvh MODEL/ANIMATED (default: guessed from its spine)")
      ->check(CLI::IsMember({"+y", "+z"}));

  RenderArgs rd;
  auto* r = app.add_subcommand("render", "Offscreen picture of the skinned rig, its skeleton and keypoints (PNG, OSMesa)");
  r->add_option("model", rd.model, "Rigged model (.glb/.gltf; a .bvh draws the skeleton only)")->required();
  r->add_option("animated", rd.animated, "File whose last animation poses the model (default: rest pose)");
  r->add_option("-o,--output", rd.output, "Output .png: one frame, or a contact sheet of several")->required();
  r->add_option("--frames", rd.frames, "Frames: 5, 0,10,20 or 0-99:10 (default: 12 spread over the clip)");
  r->add_option("--keypoints", rd.keypoints, "Keypoints to overlay (and whose frame times to use), as for `keyrig pose`");
  r->add_option("--width", rd.width, "Width of one frame in pixels")->check(CLI::Range(16, 4096))->capture_default_str();
  r->add_option("--height", rd.height, "Height of one frame in pixels")->check(CLI::Range(16, 4096))->capture_default_str();
  r->add_option("--columns", rd.columns, "Contact sheet columns (default: about a square)")->check(CLI::NonNegativeNumber);
  r->add_option("--map", rd.map, "Map file (JSON), as given to `keyrig pose` (scales the keypoints)");
  r->add_option("--root-motion", rd.root_motion,
                "Keypoints without root motion moved by their feet, as given to `keyrig pose` (default auto: when the "
                "animation's root travels)")
      ->check(CLI::IsMember({"auto", "feet", "keep"}));
  r->add_option("--depth", rd.depth, "The --depth given to `keyrig pose` (auto, none or a factor; default as pose's)");
  r->add_option("--confidence", rd.confidence, "Keypoints below this confidence are drawn grey")->capture_default_str();
  r->add_option("--layout", rd.layout, "Point layout of a .npy file")
      ->check(CLI::IsMember({"h36m17", "coco17", "body25", "mediapipe33"}))->capture_default_str();
  r->add_option("--units", rd.units, "Units of the keypoint file, as for `keyrig pose`");
  r->add_option("--up", rd.up, "Up axis of the keypoint file, as for `keyrig pose` (also a .bvh keypoint file)")
      ->check(CLI::IsMember({"+y", "+z"}));
  r->add_option("--model-units", rd.model_units, "Units of a .bvh MODEL/ANIMATED (default: guessed, printed)");
  r->add_option("--model-up", rd.model_up, "Up axis of a .bvh MODEL/ANIMATED (default: guessed from its spine)")
      ->check(CLI::IsMember({"+y", "+z"}));

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& err) {
    return app.exit(err);
  } catch (const CLI::CallForAllHelp& err) {
    return app.exit(err);
  } catch (const CLI::ParseError& err) {
    // One line, as every other error: "keyrig: --fps: expected ... (see --help)".
    std::fprintf(stderr, "keyrig: %s (see --help)\n", err.what());
    return kExitUsage;
  }
  int code = kExitUsage;
  if (*p) code = run_pose(pose);
  else if (*i) code = run_info(info_model, info_units, info_up);
  else if (*e) code = run_explain(ex);
  else if (*d) code = run_demo(demo_dir);
  else if (*m) code = run_map(map_model, map_layout, map_units);
  else if (*v) code = run_eval(ev);
  else if (*r) code = run_render(rd);
  else if (*b) code = run_bench(bench);
  else if (*bt) code = run_batch(batch);
  // What `map` and `info` print is their output: a full disk or a closed pipe is a failed run.
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr, "keyrig: standard output: cannot write (disk full or pipe closed?)\n");
    return code == 0 ? kExitOutput : code;
  }
  return code;
}
