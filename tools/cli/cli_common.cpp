#include <unistd.h>

#include <cmath>
#include <cstdio>

#include <cstdlib>

#include "cli.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"

namespace keyrig::cli {

Status check_output_not_input(const std::string& output, std::initializer_list<std::string> inputs,
                              const std::string& flag) {
  for (const std::string& in : inputs)
    if (io::same_file(output, in))
      return make_error(ErrorCode::InvalidArgument,
                        flag + " names an input of this run (" + in + "): writing it would replace that input; choose another output",
                        output);
  return Ok{};
}

int report(const Error& e, bool writing) {
  std::fprintf(stderr, "keyrig: %s\n", e.to_string().c_str());
  switch (e.code) {
    case ErrorCode::InvalidArgument: return kExitUsage;
    case ErrorCode::Unsupported: return kExitUnsupported;
    case ErrorCode::Io: return writing ? kExitOutput : kExitNoInput;
    case ErrorCode::Parse:
    case ErrorCode::Format:
    case ErrorCode::Limit:
    case ErrorCode::NotFound: return kExitInput;
  }
  return kExitInput;
}

Progress::Progress(std::string label) : label_(std::move(label)), tty_(::isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() {
  if (printed_) std::fprintf(stderr, "\n");
}

void Progress::operator()(int done, int total) {
  if (!tty_ || total < 100) return;  // short clips finish before anyone looks
  printed_ = true;
  std::fprintf(stderr, "\r%s: %3d%% (%d/%d frames)", label_.c_str(),
               static_cast<int>(100.0 * done / std::max(1, total)), done, total);
  std::fflush(stderr);
}

Result<pipeline::RigFile> read_model_file(const std::string& path, const pipeline::RigFileOptions& options) {
  if (auto mpu = pipeline::parse_units(options.bvh_units, 0.01); !mpu)
    return make_error(mpu.error().code, mpu.error().message, "--model-units");
  auto model = pipeline::read_rig_file(path, options);
  if (model) print_notes(model->note);
  return model;
}

Result<io::BvhClip> read_bvh_model(const std::string& path, const std::string& units, const std::string& up) {
  std::string note;
  auto clip = pipeline::read_bvh_rig(path, units, up, &note);
  print_notes(note);
  return clip;
}

void print_notes(const std::string& notes) {
  size_t begin = 0;
  while (begin < notes.size()) {
    size_t end = notes.find('\n', begin);
    if (end == std::string::npos) end = notes.size();
    std::fprintf(stderr, "keyrig: %.*s\n", static_cast<int>(end - begin), notes.c_str() + begin);
    begin = end + 1;
  }
}

Status parse_depth_flag(const std::string& flag, const std::string& keypoints, pipeline::DepthMode& mode,
                        double& scale) {
  if (flag.empty()) {
    // Mocap clips are not monocular: no depth repair unless asked for.
    if (io::file_extension(keypoints) == ".bvh") mode = pipeline::DepthMode::None;
  } else if (flag == "auto") {
    mode = pipeline::DepthMode::Auto;
  } else if (flag == "none") {
    mode = pipeline::DepthMode::None;
  } else {
    char* end = nullptr;
    const double v = std::strtod(flag.c_str(), &end);
    if (end == flag.c_str() || *end != '\0' || !(v > 0.0) || !std::isfinite(v))
      return make_error(ErrorCode::InvalidArgument, "expected auto, none or a positive number, got '" + flag + "'",
                        "--depth");
    mode = pipeline::DepthMode::Scale;
    scale = v;
  }
  return Ok{};
}

Result<pipeline::EvaluateOptions> keypoint_motion_options(const std::string& root_motion, const std::string& depth,
                                                         const std::string& keypoints, double confidence) {
  pipeline::EvaluateOptions eo;
  eo.params.min_confidence = confidence;
  if (root_motion == "feet") eo.root_motion = pipeline::RootMotion::Feet;
  if (root_motion == "keep") eo.root_motion = pipeline::RootMotion::Keep;
  KEYRIG_TRY_STATUS(parse_depth_flag(depth, keypoints, eo.depth, eo.depth_scale));
  return eo;
}

}  // namespace keyrig::cli
