// Shared pieces of the keyrig CLI: exit codes, error printing, progress.
#pragma once

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/pipeline/evaluate.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/pipeline/rig_file.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::cli {

// Named exit codes (listed in `keyrig --help`), following sysexits.h.
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 64,        // bad command line or option value
  kExitInput = 65,        // an input file is malformed or inconsistent
  kExitNoInput = 66,      // an input file is missing or unreadable
  kExitUnsupported = 69,  // valid input keyrig does not handle
  kExitOutput = 73,       // the output could not be written
};

inline constexpr const char* kExitCodeHelp =
    "Exit codes: 0 ok, 64 usage (bad option), 65 input (malformed or inconsistent file), 66 no input "
    "(missing/unreadable file), 69 unsupported input, 73 output could not be written.";

// Prints "keyrig: <where>: <message>" on stderr and returns the matching exit code.
int report(const Error& e, bool writing = false);

// InvalidArgument naming `output` (and `flag`) when it is the same file as one of `inputs`
// (io::same_file): writing it would replace an input the run reads. Ok otherwise.
Status check_output_not_input(const std::string& output, std::initializer_list<std::string> inputs,
                              const std::string& flag = "-o");

// Progress on stderr, only when stderr is a terminal: "label: 42% (420/1000)".
class Progress {
 public:
  explicit Progress(std::string label);
  ~Progress();
  void operator()(int done, int total);

 private:
  std::string label_;
  bool tty_ = false;
  bool printed_ = false;
};

// pipeline::read_rig_file for a MODEL/ANIMATED argument: a bad unit is reported as --model-units
// and the BVH guesses, if any were made, are printed on stderr (print_notes).
Result<pipeline::RigFile> read_model_file(const std::string& path, const pipeline::RigFileOptions& options);

// pipeline::read_bvh_rig for a .bvh MODEL, its guesses (units when `units` is empty, the up axis
// when `up` is empty, a rest pose from its most standing frame) printed on stderr.
Result<io::BvhClip> read_bvh_model(const std::string& path, const std::string& units, const std::string& up = {});

// Each line of a reader's note on stderr, as "keyrig: LINE".
void print_notes(const std::string& notes);

struct PoseArgs {
  std::string model, keypoints, output, map;
  std::optional<double> fps;
  double confidence = 0.5;
  // For files that do not say so themselves: layout (.npy), units (.npy, .csv: m; .bvh: cm),
  // up axis (.npy, .csv: +y; .c3d: +z; .trc: +y). Empty units/up: the format's default.
  std::string layout = "h36m17";
  std::string units;
  std::string up;
  std::string model_up;         // up axis of a .bvh MODEL; empty: guessed
  std::string model_units;      // units of a .bvh MODEL; empty: guessed (never --units)
  // Empty: the default for the input (docs/feet-and-depth.md).
  std::string depth;  // auto | none | SCALE
  std::string feet;   // lock | free
  std::string ground;  // place | keep
  std::string root_motion;  // auto | feet | keep
  std::string joint_limits;  // hinges | all | off; empty: the pipeline's default (hinges with the built-in humanoid maps)
  std::string filter = "offline";  // none | stream | offline (filter/cleanup.hpp)
  // 2D image points of the keypoints (.npy; docs/feet-and-depth.md, "Camera depth repair"), the
  // image size ("WxH") they need, and the camera's field of view across the longer side (degrees).
  std::string image_points, image_size;
  double camera_fov = 60.0;
};
int run_pose(const PoseArgs& a);
// The keypoint clip of `a` (keypoints, layout, units, up, fps), read as `keyrig pose` reads it.
Result<keypoints::KeypointClip> read_pose_clip(const PoseArgs& a, const skeleton::Skeleton& rig);
// The cleaning, depth, feet and limit options of `pose` (also used by `batch`); errors name the flag.
Result<pipeline::PoseOptions> parse_pose_options(const PoseArgs& a);

// `keyrig bench`: pose.keypoints, pose.model (empty: the built-in demo humanoid), pose.map and
// the reading options; the output is unused.
struct BenchArgs {
  PoseArgs pose;
  std::string filter = "none";  // one of kBenchFilterNames
  double min_time_s = 1.0;      // timed passes over the clip continue until this much time
};
// Filters `keyrig bench --filter` accepts: none, or stream (the per-frame cleaning of `pose
// --filter stream`: keypoints before the solve, rotations after it).
inline const std::vector<std::string> kBenchFilterNames = {"none", "stream"};
int run_bench(const BenchArgs& a);

// `keyrig batch MODEL CLIPS... -o OUTDIR`: `keyrig pose` on each clip (shared options in
// `options`; its keypoints and output are ignored), writing OUTDIR/<clip stem>.glb (or .gltf, as
// `format`), `jobs` clips at a time (0: one per hardware thread).
struct BatchArgs {
  PoseArgs options;
  std::vector<std::string> clips;
  std::string out_dir;
  std::string format = ".glb";
  int jobs = 0;
};
int run_batch(const BatchArgs& a);

int run_info(const std::string& model, const std::string& bvh_units = {}, const std::string& bvh_up = {});

struct ExplainArgs {
  std::string model, animated, joint;
  int frame = 0;
};
int run_explain(const ExplainArgs& a);

int run_demo(const std::string& out_dir);

// MODEL: a glTF rig or a BVH skeleton (`units` as for pose).
int run_map(const std::string& model, const std::string& layout, const std::string& units = {});

// `--depth` of pose, batch and eval: empty (the input's default: none for .bvh `keypoints`, else
// the layout's), auto, none or a positive factor. Errors: InvalidArgument naming --depth.
Status parse_depth_flag(const std::string& flag, const std::string& keypoints, pipeline::DepthMode& mode,
                        double& scale);

// How `keyrig pose` moved the keypoints, for eval and render: `--root-motion` (auto, feet, keep),
// `--depth` (parse_depth_flag) and `--confidence`. Errors: those of parse_depth_flag.
Result<pipeline::EvaluateOptions> keypoint_motion_options(const std::string& root_motion, const std::string& depth,
                                                         const std::string& keypoints, double confidence);

struct EvalArgs {
  std::string model, animated, keypoints, json, plot, map;
  std::optional<double> fps;
  double confidence = 0.5;
  std::string layout = "h36m17", units, up;  // the keypoint file, as for `keyrig pose`
  std::string model_units, model_up;  // MODEL/ANIMATED when .bvh (default: guessed)
  std::string root_motion;                    // auto | feet | keep, as for `keyrig pose`
  std::string depth;                          // auto | none | SCALE, as given to `keyrig pose`
};
int run_eval(const EvalArgs& a);

struct RenderArgs {
  std::string model, animated, keypoints, output, frames;
  int width = 640, height = 640, columns = 0;
  double confidence = 0.5;
  std::string layout = "h36m17", units, up, map;
  std::string model_units, model_up;  // MODEL/ANIMATED when .bvh (default: guessed)
  std::string root_motion, depth;     // as given to `keyrig pose` (the keypoints move as it moved them)
};
int run_render(const RenderArgs& a);

}  // namespace keyrig::cli
