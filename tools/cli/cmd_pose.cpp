#include <cstdio>
#include <cstdlib>

#include "cli.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/io/keypoints_io.hpp"
#include "keyrig/io/npy_io.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"

namespace keyrig::cli {

int run_pose(const PoseArgs& a) {
  const std::string ext = io::file_extension(a.output);
  if (ext != ".glb" && ext != ".gltf")
    return report(make_error(ErrorCode::InvalidArgument, "output must end in .glb or .gltf, got '" + ext + "'", a.output));
  solve::SolveParams params;
  params.min_confidence = a.confidence;
  if (auto s = params.validate(); !s) return report(make_error(s.error().code, s.error().message, "--confidence"));

  double metres_per_unit = 1.0;
  if (a.units == "m") metres_per_unit = 1.0;
  else if (a.units == "cm") metres_per_unit = 0.01;
  else if (a.units == "mm") metres_per_unit = 0.001;
  else {
    char* end = nullptr;
    metres_per_unit = std::strtod(a.units.c_str(), &end);
    if (end == a.units.c_str() || *end != '\0' || !(metres_per_unit > 0.0))
      return report(make_error(ErrorCode::InvalidArgument, "expected m, cm, mm or a positive number, got '" + a.units + "'", "--units"));
  }
  auto model = io::load_gltf(a.model);
  if (!model) return report(model.error());
  Result<keypoints::KeypointClip> clip = make_error(ErrorCode::Io, "not read", a.keypoints);
  if (io::file_extension(a.keypoints) == ".npy") {
    io::NpyKeypointOptions no;
    no.layout = *keypoints::layout_from_id(a.layout);
    no.metres_per_unit = metres_per_unit;
    no.up = a.up;
    no.fps = a.fps.value_or(30.0);
    clip = io::read_npy_keypoints(a.keypoints, no);
  } else {
    io::KeypointReadOptions ro;
    ro.fps = a.fps;
    ro.csv_metres_per_unit = metres_per_unit;
    ro.csv_up = a.up;
    clip = io::read_keypoints(a.keypoints, ro);
  }
  if (!clip) return report(clip.error());

  Progress progress("solving");
  auto result = pipeline::pose_clip(model->skeleton, *clip, params, a.map,
                                    [&](int done, int total) { progress(done, total); });
  if (!result) return report(result.error());
  const auto& s = result->solved;
  const io::NewAnimation anim = pipeline::to_new_animation(s, io::file_stem(a.keypoints));
  if (auto w = io::export_gltf_with_animation(*model, anim, a.output); !w) return report(w.error(), true);
  std::printf("keyrig: posed %d frames of %s onto %s with the %s\n", clip->frame_count(), a.keypoints.c_str(),
              a.model.c_str(), result->map.description.c_str());
  std::printf("keyrig: %zu joints driven (per frame on average: %.1f full orientation, %.1f swing, %.1f fallback, "
              "%.1f held for low confidence); root '%s', scale %.4f\n",
              s.rotation_joints.size(), s.totals.wahba / std::max(1.0, double(clip->frame_count())),
              s.totals.swing / std::max(1.0, double(clip->frame_count())),
              s.totals.fallback / std::max(1.0, double(clip->frame_count())),
              s.totals.held / std::max(1.0, double(clip->frame_count())),
              s.root_joint >= 0 ? model->skeleton.name(s.root_joint).c_str() : "-", s.root_scale);
  std::printf("keyrig: wrote %s (animation '%s', appended last)\n", a.output.c_str(), anim.name.c_str());
  return kExitOk;
}

}  // namespace keyrig::cli
