#include "keyrig/pipeline/stream_pose.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/filter/foot_level.hpp"
#include "keyrig/filter/ground_placement.hpp"
#include "keyrig/keypoints/frame_rate.hpp"
#include "keyrig/keypoints/layouts.hpp"
#include "keyrig/keypoints/point_tree.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::pipeline {

StreamPoser::StreamPoser(const skeleton::Skeleton& skel, const solve::SolvePlan& plan,
                         const solve::SolveParams& params, StreamPoseConfig config)
    : skel_(&skel),
      plan_(&plan),
      params_(params),
      config_(std::move(config)),
      cleanup_(config_.point_names, config_.frame_time_s, config_.cleanup),
      ws_(skel),
      world_(static_cast<size_t>(skel.joint_count())) {
  const size_t n = config_.point_names.size();
  // Seconds as frames at the nominal rate.
  const double frames_per_s = 1.0 / std::max(config_.frame_time_s, 1e-6);
  // memory_s in frames, at least 64; +inf (or anything beyond 1e15 frames): unbounded.
  const double memory_frames = config_.memory_s * frames_per_s;
  memory_frames_ = memory_frames >= 1e15 ? std::numeric_limits<long>::max()
                   : memory_frames >= 64.0 ? std::lround(memory_frames)
                                           : 64L;  // NaN too
  const size_t capacity = memory_frames_ == std::numeric_limits<long>::max() ? 0 : static_cast<size_t>(memory_frames_);
  place_quantile_ = filter::RunningQuantile(filter::GroundPlacementParams{}.quantile, capacity);  // as offline
  ankle_quantile_ = filter::RunningQuantile(filter::GroundPlacementParams{}.quantile, capacity);
  ankles_ = filter::ankle_points(config_.point_names);
  if (config_.depth == DepthMode::Auto && config_.point_parents.size() == n) {
    bones_ = keypoints::point_tree_bones(config_.point_parents);
    filter::BoneLengths none;
    none.bones = bones_;
    none.length_m.assign(bones_.size(), std::nan(""));
    depth_model_ = filter::make_depth_model(config_.point_parents, none);
    bone_quantiles_.assign(bones_.size(), filter::RunningQuantile(0.6, capacity));  // as offline (docs/feet-and-depth.md)
    depth_noise_.emplace(config_.point_parents, math::Vec3::UnitZ(), params_.min_confidence);
    provisional_floor_ = filter::RunningQuantile(0.5, capacity);
    previous_points_.assign(n, math::Vec3::Zero());
    keypoints::KeypointClip names_only;
    names_only.names = config_.point_names;
    const std::vector<int> feet = filter::layout_foot_points(names_only);
    feet_in_clip_ = feet;
    for (size_t k = 0; k < feet.size(); ++k) {
      foot_points_.push_back(static_cast<int>(k));
      ground_history_.names.push_back(config_.point_names[static_cast<size_t>(feet[k])]);
    }
    ground_history_.fps = config_.frame_time_s > 0.0 ? 1.0 / config_.frame_time_s : 0.0;
    balance_points_ = filter::balance_points(config_.point_names);
  } else if (config_.depth == DepthMode::Auto) {
    config_.depth = DepthMode::None;  // no point tree: nothing to repair (as pose_clip)
  }
  if (config_.depth == DepthMode::Scale && !config_.point_parents.empty())
    depth_root_ = keypoints::point_tree_order(config_.point_parents).front();
  chain_quantiles_.assign(plan.length_pairs.size(), filter::RunningQuantile(0.5, capacity));
  chain_medians_.assign(plan.length_pairs.size(), std::nan(""));
  if (config_.filter_rotations) {
    rotation_filter_.emplace(skel, plan.driven_joints, config_.rotation);
    driven_scratch_.resize(plan.driven_joints.size());
  }
  if (!config_.legs.empty()) {
    for (size_t k = 0; k < config_.legs.size(); ++k) {
      detectors_.emplace_back(config_.lock.contact, 0.0);
      floor_quantiles_.emplace_back(0.05, capacity);  // floor_height_of's 5th percentile, over the frames so far
    }
    floors_.assign(config_.legs.size(), std::nan(""));
    if (!config_.level_feet.empty()) leveller_.emplace(skel, config_.legs, config_.level_feet);
    locker_.emplace(skel, config_.legs, config_.lock.release_frames,
                    config_.lock.max_release_speed_mps * config_.frame_time_s,
                    config_.lock.max_release_bend_speed_dps * std::numbers::pi / 180.0 * config_.frame_time_s);
  }
  contact_.assign(config_.legs.size(), false);
  if (config_.root_from_feet) {
    filter::RootFromFeetParams root = config_.root;
    root.min_confidence = params_.min_confidence;
    root_from_feet_.emplace(config_.point_names, root, capacity);
    root_watch_.emplace(config_.point_names, 0.01, params_.min_confidence);
  }
  if (!config_.place_feet.empty() && plan.has_root_point && plan.root_joint >= 0) {
    // As post_process (pose_pipeline.cpp): the root and the IK-target feet not below it.
    std::vector<int> translated;
    for (const solve::SolvePlan::Attachment& at : plan.attachments) translated.push_back(at.joint);
    place_joints_ = filter::joints_moved_by_root_offset(skel, plan.root_joint, translated);
    for (int j : place_joints_)
      place_shift_per_m_.push_back(filter::local_shift(filter::rest_world_from_parent(skel, j), math::Vec3::UnitY()));
    place_min_samples_ = std::max(1L, std::lround(config_.place_after_s * frames_per_s));
  }
}

void StreamPoser::place(std::span<const math::Vec3> points, std::span<const float> confidence, bool held,
                        skeleton::Pose& pose) {
  // A frame whose root point is not confident holds the root (the rest height before the subject
  // is first seen): its feet say nothing about the floor, and the quantile forgets only slowly.
  bool root_seen = true;
  for (int i = 0; i < plan_->root_point.count; ++i)
    root_seen = root_seen && confidence[static_cast<size_t>(plan_->point_indices[static_cast<size_t>(plan_->root_point.begin + i)])] >=
                                 static_cast<float>(params_.min_confidence);
  double lowest = std::numeric_limits<double>::infinity();  // world_: the pose before the offset (push)
  for (int foot : config_.place_feet) lowest = std::min(lowest, math::translation_of(world_[static_cast<size_t>(foot)]).y());
  if (root_seen && std::isfinite(lowest)) place_quantile_.add(lowest - config_.place_standing_height_m);
  // A source held in 3D has no root height of its own: its rig's lowest foot goes where the
  // subject's lowest ankle is above its standing height so far (× the root scale), on every frame.
  const double ankle = filter::lowest_ankle(points, confidence, ankles_, params_.min_confidence);
  if (held && std::isfinite(ankle)) ankle_quantile_.add(ankle);
  held_placement_ = held && ankles_[0] >= 0 && ankles_[1] >= 0;
  if (held_placement_) {
    if (root_seen && std::isfinite(lowest) && std::isfinite(ankle))
      offset_ = config_.place_standing_height_m + root_scale_ * (ankle - ankle_quantile_.value()) - lowest;
  } else if (place_quantile_.count() >= place_min_samples_) {
    const double step = config_.place_speed_mps * config_.frame_time_s;
    offset_ += std::clamp(-place_quantile_.value() - offset_, -step, step);
  }
  for (size_t i = 0; i < place_joints_.size(); ++i)
    pose.local[static_cast<size_t>(place_joints_[i])].translation += offset_ * place_shift_per_m_[i];
}

void StreamPoser::prepare_depth(double t_s, std::span<math::Vec3> points, std::span<const float> confidence) {
  if (config_.depth == DepthMode::Scale) {
    filter::scale_depth_frame(depth_root_, config_.depth_scale, math::Vec3::UnitZ(), points);
    return;
  }
  if (config_.depth != DepthMode::Auto) return;
  const auto min_conf = static_cast<float>(params_.min_confidence);
  for (size_t b = 0; b < bones_.size(); ++b) {
    const auto [pa, pb] = bones_[b];
    const auto ua = static_cast<size_t>(pa), ub = static_cast<size_t>(pb);
    if (confidence[ua] < min_conf || confidence[ub] < min_conf) continue;
    if (!points[ua].allFinite() || !points[ub].allFinite()) continue;
    bone_quantiles_[b].add((points[ub] - points[ua]).norm());
    depth_model_.length_m[ub] = bone_quantiles_[b].value();
  }
  depth_gain_.add_frame(depth_model_, math::Vec3::UnitZ(), params_.min_confidence, points, confidence);
  filter::repair_depth_frame(depth_model_, {.min_confidence = params_.min_confidence}, tracker_depth(), confidence, points,
                             have_previous_ ? std::span<const math::Vec3>(previous_points_) : std::span<const math::Vec3>{});
  std::copy(points.begin(), points.end(), previous_points_.begin());
  have_previous_ = true;
  // The floor from the repaired frames so far, refitted each time their number doubles (grows by
  // a quarter while settling; causal, linear time overall); levelled as offline only when a tilt
  // was fitted, later refits approached at level_speed_mps (StreamPoseConfig) instead of jumped to. Once memory_frames_
  // are held, the older half is dropped after each fit, so later fits (every memory_frames_ / 2)
  // see the last memory_frames_.
  if (feet_in_clip_.empty()) return;
  const bool settling = static_cast<double>(depth_frames_++) * config_.frame_time_s < config_.level_settle_s;
  keypoints::KeypointClip& h = ground_history_;
  h.times_s.push_back(t_s);
  for (int fp : feet_in_clip_) {
    h.positions.push_back(points[static_cast<size_t>(fp)]);
    h.confidence.push_back(confidence[static_cast<size_t>(fp)]);
  }
  balance_history_.push_back(filter::balance_direction(balance_points_, points, confidence,
                                                       {.min_confidence = params_.min_confidence}));
  if (!levelling_) {
    // Until the first fit: the floor at the median height of each frame's lowest foot point, a
    // shift only (the fit's own fallback statistic), so that a tracker whose floor is a metre off
    // (MediaPipe's world landmarks are about the hips) does not put the rig, and the running
    // estimates after this stage (placement, foot floors), a metre off until then.
    double lowest = std::numeric_limits<double>::infinity();
    for (int fp : feet_in_clip_) {
      const size_t i = static_cast<size_t>(fp);
      if (confidence[i] >= min_conf && points[i].allFinite()) lowest = std::min(lowest, points[i].y());
    }
    if (std::isfinite(lowest)) provisional_floor_.add(lowest);
    if (provisional_floor_.count() > 0) levelled_from_tracker_.translation = math::Vec3(0.0, -provisional_floor_.value(), 0.0);
  }
  if (static_cast<long>(h.times_s.size()) >= next_ground_fit_) {
    const bool first_attempt = next_ground_fit_ == kFirstGroundFit;
    const filter::Ground ground = filter::estimate_ground(h, foot_points_, {.min_confidence = params_.min_confidence},
                                                         balance_history_, levelled_ground_.balance_up);
    // A refit that finds no tilt (too few standing foot samples in the window: running, feet out
    // of view) keeps the last fitted floor rather than sliding back to no levelling. Only the
    // first attempt is applied at once (start-up); a first floor found later is approached from
    // the provisional one like any refit.
    if (ground.tilt_fitted) {
      levelled_ground_ = ground;
      levelled_from_tracker_target_ = filter::level_transform(ground);
      if (!levelling_ && first_attempt) levelled_from_tracker_ = levelled_from_tracker_target_;
      levelling_ = true;
    }
    // Settling (the stream's first level_settle_s), refits come every quarter more frames rather
    // than at each doubling: the first floor is rarely the one the stream settles on.
    const long grown = settling ? std::max(next_ground_fit_ + 1, (5 * next_ground_fit_ + 3) / 4) : 2 * next_ground_fit_;
    next_ground_fit_ = std::min(grown, memory_frames_);
    const long held = static_cast<long>(h.times_s.size());
    if (held >= memory_frames_) {
      const long drop = held - memory_frames_ / 2;
      const long per_frame = static_cast<long>(feet_in_clip_.size());
      h.times_s.erase(h.times_s.begin(), h.times_s.begin() + drop);
      h.positions.erase(h.positions.begin(), h.positions.begin() + drop * per_frame);
      h.confidence.erase(h.confidence.begin(), h.confidence.begin() + drop * per_frame);
      balance_history_.erase(balance_history_.begin(), balance_history_.begin() + drop);
    }
  }
  if (!levelling_) {
    const math::Vec3 shift = levelled_from_tracker_.translation;
    for (math::Vec3& p : points) p += shift;
    return;
  }
  // Towards the target along one path for shift and tilt (the same fraction of each), so that
  // the subject — the foot points' centroid p, which a tilt about the tracker's origin moves by
  // about angle · |p| — moves by at most level_speed_mps (level_settle_speed_mps while settling).
  // The lever is measured only while the tilt still moves (a settled level, the usual frame, needs
  // no centroid).
  math::Transform& applied = levelled_from_tracker_;
  const math::Transform& target = levelled_from_tracker_target_;
  const double angle = applied.rotation.angularDistance(target.rotation);
  if (angle > 0.0) {
    int counted = 0;
    math::Vec3 centroid = math::Vec3::Zero();
    for (int fp : feet_in_clip_)
      if (points[static_cast<size_t>(fp)].allFinite()) {
        centroid += points[static_cast<size_t>(fp)];
        ++counted;
      }
    if (counted > 0) level_lever_ = (centroid / counted).norm();  // else the last one seen
  }
  const double distance = (target.translation - applied.translation).norm() + angle * level_lever_;
  // level_speed_mps ≤ 0 (or NaN) keeps the floor, settling or not.
  const double speed = !(config_.level_speed_mps > 0.0) ? 0.0
                       : settling ? std::max(config_.level_speed_mps, config_.level_settle_speed_mps)
                                  : config_.level_speed_mps;
  const double s = distance > 0.0 ? speed * config_.frame_time_s / distance : 1.0;
  if (s >= 1.0) {
    applied = target;
  } else {
    applied.translation += s * (target.translation - applied.translation);
    applied.rotation = applied.rotation.slerp(s, target.rotation);
  }
  const math::Mat3 rotation = applied.rotation.toRotationMatrix();
  for (math::Vec3& p : points) p = rotation * p + applied.translation;
}

filter::TrackerDepth StreamPoser::tracker_depth() const {
  if (config_.depth == DepthMode::Scale) return {.gain = config_.depth_scale};  // as offline
  if (config_.depth != DepthMode::Auto || !depth_noise_) return {};
  return {.gain = depth_gain_.gain(), .noise_ratio = depth_noise_->ratio()};
}

double StreamPoser::update_root_scale(std::span<const math::Vec3> points, std::span<const float> confidence) {
  if (params_.root_scale > 0.0) return params_.root_scale;
  // As solve::estimate_root_scale, with running medians over the frames so far.
  for (size_t i = 0; i < plan_->length_pairs.size(); ++i) {
    const double len = solve::subject_chain_length(*plan_, i, points, confidence, params_.min_confidence);
    if (!std::isnan(len)) chain_quantiles_[i].add(len);
    chain_medians_[i] = chain_quantiles_[i].value();
  }
  return solve::root_scale_from_lengths(*plan_, chain_medians_);
}

void StreamPoser::push(double t_s, std::span<math::Vec3> points, std::span<float> confidence,
                       skeleton::Pose& out_pose) {
  assert(points.size() == config_.point_names.size() && confidence.size() == points.size());
  // How the source holds its centre, on the frame as given (root_always: at least across the floor).
  filter::HeldCentre held = filter::HeldCentre::Across;
  if (root_watch_) {
    root_watch_->observe(points, confidence);
    held = config_.root_always ? std::max(root_watch_->held(), filter::HeldCentre::Across) : root_watch_->held();
  }
  if (depth_noise_) depth_noise_->add_frame(points, confidence);  // the tracker's jitter, before the cleaning
  if (config_.clean) cleanup_.process(t_s, points, confidence);
  if (root_from_feet_)
    root_from_feet_->push(std::isnan(previous_t_s_) ? 0.0 : t_s - previous_t_s_, points, confidence, held,
                          tracker_depth().gain);  // the gain over the frames before this one
  previous_t_s_ = t_s;
  prepare_depth(t_s, points, confidence);
  root_scale_ = update_root_scale(points, confidence);
  const solve::FrameReport r = solve::solve_frame(*skel_, *plan_, params_, root_scale_, points, confidence, ws_, out_pose);
  totals_ += r;
  if (rotation_filter_) {
    const auto& driven = plan_->driven_joints;
    for (size_t k = 0; k < driven.size(); ++k) driven_scratch_[k] = out_pose.local[static_cast<size_t>(driven[k])].rotation;
    rotation_filter_->filter(t_s, driven_scratch_);
    for (size_t k = 0; k < driven.size(); ++k) out_pose.local[static_cast<size_t>(driven[k])].rotation = driven_scratch_[k];
    // Feet that are IK targets back on their (filtered) lower legs.
    if (!plan_->attachments.empty()) solve::follow_attachments(*skel_, *plan_, out_pose, world_);
  }
  // One forward kinematics pass for the feet: the offset moves them by exactly (0, offset, 0) in
  // the world, and the leveller turns the feet without moving their joints.
  if (!place_joints_.empty() || locker_) skeleton::compute_world(*skel_, out_pose.local, world_);
  if (!place_joints_.empty()) place(points, confidence, held == filter::HeldCentre::Full && root_from_feet_, out_pose);
  if (locker_) {
    if (leveller_) leveller_->apply(out_pose);
    for (size_t k = 0; k < config_.legs.size(); ++k) {
      // The floor over the frames so far is measured before the placement, which moves. Placed per
      // frame (a source held in 3D), the lowest foot stands at the standing height: that is the floor.
      const math::Vec3 unplaced = math::translation_of(world_[static_cast<size_t>(config_.legs[k].foot)]);
      const math::Vec3 foot = unplaced + math::Vec3(0.0, offset_, 0.0);
      floor_quantiles_[k].add(unplaced.y());  // also while placed per frame: its history if that ends
      floors_[k] = held_placement_ ? config_.place_standing_height_m : floor_quantiles_[k].value() + offset_;
      detectors_[k].set_floor(floors_[k]);
      contact_[k] = detectors_[k].update(t_s, foot);
    }
    const double floor = filter::lowest_floor(floors_);  // both feet on one floor, as filter::lock_feet
    for (size_t k = 0; k < config_.legs.size(); ++k) locker_->set_floor(k, floor);
    locker_->apply(contact_, out_pose);
  }
}

}  // namespace keyrig::pipeline

namespace keyrig::pipeline {

Result<std::unique_ptr<StreamSession>> open_stream(const skeleton::Skeleton& skel, const keypoints::KeypointClip& header,
                                                   const solve::SolveParams& params, const std::string& map_path,
                                                   const PoseOptions& options) {
  KEYRIG_TRY_STATUS(params.validate());
  PoseOptions as_stream = options;  // what a stream cannot take (image points) is refused whatever `filter` says
  as_stream.filter = filter::FilterMode::Stream;
  KEYRIG_TRY_STATUS(as_stream.validate());
  auto planned = plan_pose(skel, header, map_path, params.min_confidence, options);
  if (!planned) return planned.error();
  const solve::SolvePlan& plan = planned->plan;
  if (plan.point_count != header.point_count() || header.point_count() == 0)
    return make_error(ErrorCode::InvalidArgument, "the keypoint clip has no points", header.source);
  // The stream's nominal rate (the header's fps, known before the frames), else its sample rate.
  const double frame_time_s = keypoints::nominal_frame_time_s(header);
  if (!(frame_time_s > 0.0) || !std::isfinite(frame_time_s))
    return make_error(ErrorCode::InvalidArgument,
                      "a stream needs its nominal frame rate: set the header's fps (or give two frame times)",
                      header.source);
  const std::vector<filter::LegChain> legs = filter::humanoid_legs(skel, planned->map.match);
  const filter::FootLockParams lock_params = filter::FootLockParams::for_rig(skel, legs);
  KEYRIG_TRY_STATUS(lock_params.validate());
  auto session = std::make_unique<StreamSession>();
  session->feet = resolve_feet(options.feet, skel, planned->map);
  session->depth = resolve_depth(options.depth, header.layout);

  StreamPoseConfig cfg;
  cfg.point_names = header.names;
  if (const auto layout = keypoints::layout_from_id(header.layout)) cfg.point_parents = keypoints::layout_point_parents(*layout);
  cfg.clean = true;
  cfg.cleanup = options.cleanup;
  cfg.cleanup.outliers.min_confidence = params.min_confidence;  // as pose_clip
  cfg.cleanup.zero_phase.min_confidence = params.min_confidence;
  cfg.depth = session->depth;
  cfg.depth_scale = options.depth_scale;
  cfg.filter_rotations = options.filter_rotations;
  cfg.rotation = options.rotation;
  if (session->feet == FeetMode::Lock) {
    cfg.legs = legs;
    cfg.level_feet = feet_to_level(skel, legs, plan);
  }
  cfg.lock = lock_params;
  const GroundMode ground = resolve_ground(options.ground, skel, planned->map, options.rest_sole_height_m.has_value());
  if (ground == GroundMode::Place && plan.has_root_point && plan.root_joint >= 0) {
    for (const filter::LegChain& l : legs) cfg.place_feet.push_back(l.foot);
    cfg.place_standing_height_m = filter::standing_foot_height(skel, legs, options.rest_sole_height_m);
    // The settling speed scales with the rig's legs as the lock's thresholds do (for_rig).
    cfg.place_speed_mps *= lock_params.max_release_speed_mps / filter::FootLockParams{}.max_release_speed_mps;
  }
  cfg.frame_time_s = frame_time_s;
  cfg.memory_s = options.stream_memory_s;
  const RootMotion root_motion = resolve_root_motion(options.root_motion, header.layout);
  cfg.root_from_feet = root_motion != RootMotion::Keep;
  cfg.root_always = root_motion == RootMotion::Feet;
  session->ground = cfg.place_feet.empty() ? GroundMode::Keep : GroundMode::Place;
  session->planned = std::move(*planned);
  session->poser.emplace(skel, session->planned.plan, params, std::move(cfg));
  return session;
}

Result<PoseResult> pose_clip_stream(const skeleton::Skeleton& skel, const keypoints::KeypointClip& raw_clip,
                                    const solve::SolveParams& params, const std::string& map_path,
                                    const std::function<void(int, int)>& progress, const PoseOptions& options) {
  auto opened = open_stream(skel, raw_clip, params, map_path, options);
  if (!opened) return opened.error();
  StreamSession& session = **opened;
  const solve::SolvePlan& plan = session.planned.plan;
  const StreamPoseConfig& cfg = session.poser->config();
  StreamPoser& poser = *session.poser;
  const FeetMode feet = session.feet;
  const DepthMode depth = session.depth;

  solve::SolvedClip solved;
  solved.times_s = raw_clip.times_s;
  solved.rotation_joints = plan.driven_joints;
  for (const solve::SolvePlan::Attachment& at : plan.attachments) {  // feet that are IK targets
    solved.translation_joints.push_back(at.joint);
    solved.rotation_joints.push_back(at.joint);
  }
  std::sort(solved.translation_joints.begin(), solved.translation_joints.end());
  for (const filter::LegChain& l : cfg.legs)
    for (int j : {l.upper, l.lower, l.foot})
      if (std::find(solved.rotation_joints.begin(), solved.rotation_joints.end(), j) == solved.rotation_joints.end())
        solved.rotation_joints.push_back(j);
  std::sort(solved.rotation_joints.begin(), solved.rotation_joints.end());
  solved.rotation_joints.erase(std::unique(solved.rotation_joints.begin(), solved.rotation_joints.end()),
                               solved.rotation_joints.end());
  solved.root_joint = plan.has_root_point ? plan.root_joint : -1;
  const auto nf = static_cast<size_t>(raw_clip.frame_count());
  const size_t nj = solved.rotation_joints.size(), np = static_cast<size_t>(raw_clip.point_count());
  const size_t nt = solved.translation_joints.size();
  solved.rotations.resize(nf * nj);
  solved.translations.resize(nf * nt);
  if (solved.root_joint >= 0) solved.root_translations.resize(nf);
  keypoints::KeypointClip prepared = raw_clip;
  std::vector<std::vector<bool>> contact(cfg.legs.size(), std::vector<bool>(nf, false));
  skeleton::Pose pose = skeleton::rest_pose(skel);
  const size_t step = std::max<size_t>(1, nf / 100);
  for (size_t f = 0; f < nf; ++f) {
    poser.push(raw_clip.times_s[f], std::span(prepared.positions).subspan(f * np, np),
               std::span(prepared.confidence).subspan(f * np, np), pose);
    for (size_t k = 0; k < nj; ++k)
      solved.rotations[f * nj + k] = pose.local[static_cast<size_t>(solved.rotation_joints[k])].rotation;
    if (solved.root_joint >= 0)
      solved.root_translations[f] = pose.local[static_cast<size_t>(solved.root_joint)].translation;
    for (size_t k = 0; k < nt; ++k)
      solved.translations[f * nt + k] = pose.local[static_cast<size_t>(solved.translation_joints[k])].translation;
    for (size_t k = 0; k < cfg.legs.size(); ++k) contact[k][f] = poser.contact()[k];
    if (progress && (f % step == 0 || f + 1 == nf)) progress(static_cast<int>(f + 1), static_cast<int>(nf));
  }
  solve::keep_sign_continuity(solved);  // short arcs between keys
  solved.root_scale = poser.root_scale();
  solved.totals = poser.totals();
  KEYRIG_TRY_STATUS(check_something_posed(solved, raw_clip.source, params.min_confidence));
  KEYRIG_TRY_STATUS(check_root_range(solved, raw_clip.source));
  PoseResult result;
  result.map = std::move(session.planned.map);
  result.solved = std::move(solved);
  result.depth = depth;
  result.cleanup.mode = filter::FilterMode::Stream;
  result.cleanup.outliers = poser.cleanup_report();
  result.cleanup.fps = 1.0 / cfg.frame_time_s;  // the nominal rate the stream's smoothing was designed for
  result.feet = feet;
  result.joint_limits = session.planned.joint_limits;
  result.ground = session.ground;
  result.ground_offset_m = poser.ground_offset();
  result.root_travel_m = poser.root_travel();
  result.tracker_depth = poser.tracker_depth();
  result.floor = poser.floor();
  if (feet == FeetMode::Lock) result.contact = std::move(contact);
  result.prepared = std::move(prepared);
  result.plan = std::move(session.planned.plan);  // last: the poser points at it
  return result;
}

}  // namespace keyrig::pipeline
