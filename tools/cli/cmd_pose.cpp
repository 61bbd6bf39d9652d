#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <optional>

#include "cli.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/io/image_points_io.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"

namespace keyrig::cli {

namespace {



const char* depth_name(pipeline::DepthMode m) {
  switch (m) {
    case pipeline::DepthMode::Auto: return "auto";
    case pipeline::DepthMode::Scale: return "scaled";
    default: return "none";
  }
}

}  // namespace

Result<pipeline::PoseOptions> parse_pose_options(const PoseArgs& a) {
  pipeline::PoseOptions o;
  const auto mode = filter::filter_mode_from_id(a.filter);
  if (!mode)
    return make_error(ErrorCode::InvalidArgument, "expected none, stream or offline, got '" + a.filter + "'",
                      "--filter");
  o.filter = *mode;
  if (a.joint_limits == "hinges") o.joint_limits = pipeline::JointLimitMode::Hinges;
  if (a.joint_limits == "all") o.joint_limits = pipeline::JointLimitMode::All;
  if (a.joint_limits == "off") o.joint_limits = pipeline::JointLimitMode::Off;
  KEYRIG_TRY_STATUS(parse_depth_flag(a.depth, a.keypoints, o.depth, o.depth_scale));
  o.camera.fov_deg = a.camera_fov;
  if (a.feet == "lock") o.feet = pipeline::FeetMode::Lock;
  if (a.feet == "free") o.feet = pipeline::FeetMode::Free;
  if (a.ground == "place") o.ground = pipeline::GroundMode::Place;
  if (a.ground == "keep") o.ground = pipeline::GroundMode::Keep;
  if (a.root_motion == "feet") o.root_motion = pipeline::RootMotion::Feet;
  if (a.root_motion == "keep") o.root_motion = pipeline::RootMotion::Keep;
  // Mocap clips keep their root (a walk loop kept in place stays there) unless asked.
  if (a.root_motion.empty() && io::file_extension(a.keypoints) == ".bvh") o.root_motion = pipeline::RootMotion::Keep;
  return o;
}

Result<keypoints::KeypointClip> read_pose_clip(const PoseArgs& a, const skeleton::Skeleton& rig) {
  pipeline::KeypointSourceOptions o;
  o.layout = a.layout;
  o.units = a.units;
  o.up = a.up;
  o.fps = a.fps;
  std::string note;
  auto clip = pipeline::read_keypoint_source(a.keypoints, o, rig, &note);
  print_notes(note);
  return clip;
}

int run_pose(const PoseArgs& a) {
  const std::string out_ext = io::file_extension(a.output);
  if (out_ext != ".glb" && out_ext != ".gltf" && out_ext != ".bvh")
    return report(make_error(ErrorCode::InvalidArgument, "output must end in .glb, .gltf or .bvh, got '" + out_ext + "'",
                             a.output));
  if (auto s = check_output_not_input(a.output, {a.model, a.keypoints, a.map, a.image_points}); !s)
    return report(s.error());
  solve::SolveParams params;
  params.min_confidence = a.confidence;
  auto options = parse_pose_options(a);
  if (!options) return report(options.error());
  if (auto s = params.validate(); !s) return report(make_error(s.error().code, s.error().message, "--confidence"));

  // The model: a glTF rig, or a BVH clip whose skeleton is the rig.
  std::optional<io::GltfModel> gltf;
  std::optional<skeleton::Skeleton> bvh_rig;
  if (io::file_extension(a.model) == ".bvh") {
    if (out_ext != ".bvh")
      return report(make_error(ErrorCode::InvalidArgument, "a BVH model can only be written as .bvh", a.output));
    auto b = read_bvh_model(a.model, a.model_units, a.model_up);
    if (!b) return report(b.error());
    bvh_rig = std::move(b->skeleton);
  } else {
    auto m = io::load_gltf(a.model);
    if (!m) return report(m.error());
    gltf = std::move(*m);
  }
  const skeleton::Skeleton& rig = gltf ? gltf->skeleton : *bvh_rig;
  options->rest_sole_height_m = pipeline::rest_sole_height(rig, gltf ? std::span<const skin::SkinnedMesh>(gltf->meshes) : std::span<const skin::SkinnedMesh>());
  auto clip = read_pose_clip(a, rig);
  if (!clip) return report(clip.error());
  // 2D image points: a .npy file, MediaPipe JSON image landmarks (--image-points FILE.json), or
  // the keypoint file's own image landmarks when it is MediaPipe JSON and only --image-size is given.
  const std::string keypoints_ext = io::file_extension(a.keypoints);
  const bool own_landmarks = a.image_points.empty() && !a.image_size.empty() &&
                             (keypoints_ext == ".json" || keypoints_ext == ".jsonl");
  if (!a.image_points.empty() || own_landmarks) {
    const std::string image_path = own_landmarks ? a.keypoints : a.image_points;
    auto size = io::parse_image_size(a.image_size);
    if (a.image_size.empty())
      return report(make_error(ErrorCode::InvalidArgument, "image points need the image size: pass --image-size WxH",
                               a.image_points));
    if (!size) return report(size.error());
    const io::ImagePointOptions image_options{.width_px = size->first, .height_px = size->second};
    const std::string image_ext = io::file_extension(image_path);
    auto image = image_ext == ".json" || image_ext == ".jsonl"
                     ? io::read_mediapipe_image_points(image_path, *clip, image_options)
                     : io::read_npy_image_points(image_path, *clip, image_options);
    if (!image) return report(image.error());
    options->image_points = std::move(*image);
  } else if (!a.image_size.empty()) {
    return report(make_error(ErrorCode::InvalidArgument,
                             "--image-size needs 2D points: --image-points FILE (.npy or MediaPipe JSON), or MediaPipe "
                             "JSON keypoints with image landmarks",
                             "--image-size"));
  }

  Progress progress("solving");
  // The clip is handed over (cleaned in place, no copy); what it became is result->prepared.
  auto result = pipeline::pose_clip(rig, std::move(*clip), params, a.map,
                                    [&](int done, int total) { progress(done, total); }, *options);
  if (!result) return report(result.error());
  *clip = std::move(result->prepared);
  const auto& s = result->solved;
  const std::string name = io::file_stem(a.keypoints);
  if (out_ext == ".bvh") {
    std::vector<skeleton::Pose> poses(s.times_s.size());
    for (size_t f = 0; f < poses.size(); ++f) solve::pose_at(rig, s, static_cast<int>(f), poses[f]);
    const double dt = clip->fps > 0 ? 1.0 / clip->fps : 1.0 / 30.0;
    if (auto w = io::write_bvh(a.output, rig, dt, poses); !w) return report(w.error(), true);
  } else {
    const io::NewAnimation anim = pipeline::to_new_animation(s, name);
    if (auto w = io::export_gltf_with_animation(*gltf, anim, a.output); !w) return report(w.error(), true);
  }
  const double frames = std::max(1.0, double(clip->frame_count()));
  std::printf("keyrig: posed %d frames of %s onto %s with the %s\n", clip->frame_count(), a.keypoints.c_str(),
              a.model.c_str(), result->map.description.c_str());
  std::printf("keyrig: %zu joints driven (per frame on average: %.1f full orientation, %.1f swing, %.1f fallback, "
              "%.1f held for low confidence); root '%s', scale %.4f\n",
              s.rotation_joints.size(), s.totals.wahba / frames, s.totals.swing / frames, s.totals.fallback / frames,
              s.totals.held / frames, s.root_joint >= 0 ? rig.name(s.root_joint).c_str() : "-", s.root_scale);
  long contact_frames = 0;
  for (const auto& leg : result->contact)
    for (bool c : leg) contact_frames += c ? 1 : 0;
  std::printf("keyrig: depth %s", depth_name(result->depth));
  if (result->depth == pipeline::DepthMode::Auto)
    std::printf(" (the tracker's depth: gain %.2f, noise %.2f x its noise across)", result->tracker_depth.gain,
                result->tracker_depth.noise_ratio);
  if (const filter::Ground& floor = result->floor; result->depth == pipeline::DepthMode::Auto && floor.tilt_fitted) {
    std::printf("; floor levelled by %.1f deg", std::acos(std::clamp(floor.normal.y(), -1.0, 1.0)) * 180.0 / std::numbers::pi);
    std::printf(" (%d still foot samples", floor.samples);
    if (floor.balance_frames > 0) std::printf(", the balance of %d standing frames", floor.balance_frames);
    std::printf(")");
  }
  std::printf("; feet %s", result->feet == pipeline::FeetMode::Lock ? "locked" : "free");
  if (result->feet == pipeline::FeetMode::Lock)
    std::printf(" (%ld foot-frames in contact)", contact_frames);
  std::printf("; joint limits %s", result->joint_limits == pipeline::JointLimitMode::All     ? "all"
                                   : result->joint_limits == pipeline::JointLimitMode::Hinges ? "hinges"
                                                                                             : "off");
  if (result->ground == pipeline::GroundMode::Place)
    std::printf("; placed on the ground (root %+.3f m)", result->ground_offset_m);
  if (result->root_travel_m >= 0.01)
    std::printf("; moved %.2f m by its feet (keypoints without root motion)", result->root_travel_m);
  std::printf("\n");
  if (result->camera) {
    const filter::PinholeCamera& cam = *result->camera;
    const math::Vec3 axis = cam.axis_keyrig();
    const auto& n = result->camera_counts;
    std::printf("keyrig: camera: focal %.0f px, looking along (%.3f %.3f %.3f); %ld points on their rays, %ld rays "
                "missed, %ld without a 2D point, %ld kept; %d frames without a camera fit\n",
                cam.focal_px, axis.x(), axis.y(), axis.z(), n.on_ray, n.ray_missed, n.no_pixel, n.kept,
                n.frames_without_camera);
  }
  std::printf("keyrig: %s\n", result->cleanup.summary().c_str());
  if (out_ext == ".bvh")
    std::printf("keyrig: wrote %s\n", a.output.c_str());
  else
    std::printf("keyrig: wrote %s (animation '%s', appended last)\n", a.output.c_str(), name.c_str());
  return kExitOk;
}

}  // namespace keyrig::cli
