#include "keyrig/pipeline/pose_pipeline.hpp"

#include <cmath>

#include "keyrig/io/joint_map_io.hpp"
#include "keyrig/keypoints/marker_cluster.hpp"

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

Result<PoseResult> pose_clip(const skeleton::Skeleton& skel, const keypoints::KeypointClip& clip,
                             const solve::SolveParams& params, const std::string& map_path,
                             const std::function<void(int, int)>& progress) {
  KEYRIG_TRY_STATUS(params.validate());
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
  auto solved = solve::solve_clip(skel, *plan, clip, params, progress);
  if (!solved) return solved.error();
  for (size_t f = 0; f < solved->root_translations.size(); ++f)
    if (!solved->root_translations[f].cast<float>().allFinite())
      return make_error(ErrorCode::Format,
                        "frame " + std::to_string(f) +
                            ": the root would move beyond 32-bit float range (are the keypoint units right?)",
                        clip.source);
  return PoseResult{std::move(*choice), std::move(*plan), std::move(*solved)};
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
