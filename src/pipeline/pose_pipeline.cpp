#include "keyrig/pipeline/pose_pipeline.hpp"

#include <algorithm>
#include <cmath>

#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/filter/foot_lock.hpp"
#include "keyrig/filter/ground.hpp"
#include "keyrig/filter/joint_limits.hpp"
#include "keyrig/io/joint_map_io.hpp"
#include "keyrig/keypoints/marker_cluster.hpp"
#include "keyrig/keypoints/point_tree.hpp"
#include "keyrig/pipeline/stream_pose.hpp"

namespace keyrig::pipeline {

namespace {

bool names_match(const skeleton::Skeleton& skel, size_t point_count, size_t shared) {
  return shared >= 2 && (2 * shared >= static_cast<size_t>(skel.joint_count()) || 2 * shared >= point_count);
}

}  // namespace

bool names_match(const skeleton::Skeleton& skel, const std::vector<std::string>& point_names) {
  return names_match(skel, point_names.size(), keypoints::identity_map(skel, point_names).joints.size());
}

Result<MapChoice> choose_map(const skeleton::Skeleton& skel, const keypoints::KeypointClip& clip,
                             const std::string& map_path) {
  MapChoice c;
  c.match = keypoints::match_humanoid(skel);
  if (c.match.is_humanoid()) c.body_axes = keypoints::humanoid_body_axes(skel, c.match);
  if (!map_path.empty()) {
    auto m = io::read_joint_map(map_path);
    if (!m) return m.error();
    c.map = std::move(*m);
    c.description = "map file " + map_path;
    return c;
  }
  keypoints::JointMap identity = keypoints::identity_map(skel, clip.names);
  if (names_match(skel, clip.names.size(), identity.joints.size())) {
    c.description = "identity map: " + std::to_string(identity.joints.size()) + " of " +
                    std::to_string(skel.joint_count()) + " joints named like keypoints";
    c.map = std::move(identity);
    return c;
  }
  const auto layout = keypoints::layout_from_id(clip.layout);
  if (layout && *layout != keypoints::Layout::Custom) {
    if (!c.match.is_humanoid())
      return make_error(ErrorCode::NotFound,
                        "the rig was not recognised as a humanoid (found " + std::to_string(c.match.found_count()) +
                            " of " + std::to_string(keypoints::kHumanBoneCount) +
                            " humanoid bones), so the built-in " + clip.layout +
                            " map cannot be applied; write a map (start from `keyrig map MODEL`) and pass --map",
                        clip.source);
    c.map = keypoints::humanoid_map(skel, c.match, *layout);
    c.builtin_humanoid = true;
    c.description = "built-in " + clip.layout + " humanoid map (" + std::to_string(c.match.found_count()) + " of " +
                    std::to_string(keypoints::kHumanBoneCount) + " humanoid bones found)";
    return c;
  }
  const std::string ext = clip.source.size() >= 4 ? clip.source.substr(clip.source.size() - 4) : "";
  if (ext == ".c3d" || ext == ".C3D" || ext == ".trc" || ext == ".TRC")
    return make_error(ErrorCode::NotFound,
                      "mocap markers have no built-in humanoid map (marker sets vary from lab to lab): write a "
                      "map that names your markers (points, clusters; see docs/formats.md, \"Marker maps\") and "
                      "pass --map MAP.json",
                      clip.source);
  return make_error(ErrorCode::NotFound,
                    "no map applies: keypoint layout '" + clip.layout +
                        "' has no built-in map and no keypoint is named like a joint; pass --map MAP.json",
                    clip.source);
}

Status PoseOptions::validate() const {
  if (depth == DepthMode::Scale && (!(depth_scale > 0.0) || !std::isfinite(depth_scale)))
    return make_error(ErrorCode::InvalidArgument,
                      "depth scale must be a positive number, got " + std::to_string(depth_scale), "--depth");
  KEYRIG_TRY_STATUS(cleanup.validate());
  return rotation.validate();
}

namespace {

// Depth handling before the solve (filter/depth_repair.hpp, filter/ground.hpp).
// In place: `clip` is replaced only when a depth stage runs (no copy of a long clip otherwise).
Status prepare_depth(keypoints::KeypointClip& clip, DepthMode mode, double scale, double min_confidence) {
  const auto layout = keypoints::layout_from_id(clip.layout);
  const std::vector<int> parents = layout ? keypoints::layout_point_parents(*layout) : std::vector<int>{};
  if (mode == DepthMode::Scale) {
    auto scaled = filter::scale_depth(clip, parents, scale);
    if (!scaled) return scaled.error();
    clip = std::move(*scaled);
    return Ok{};
  }
  if (mode != DepthMode::Auto || parents.size() != static_cast<size_t>(clip.point_count())) return Ok{};
  auto repaired = filter::repair_depth(clip, parents, {.min_confidence = min_confidence},
                                       {.min_confidence = min_confidence, .quantile = 0.6});
  if (!repaired) return repaired.error();
  const filter::Ground ground =
      filter::estimate_ground(*repaired, filter::layout_foot_points(*repaired), {.min_confidence = min_confidence});
  clip = ground.tilt_fitted ? filter::level_ground(*repaired, ground) : std::move(*repaired);
  return Ok{};
}

// Foot lock on the solved poses; rotations written back (joints it moves that the solve did not
// drive, e.g. a foot without toe points, are added to the channels).
Status post_process(const skeleton::Skeleton& skel, const MapChoice& choice, bool lock, solve::SolvedClip& solved,
                    std::vector<std::vector<bool>>& out_contact) {
  const std::vector<filter::LegChain> legs = filter::humanoid_legs(skel, choice.match);
  if (legs.empty()) lock = false;
  if (!lock) return Ok{};
  const size_t frames = solved.times_s.size();
  std::vector<skeleton::Pose> poses(frames);
  for (size_t f = 0; f < frames; ++f) solve::pose_at(skel, solved, static_cast<int>(f), poses[f]);
  std::vector<int> joints = solved.rotation_joints;
  auto add = [&](int j) {
    if (std::find(joints.begin(), joints.end(), j) == joints.end()) joints.push_back(j);
  };
  if (lock) {
    auto report = filter::lock_feet(skel, legs, solved.times_s, poses);
    if (!report) return report.error();
    out_contact = std::move(report->contact);
    for (const filter::LegChain& l : legs) {
      add(l.upper);
      add(l.lower);
      add(l.foot);
    }
  }
  std::sort(joints.begin(), joints.end());
  solved.rotation_joints = joints;
  solved.rotations.resize(frames * joints.size());
  for (size_t f = 0; f < frames; ++f)
    for (size_t k = 0; k < joints.size(); ++k)
      solved.rotations[f * joints.size() + k] = poses[f].local[static_cast<size_t>(joints[k])].rotation;
  return Ok{};
}

bool monocular_layout(const std::string& layout) {
  return layout == "mediapipe33" || layout == "h36m17" || layout == "coco17" || layout == "body25";
}

}  // namespace

Result<PoseResult> pose_clip(const skeleton::Skeleton& skel, const keypoints::KeypointClip& raw_clip,
                             const solve::SolveParams& params, const std::string& map_path,
                             const std::function<void(int, int)>& progress, const PoseOptions& options) {
  // Stream: every stage causal, frame by frame (pipeline/stream_pose.hpp).
  if (options.filter == filter::FilterMode::Stream)
    return pose_clip_stream(skel, raw_clip, params, map_path, progress, options);
  KEYRIG_TRY_STATUS(params.validate());
  KEYRIG_TRY_STATUS(options.validate());
  keypoints::KeypointClip cleaned_clip = raw_clip;
  filter::CleanupParams cleanup = options.cleanup;
  // Points the solver ignores are missing to the cleaning stages too.
  cleanup.outliers.min_confidence = params.min_confidence;
  cleanup.zero_phase.min_confidence = params.min_confidence;
  auto cleaned = filter::cleanup_clip(cleaned_clip, options.filter, cleanup);
  if (!cleaned) return cleaned.error();
  DepthMode depth = options.depth;
  if (depth == DepthMode::Default) depth = monocular_layout(raw_clip.layout) ? DepthMode::Auto : DepthMode::None;
  KEYRIG_TRY_STATUS(prepare_depth(cleaned_clip, depth, options.depth_scale, params.min_confidence));
  const keypoints::KeypointClip& clip = cleaned_clip;
  auto choice = choose_map(skel, clip, map_path);
  if (!choice) return choice.error();
  if (keypoints::has_marker_clusters(choice->map)) {
    auto expanded = keypoints::expand_marker_clusters(choice->map, clip, params.min_confidence);
    if (!expanded) return expanded.error();
    choice->map = std::move(*expanded);
  }
  const math::Mat3* axes = choice->body_axes ? &*choice->body_axes : nullptr;
  auto plan = solve::compile_plan(skel, choice->map, clip.names, axes);
  if (!plan) return plan.error();
  // glTF stores times and values as 32-bit floats: catch what would not survive that here, as
  // an input problem, rather than write an invalid file.
  for (size_t f = 0; f < clip.times_s.size(); ++f) {
    const double t = clip.times_s[f] - clip.times_s.front();
    if (!std::isfinite(static_cast<float>(t)) ||
        (f > 0 && !(static_cast<float>(t) > static_cast<float>(clip.times_s[f - 1] - clip.times_s.front()))))
      return make_error(ErrorCode::Format,
                        "frame " + std::to_string(f) + " at t = " + std::to_string(t) +
                            " s cannot be stored as a distinct 32-bit float time (frame rate too low or too high?)",
                        clip.source);
  }
  // Joint limits act inside the solve, joint by joint, so that each child is solved against its
  // limited parent (clamping afterwards would swing every descendant with its parent).
  const bool limits_on = options.joint_limits.value_or(false) && choice->body_axes.has_value();
  if (limits_on) solve::attach_joint_limits(*plan, filter::humanoid_joint_limits(skel, choice->match, *choice->body_axes));
  auto solved = solve::solve_clip(skel, *plan, clip, params, progress);
  if (!solved) return solved.error();
  for (size_t f = 0; f < solved->root_translations.size(); ++f)
    if (!solved->root_translations[f].cast<float>().allFinite())
      return make_error(ErrorCode::Format,
                        "frame " + std::to_string(f) +
                            ": the root would move beyond 32-bit float range (are the keypoint units right?)",
                        clip.source);
  if (options.filter_rotations && options.filter == filter::FilterMode::Offline) {
    KEYRIG_TRY_STATUS(filter::smooth_rotations_zero_phase(skel, solved->rotation_joints, solved->times_s,
                                                          solved->rotations, options.rotation));
  }
  PoseResult result{std::move(*choice), std::move(*plan), std::move(*solved)};
  result.depth = depth;
  result.cleanup = std::move(*cleaned);
  const bool has_legs = !filter::humanoid_legs(skel, result.map.match).empty();
  const bool builtin = result.map.builtin_humanoid;
  result.feet = options.feet == FeetMode::Default ? (builtin ? FeetMode::Lock : FeetMode::Free) : options.feet;
  if (!has_legs) result.feet = FeetMode::Free;
  result.joint_limits = limits_on;
  KEYRIG_TRY_STATUS(post_process(skel, result.map, result.feet == FeetMode::Lock, result.solved, result.contact));
  result.prepared = std::move(cleaned_clip);
  return result;
}

io::NewAnimation to_new_animation(const solve::SolvedClip& solved, const std::string& name) {
  io::NewAnimation a;
  a.name = name;
  const double t0 = solved.times_s.empty() ? 0.0 : solved.times_s.front();
  for (double t : solved.times_s) a.times_s.push_back(t - t0);
  a.rotation_joints = solved.rotation_joints;
  a.rotations = solved.rotations;
  if (solved.root_joint >= 0) {
    a.translation_joints = {solved.root_joint};
    a.translations = solved.root_translations;
  }
  return a;
}

}  // namespace keyrig::pipeline
