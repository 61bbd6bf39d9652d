#include "keyrig/pipeline/pose_pipeline.hpp"

#include "keyrig/filter/root_from_feet.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>

#include "keyrig/core/parallel.hpp"
#include "keyrig/filter/balance.hpp"
#include "keyrig/filter/depth_gain.hpp"
#include "keyrig/filter/depth_noise.hpp"
#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/filter/foot_level.hpp"
#include "keyrig/filter/foot_lock.hpp"
#include "keyrig/filter/ground.hpp"
#include "keyrig/filter/ground_placement.hpp"
#include "keyrig/filter/joint_limits.hpp"
#include "keyrig/io/joint_map_io.hpp"
#include "keyrig/keypoints/marker_cluster.hpp"
#include "keyrig/keypoints/point_tree.hpp"
#include "keyrig/pipeline/stream_pose.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/skin/lowest_vertex.hpp"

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
    if (!c.match.is_humanoid()) {
      const std::string why =
          c.match.has_core_bones()
              ? "the model was not recognised as a humanoid: its humanoid bones were found (" +
                    std::to_string(c.match.found_count()) + " of " + std::to_string(keypoints::kHumanBoneCount) +
                    ") but its rest pose does not stand (the spine does not rise along +Y: a Z-up model, or a "
                    "quadruped)"
              : "the model was not recognised as a humanoid (" + std::to_string(c.match.found_count()) + " of " +
                    std::to_string(keypoints::kHumanBoneCount) +
                    " humanoid bones found; hips, both upper legs and upper arms and a neck or head are needed)";
      return make_error(ErrorCode::NotFound,
                        why + ", so the built-in " + clip.layout + " map for " + clip.source +
                            " cannot be applied; write a map (start from `keyrig map MODEL`) and pass --map",
                        "");
    }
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
  if (threads < 0)
    return make_error(ErrorCode::InvalidArgument,
                      "threads must be >= 0 (0 = one per hardware thread), got " + std::to_string(threads), "--threads");
  if (depth == DepthMode::Scale && (!(depth_scale > 0.0) || !std::isfinite(depth_scale)))
    return make_error(ErrorCode::InvalidArgument,
                      "depth scale must be a positive number, got " + std::to_string(depth_scale), "--depth");
  if (image_points && filter == filter::FilterMode::Stream)
    return make_error(ErrorCode::InvalidArgument,
                      "image points need the whole clip to fit the camera: use --filter offline or none", "--image-points");
  if (!(stream_memory_s > 0.0))  // NaN too; +inf: unbounded
    return make_error(ErrorCode::InvalidArgument,
                      "stream memory must be a positive number of seconds, got " + std::to_string(stream_memory_s),
                      "stream_memory_s");
  KEYRIG_TRY_STATUS(camera.validate());
  KEYRIG_TRY_STATUS(cleanup.validate());
  return rotation.validate();
}

namespace {

// Depth handling before the solve (filter/depth_repair.hpp, filter/ground.hpp).
// In place: `clip` is replaced only when a depth stage runs (no copy of a long clip otherwise).
// With image points, Auto repairs with a fitted pinhole camera (filter/camera_depth.hpp).
// `model`: the orthographic repair's (calibrated on the clip before the root motion, which does not
// change it) when Auto applies without image points; `tracker` its gain and the raw clip's noise
// ratio (the camera repair measures its own gain along the optical axis).
Status prepare_depth(keypoints::KeypointClip& clip, DepthMode mode, double scale, double min_confidence,
                     int threads, const PoseOptions& options, const std::optional<filter::DepthModel>& model,
                     const filter::TrackerDepth& tracker, std::optional<filter::PinholeCamera>& camera_out,
                     filter::CameraRepairCounts& counts, filter::Ground& floor) {
  const std::vector<int> parents = layout_point_tree(clip);
  if (mode == DepthMode::Scale) {
    auto scaled = filter::scale_depth(clip, parents, scale);
    if (!scaled) return scaled.error();
    clip = std::move(*scaled);
    return Ok{};
  }
  if (mode != DepthMode::Auto || parents.empty()) return Ok{};
  const filter::BoneLengthParams lengths{.min_confidence = min_confidence, .quantile = 0.6, .threads = threads};
  if (options.image_points) {
    filter::CameraFitParams camera = options.camera;
    camera.min_confidence = min_confidence;
    filter::PinholeCamera fitted;
    KEYRIG_TRY_STATUS(filter::repair_depth_camera_in_place(clip, parents, *options.image_points, camera,
                                                           {.min_confidence = min_confidence}, lengths, &fitted,
                                                           &counts, tracker.noise_ratio));
    camera_out = fitted;
  } else if (model) {
    KEYRIG_TRY_STATUS(filter::repair_depth_in_place(clip, *model, tracker, {.min_confidence = min_confidence}));
  }
  floor = filter::estimate_ground(clip, filter::layout_foot_points(clip), {.min_confidence = min_confidence},
                                  filter::balance_directions(clip, {.min_confidence = min_confidence}));
  if (floor.tilt_fitted) filter::level_ground_in_place(clip, floor);
  return Ok{};
}

// The part of `skel` the foot lock works on: every ancestor of each leg's upper joint and each
// upper leg's whole subtree (feet, toes), in `skel`'s order. Joint i of the result is
// `joints[i]` of `skel`; parents and the scene transform above the roots are kept, so world
// transforms of these joints are computed exactly as on the full skeleton.
struct LegSkeleton {
  skeleton::Skeleton skel;
  std::vector<int> joints;
  std::vector<filter::LegChain> legs;
};

Result<LegSkeleton> leg_skeleton(const skeleton::Skeleton& skel, const std::vector<filter::LegChain>& legs) {
  const auto n = static_cast<size_t>(skel.joint_count());
  std::vector<bool> below(n, false), keep(n, false);
  for (const filter::LegChain& l : legs)
    for (int top : {l.upper, l.foot}) {  // a detached foot (an IK target) is not below the upper leg
      below[static_cast<size_t>(top)] = true;
      for (int j = top; j >= 0; j = skel.parent(j)) keep[static_cast<size_t>(j)] = true;
    }
  for (size_t i = 0; i < n; ++i) {  // parents come first: one pass marks whole subtrees
    const int p = skel.parent(static_cast<int>(i));
    if (p >= 0 && below[static_cast<size_t>(p)]) below[i] = true;
    if (below[i]) keep[i] = true;
  }
  LegSkeleton out;
  std::vector<int> sub_of(n, -1);
  skeleton::SkeletonDesc desc;
  desc.where = "foot lock legs";
  for (size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    const int j = static_cast<int>(i);
    sub_of[i] = static_cast<int>(out.joints.size());
    out.joints.push_back(j);
    skeleton::JointDesc d;
    d.name = skel.name(j);
    d.parent = skel.parent(j) < 0 ? -1 : sub_of[static_cast<size_t>(skel.parent(j))];
    d.rest_local = skel.rest_local(j);
    d.joint_from_bind = skel.joint_from_bind(j);
    d.world_from_root_parent = skel.world_from_root_parent(j);
    d.tail_local = skel.tail_local(j);
    d.source_index = skel.source_index(j);
    desc.joints.push_back(std::move(d));
  }
  auto built = skeleton::build_skeleton(desc);
  if (!built) return built.error();
  out.skel = std::move(*built);
  for (const filter::LegChain& l : legs)
    out.legs.push_back({sub_of[static_cast<size_t>(l.upper)], sub_of[static_cast<size_t>(l.lower)],
                        sub_of[static_cast<size_t>(l.foot)], l.foot_detached});
  return out;
}

// Ground placement and foot lock on the solved poses. Placement: one vertical offset of the root
// (and of attached joints whose parents do not move with it) from the foot joints' tracks
// (filter::ground_offset; per frame with `held_lift`, below), written to `solved`. Lock: rotations written back (joints it moves that
// the solve did not drive, e.g. a foot without toe points, are added to the channels). The poses
// handed to filter::lock_feet hold only the leg skeleton's joints (leg_skeleton): the foot lock
// reads and writes nothing else, and 216,000 full poses would take hundreds of megabytes.
// `held_lift` (a source whose centre is held in 3D: filter::held_ground_offsets; empty: one offset
// for the clip): the subject's lowest ankle above its standing height per frame; out_offset is
// then the median of the per-frame offsets.
Status post_process(const skeleton::Skeleton& skel, const MapChoice& choice, const solve::SolvePlan& plan, bool place,
                    std::optional<double> rest_sole_height_m, bool lock, int threads, std::span<const double> held_lift,
                    solve::SolvedClip& solved, double& out_offset, std::vector<std::vector<bool>>& out_contact) {
  const std::vector<filter::LegChain> full_legs = filter::humanoid_legs(skel, choice.match);
  if (full_legs.empty()) lock = place = false;
  if (!lock && !place) return Ok{};
  auto sub = leg_skeleton(skel, full_legs);
  if (!sub) return sub.error();
  const size_t frames = solved.times_s.size();
  const size_t nd = solved.rotation_joints.size();
  // Where each leg-skeleton joint takes its solved value from (as solve::pose_at does).
  const size_t nt = solved.translation_joints.size();  // detached feet moved with their lower legs
  std::vector<int> channel_of(sub->joints.size(), -1), translation_of(sub->joints.size(), -1);
  int root_sub = -1;
  for (size_t i = 0; i < sub->joints.size(); ++i) {
    for (size_t k = 0; k < nd; ++k)
      if (solved.rotation_joints[k] == sub->joints[i]) channel_of[i] = static_cast<int>(k);
    for (size_t k = 0; k < nt; ++k)
      if (solved.translation_joints[k] == sub->joints[i]) translation_of[i] = static_cast<int>(k);
    if (sub->joints[i] == solved.root_joint) root_sub = static_cast<int>(i);
  }
  std::vector<math::Transform> rest;  // the full skeleton's rest values, bit for bit
  for (int j : sub->joints) rest.push_back(skel.rest_local(j));
  std::vector<skeleton::Pose> poses(frames);
  parallel_for(frames, threads, [&](size_t begin, size_t end) {
    for (size_t f = begin; f < end; ++f) {
      std::vector<math::Transform>& local = poses[f].local;
      local = rest;
      for (size_t i = 0; i < local.size(); ++i)
        if (channel_of[i] >= 0) local[i].rotation = solved.rotations[f * nd + static_cast<size_t>(channel_of[i])];
      for (size_t i = 0; i < local.size(); ++i)
        if (translation_of[i] >= 0)
          local[i].translation = solved.translations[f * nt + static_cast<size_t>(translation_of[i])];
      if (root_sub >= 0) local[static_cast<size_t>(root_sub)].translation = solved.root_translations[f];
    }
  });
  if (place && root_sub >= 0) {
    std::vector<std::vector<math::Vec3>> tracks(sub->legs.size(), std::vector<math::Vec3>(frames));
    parallel_for(frames, threads, [&](size_t begin, size_t end) {
      std::vector<math::Mat4> world(sub->joints.size());
      for (size_t f = begin; f < end; ++f) {
        skeleton::compute_world(sub->skel, poses[f].local, world);
        for (size_t k = 0; k < sub->legs.size(); ++k)
          tracks[k][f] = math::translation_of(world[static_cast<size_t>(sub->legs[k].foot)]);
      }
    });
    const double standing = filter::standing_foot_height(skel, full_legs, rest_sole_height_m);
    std::vector<double> offsets;
    if (held_lift.size() == frames && std::isfinite(standing))
      offsets = filter::held_ground_offsets(tracks, standing, held_lift, solved.root_scale);
    if (!offsets.empty()) {
      std::vector<double> sorted = offsets;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(frames / 2), sorted.end());
      out_offset = sorted[frames / 2];
    } else {
      out_offset = filter::ground_offset(tracks, standing);
      offsets.assign(frames, out_offset);
    }
    // The root and each translated joint with no moving ancestor (an IK-target foot under the
    // armature, not under the hips) move by the offset; their parents keep their rest transforms
    // (joints above the root and off the driven tree are not posed by the solve: solve.hpp).
    for (int j : filter::joints_moved_by_root_offset(skel, solved.root_joint, solved.translation_joints)) {
      assert(skel.parent(j) < 0 || std::find(solved.rotation_joints.begin(), solved.rotation_joints.end(),
                                             skel.parent(j)) == solved.rotation_joints.end());  // at rest on every frame
      const math::Vec3 shift_per_m = filter::local_shift(filter::rest_world_from_parent(skel, j), math::Vec3::UnitY());
      if (j == solved.root_joint) {
        for (size_t f = 0; f < frames; ++f) {
          solved.root_translations[f] += offsets[f] * shift_per_m;
          poses[f].local[static_cast<size_t>(root_sub)].translation += offsets[f] * shift_per_m;
        }
        continue;
      }
      const auto k = static_cast<size_t>(
          std::find(solved.translation_joints.begin(), solved.translation_joints.end(), j) - solved.translation_joints.begin());
      for (size_t f = 0; f < frames; ++f) solved.translations[f * nt + k] += offsets[f] * shift_per_m;
      for (size_t i = 0; i < sub->joints.size(); ++i)
        if (translation_of[i] == static_cast<int>(k))
          for (size_t f = 0; f < frames; ++f) poses[f].local[i].translation += offsets[f] * shift_per_m;
    }
  }
  if (!lock) return Ok{};
  // Feet with no keypoints of their own kept level under the lock (feet_to_level).
  const std::vector<bool> level = feet_to_level(skel, full_legs, plan);
  const filter::FootLeveller leveller(sub->skel, sub->legs, level);
  if (!leveller.empty())
    parallel_for(frames, threads, [&](size_t begin, size_t end) {
      for (size_t f = begin; f < end; ++f) leveller.apply(poses[f]);
    });
  auto report = filter::lock_feet(sub->skel, sub->legs, solved.times_s, poses,
                                  filter::FootLockParams::for_rig(skel, full_legs));
  if (!report) return report.error();
  out_contact = std::move(report->contact);
  std::vector<int> joints = solved.rotation_joints;
  for (const filter::LegChain& l : full_legs)
    for (int j : {l.upper, l.lower, l.foot})
      if (std::find(joints.begin(), joints.end(), j) == joints.end()) joints.push_back(j);
  std::sort(joints.begin(), joints.end());
  // Per new channel: the leg-skeleton joint that holds it, or the old channel.
  const size_t nj = joints.size();
  std::vector<int> from_sub(nj, -1), from_old(nj, -1);
  for (size_t k = 0; k < nj; ++k) {
    for (size_t i = 0; i < sub->joints.size(); ++i)
      if (sub->joints[i] == joints[k]) from_sub[k] = static_cast<int>(i);
    for (size_t c = 0; c < nd; ++c)
      if (solved.rotation_joints[c] == joints[k]) from_old[k] = static_cast<int>(c);
  }
  // In place, last frame first: channel k of frame f lands at or after where it was read from
  // (joints only get added, in sorted order), never over a value still to be read.
  solved.rotations.resize(frames * nj);
  for (size_t f = frames; f-- > 0;)
    for (size_t k = nj; k-- > 0;)
      solved.rotations[f * nj + k] = from_sub[k] >= 0 ? poses[f].local[static_cast<size_t>(from_sub[k])].rotation
                                                      : solved.rotations[f * nd + static_cast<size_t>(from_old[k])];
  solved.rotation_joints = joints;
  for (size_t i = 0; i < sub->joints.size(); ++i)
    if (translation_of[i] >= 0)
      for (size_t f = 0; f < frames; ++f)
        solved.translations[f * nt + static_cast<size_t>(translation_of[i])] = poses[f].local[i].translation;
  return Ok{};
}

// Attached joints (detached feet) put back on their virtual parents after the rotation filter
// moved those: solve::follow_attachments frame by frame, written back to the solved channels.
void follow_attachments(const skeleton::Skeleton& skel, const solve::SolvePlan& plan, solve::SolvedClip& solved) {
  if (plan.attachments.empty()) return;
  skeleton::Pose pose;
  std::vector<math::Mat4> world(static_cast<size_t>(skel.joint_count()));
  const size_t nr = solved.rotation_joints.size(), nt = solved.translation_joints.size();
  for (size_t f = 0; f < solved.times_s.size(); ++f) {
    solve::pose_at(skel, solved, static_cast<int>(f), pose);
    solve::follow_attachments(skel, plan, pose, world);
    for (size_t k = 0; k < nr; ++k)
      solved.rotations[f * nr + k] = pose.local[static_cast<size_t>(solved.rotation_joints[k])].rotation;
    for (size_t k = 0; k < nt; ++k)
      solved.translations[f * nt + k] = pose.local[static_cast<size_t>(solved.translation_joints[k])].translation;
  }
}

}  // namespace

Result<PosePlan> plan_pose(const skeleton::Skeleton& skel, const keypoints::KeypointClip& clip,
                           const std::string& map_path, double min_confidence, const PoseOptions& options) {
  auto choice = choose_map(skel, clip, map_path);
  if (!choice) return choice.error();
  if (keypoints::has_marker_clusters(choice->map)) {
    auto expanded = keypoints::expand_marker_clusters(choice->map, clip, min_confidence);
    if (!expanded) return expanded.error();
    choice->map = std::move(*expanded);
  }
  const math::Mat3* axes = choice->body_axes ? &*choice->body_axes : nullptr;
  auto plan = solve::compile_plan(skel, choice->map, clip.names, axes);
  if (!plan) return plan.error();
  // Humanoid feet that are not below their lower legs (IK targets) move with them.
  std::vector<std::pair<int, int>> attach;
  for (const keypoints::DetachedBone& d : keypoints::detached_leg_bones(skel, choice->match))
    attach.emplace_back(d.joint, d.follows);
  KEYRIG_TRY_STATUS(solve::attach_joints(*plan, skel, attach));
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
  JointLimitMode limits = options.joint_limits;
  if (limits == JointLimitMode::Default) limits = choice->builtin_humanoid ? JointLimitMode::Hinges : JointLimitMode::Off;
  if (!choice->body_axes) limits = JointLimitMode::Off;
  if (limits != JointLimitMode::Off)
    solve::attach_joint_limits(*plan, filter::humanoid_joint_limits(skel, choice->match, *choice->body_axes,
                                                                    limits == JointLimitMode::All
                                                                        ? filter::HumanoidLimitSet::All
                                                                        : filter::HumanoidLimitSet::Hinges));
  return PosePlan{std::move(*choice), std::move(*plan), limits};
}

RootMotion resolve_root_motion(RootMotion requested, const std::string& layout) {
  if (requested != RootMotion::Default) return requested;
  return resolve_depth(DepthMode::Default, layout) == DepthMode::Auto ? RootMotion::Default : RootMotion::Keep;
}

std::vector<int> layout_point_tree(const keypoints::KeypointClip& clip) {
  const auto layout = keypoints::layout_from_id(clip.layout);
  std::vector<int> parents = layout ? keypoints::layout_point_parents(*layout) : std::vector<int>{};
  if (parents.size() != static_cast<size_t>(clip.point_count())) parents.clear();
  return parents;
}

DepthMode resolve_depth(DepthMode requested, const std::string& layout) {
  if (requested != DepthMode::Default) return requested;
  const bool monocular = layout == "mediapipe33" || layout == "h36m17" || layout == "coco17" || layout == "body25";
  return monocular ? DepthMode::Auto : DepthMode::None;
}

FeetMode resolve_feet(FeetMode requested, const skeleton::Skeleton& skel, const MapChoice& map) {
  if (filter::humanoid_legs(skel, map.match).empty()) return FeetMode::Free;
  if (requested != FeetMode::Default) return requested;
  return map.builtin_humanoid ? FeetMode::Lock : FeetMode::Free;
}

std::vector<bool> feet_to_level(const skeleton::Skeleton& skel, const std::vector<filter::LegChain>& legs,
                                const solve::SolvePlan& plan) {
  const double lowest = filter::lowest_rest_foot_height(skel, legs);
  std::vector<bool> level;
  for (const filter::LegChain& l : legs)
    level.push_back(!std::binary_search(plan.driven_joints.begin(), plan.driven_joints.end(), l.foot) &&
                    filter::lowest_rest_foot_height(skel, {l}) <= lowest + 0.05);
  return level;
}

GroundMode resolve_ground(GroundMode requested, const skeleton::Skeleton& skel, const MapChoice& map, bool has_sole) {
  if (filter::humanoid_legs(skel, map.match).empty()) return GroundMode::Keep;
  if (requested != GroundMode::Default) return requested;
  return map.builtin_humanoid && has_sole ? GroundMode::Place : GroundMode::Keep;
}

std::optional<double> rest_sole_height(const skeleton::Skeleton& skel, std::span<const skin::SkinnedMesh> meshes) {
  const std::vector<filter::LegChain> legs = filter::humanoid_legs(skel, keypoints::match_humanoid(skel));
  if (legs.empty()) return std::nullopt;
  if (meshes.empty()) {
    // No skin: the toes (joints below a foot) stand on the floor; not their bone ends, a leaf's
    // is a guess (Bandai's toes end in an End Site of zero length). A foot without toes (CMU's
    // ankles in video2bvh's skeleton) stands kAnkleHeightOfLeg of its leg above the floor.
    constexpr double kAnkleHeightOfLeg = 0.08;  // ankle 0.039 of stature, hip to ankle 0.49 (Drillis & Contini)
    auto y = [&](int j) { return math::translation_of(skel.rest_world()[static_cast<size_t>(j)]).y(); };
    const std::vector<bool> feet = filter::foot_joints(skel, legs);
    double lowest = std::numeric_limits<double>::infinity();
    for (const filter::LegChain& l : legs) {
      double toes = std::numeric_limits<double>::infinity();
      for (int j = l.foot + 1; j < skel.joint_count(); ++j)  // parents first: descendants follow
        for (int p = skel.parent(j); p >= 0 && feet[static_cast<size_t>(j)]; p = skel.parent(p))
          if (p == l.foot) {
            toes = std::min(toes, y(j));
            break;
          }
      lowest = std::min(lowest, std::isfinite(toes) ? toes : y(l.foot) - kAnkleHeightOfLeg * (y(l.upper) - y(l.foot)));
    }
    if (std::isfinite(lowest)) return lowest;
    return std::nullopt;
  }
  if (auto soles = skin::lowest_vertex_height(skel, meshes, skel.rest_world(), filter::foot_joints(skel, legs)))
    return soles;
  return skin::lowest_vertex_height(skel, meshes, skel.rest_world());
}

Status check_root_range(const solve::SolvedClip& solved, const std::string& source) {
  for (size_t f = 0; f < solved.root_translations.size(); ++f)
    if (!solved.root_translations[f].cast<float>().allFinite())
      return make_error(ErrorCode::Format,
                        "frame " + std::to_string(f) +
                            ": the root would move beyond 32-bit float range (are the keypoint units right?)",
                        source);
  return Ok{};
}

Status check_something_posed(const solve::SolvedClip& solved, const std::string& source, double min_confidence) {
  const solve::FrameReport& t = solved.totals;
  if (solved.times_s.empty() || t.wahba + t.swing + t.fallback + t.continued > 0) return Ok{};
  char threshold[32];
  std::snprintf(threshold, sizeof threshold, "%g", min_confidence);
  return make_error(ErrorCode::NotFound,
                    "no frame has confident keypoints for the map's bones (every point missing or below the "
                    "confidence threshold " + std::string(threshold) + ", --confidence): nothing to pose",
                    source);
}

Result<PoseResult> pose_clip(const skeleton::Skeleton& skel, const keypoints::KeypointClip& raw_clip,
                             const solve::SolveParams& params, const std::string& map_path,
                             const std::function<void(int, int)>& progress, const PoseOptions& options) {
  // Stream: every stage causal, frame by frame (pipeline/stream_pose.hpp); no copy needed.
  if (options.filter == filter::FilterMode::Stream)
    return pose_clip_stream(skel, raw_clip, params, map_path, progress, options);
  KEYRIG_TRY_STATUS(params.validate());
  KEYRIG_TRY_STATUS(options.validate());
  return pose_clip(skel, keypoints::KeypointClip(raw_clip), params, map_path, progress, options);
}

Result<PoseResult> pose_clip(const skeleton::Skeleton& skel, keypoints::KeypointClip&& raw_clip,
                             const solve::SolveParams& solve_params, const std::string& map_path,
                             const std::function<void(int, int)>& progress, const PoseOptions& options) {
  if (options.filter == filter::FilterMode::Stream)
    return pose_clip_stream(skel, raw_clip, solve_params, map_path, progress, options);
  KEYRIG_TRY_STATUS(solve_params.validate());
  KEYRIG_TRY_STATUS(options.validate());
  const int threads = resolve_threads(options.threads);
  solve::SolveParams params = solve_params;
  params.threads = threads;
  // Cleaned in place: the caller's clip was copied (const& overload) or handed over.
  keypoints::KeypointClip cleaned_clip = std::move(raw_clip);
  const DepthMode depth = resolve_depth(options.depth, cleaned_clip.layout);
  const std::vector<int> parents = layout_point_tree(cleaned_clip);
  const bool tree = !parents.empty();
  // Image points only repair depth (Auto) on a monocular layout's bone tree: never ignored silently.
  if (options.image_points && (depth != DepthMode::Auto || !tree))
    return make_error(ErrorCode::InvalidArgument,
                      "image points repair the depth (depth auto) of MediaPipe, Human3.6M, COCO or BODY_25 keypoints; " +
                          (depth != DepthMode::Auto ? std::string("with depth none (--depth none, the default for .bvh "
                                                                  "clips and markers) or a depth scale")
                                                    : cleaned_clip.source + " (layout '" + cleaned_clip.layout + "')") +
                          " they would be ignored",
                      "--image-points");
  // The tracker's depth noise against its across noise, on its jitter before the cleaning smooths it.
  filter::TrackerDepth tracker;
  if (depth == DepthMode::Auto && tree)
    tracker.noise_ratio = filter::estimate_depth_noise_ratio(cleaned_clip, parents, math::Vec3::UnitZ(), params.min_confidence);
  // Root motion from the feet (RootMotion::Default: when the source's own centre stays in place
  // over the whole clip), decided on the input as given: cleaning, depth repair and levelling move
  // the centre.
  const RootMotion root_motion = resolve_root_motion(options.root_motion, cleaned_clip.layout);
  const filter::HeldCentre source_held = root_motion == RootMotion::Keep
                                             ? filter::HeldCentre::None
                                             : filter::watch_held_centre(cleaned_clip, params.min_confidence);
  filter::CleanupParams cleanup = options.cleanup;
  // Points the solver ignores are missing to the cleaning stages too.
  cleanup.outliers.min_confidence = params.min_confidence;
  cleanup.zero_phase.min_confidence = params.min_confidence;
  cleanup.zero_phase.threads = threads;
  auto cleaned = filter::cleanup_clip(cleaned_clip, options.filter, cleanup);
  if (!cleaned) return cleaned.error();
  // The depth stage's model and gain, made before the root motion (which moves whole frames: the
  // bones and their lengths do not change), so that the feet measure steps towards the camera with
  // the depth the repair will give them.
  std::optional<filter::DepthModel> depth_model;
  if (depth == DepthMode::Scale) tracker.gain = options.depth_scale;
  if (depth == DepthMode::Auto && tree) {
    auto model = filter::calibrate_depth_model(
        cleaned_clip, parents, {.min_confidence = params.min_confidence, .quantile = 0.6, .threads = threads});
    if (!model) return model.error();
    tracker.gain = filter::estimate_depth_gain(cleaned_clip, *model, math::Vec3::UnitZ(), params.min_confidence);
    if (!options.image_points) depth_model = std::move(*model);
  }
  // Before the depth stage, on the depth the tracker gives (steps along it × the gain): the repair
  // used to amplify depth noise near the camera plane, which the feet took for steps, and the
  // levelling after it needs the subject moved already (the whole frame moved commutes with the
  // repair).
  double root_travel_m = 0.0;
  if (root_motion != RootMotion::Keep) {
    auto travel = filter::add_root_from_feet(cleaned_clip, {.min_confidence = params.min_confidence},
                                             root_motion == RootMotion::Feet, tracker.gain, source_held);
    if (!travel) return travel.error();
    root_travel_m = *travel;
  }
  std::optional<filter::PinholeCamera> camera;
  filter::CameraRepairCounts camera_counts;
  filter::Ground floor;
  KEYRIG_TRY_STATUS(prepare_depth(cleaned_clip, depth, options.depth_scale, params.min_confidence, threads, options,
                                  depth_model, tracker, camera, camera_counts, floor));
  const keypoints::KeypointClip& clip = cleaned_clip;
  auto planned = plan_pose(skel, clip, map_path, params.min_confidence, options);
  if (!planned) return planned.error();
  auto solved = solve::solve_clip(skel, planned->plan, clip, params, progress);
  if (!solved) return solved.error();
  KEYRIG_TRY_STATUS(check_something_posed(*solved, clip.source, params.min_confidence));
  KEYRIG_TRY_STATUS(check_root_range(*solved, clip.source));
  if (options.filter_rotations && options.filter == filter::FilterMode::Offline) {
    filter::RotationFilterParams rotation = options.rotation;
    rotation.threads = threads;
    KEYRIG_TRY_STATUS(filter::smooth_rotations_zero_phase(skel, solved->rotation_joints, solved->times_s,
                                                          solved->rotations, rotation));
  }
  if (options.filter_rotations && options.filter != filter::FilterMode::None)
    follow_attachments(skel, planned->plan, *solved);
  PoseResult result;
  result.map = std::move(planned->map);
  result.plan = std::move(planned->plan);
  result.solved = std::move(*solved);
  result.depth = depth;
  result.root_travel_m = root_travel_m;
  result.tracker_depth = tracker;
  result.floor = floor;
  if (camera) {  // the camera repair measured its own along the optical axis
    result.tracker_depth.gain = camera_counts.depth_gain;
    result.tracker_depth.noise_ratio = camera_counts.noise_ratio;
  }
  result.camera = camera;
  result.camera_counts = camera_counts;
  result.cleanup = std::move(*cleaned);
  result.feet = resolve_feet(options.feet, skel, result.map);
  result.joint_limits = planned->joint_limits;
  result.ground =
      resolve_ground(options.ground, skel, result.map, options.rest_sole_height_m.has_value());
  // A source held in 3D has no root height of its own: the rig's feet are placed per frame.
  const std::vector<double> held_lift =
      source_held == filter::HeldCentre::Full ? filter::ankle_lift(clip, params.min_confidence) : std::vector<double>{};
  KEYRIG_TRY_STATUS(post_process(skel, result.map, result.plan, result.ground == GroundMode::Place, options.rest_sole_height_m,
                                 result.feet == FeetMode::Lock, threads, held_lift, result.solved, result.ground_offset_m,
                                 result.contact));
  // The foot lock and the leveller rewrite leg rotations as products of their own, either sign.
  solve::keep_sign_continuity(result.solved);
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
  // Translations: the root's, then the attached joints' (feet that are IK targets), per frame.
  if (solved.root_joint >= 0) a.translation_joints = {solved.root_joint};
  a.translation_joints.insert(a.translation_joints.end(), solved.translation_joints.begin(),
                              solved.translation_joints.end());
  const size_t nt = solved.translation_joints.size();
  if (!a.translation_joints.empty())
    for (size_t f = 0; f < solved.times_s.size(); ++f) {
      if (solved.root_joint >= 0) a.translations.push_back(solved.root_translations[f]);
      for (size_t k = 0; k < nt; ++k) a.translations.push_back(solved.translations[f * nt + k]);
    }
  return a;
}

}  // namespace keyrig::pipeline
