// keyrig/pipeline/stream_pose.hpp — `keyrig pose --filter stream` as live use runs it: every stage
// causal, frame by frame, each frame's output fixed by that frame and the ones before it.
//
// Per frame, in pose_clip's order: keypoint cleaning (filter::StreamCleanup) → root motion from
// the feet (StreamPoseConfig::root_from_feet) → depth (Scale: per
// frame; Auto: bone lengths = running 0.6-quantile of each bone's confident lengths so far, then
// filter::repair_depth_frame, then the floor levelled with filter::estimate_ground fitted on the
// frames so far, refitted whenever their count doubles (over the first level_settle_s: grows by
// a quarter) and then every memory_s / 2, later refits approached gradually; before the first fit a provisional floor, see level_speed_mps) → solve_frame with the root scale from the
// running medians of the map's scale chains → filter::RotationFilter → ground placement (a running
// offset: StreamPoseConfig::place_feet; a source held in 3D: per frame, filter::held_ground_offsets)
// → foot lock (filter::FootContactDetector per foot with the running 5th percentile of its height
// before the placement, plus the offset, as floor — placed per frame: the standing height — then
// filter::FootLocker). Early frames therefore see estimates from few frames; they settle as
// the stream goes on. "So far" is at most the last StreamPoseConfig::memory_s (20 s by default).
// Frames and units as solve/solve.hpp: keypoints in keyrig's frame (metres, +Y up); poses are
// parent_from_joint.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "keyrig/filter/balance.hpp"
#include "keyrig/filter/cleanup.hpp"
#include "keyrig/filter/depth_gain.hpp"
#include "keyrig/filter/depth_noise.hpp"
#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/filter/foot_level.hpp"
#include "keyrig/filter/foot_lock.hpp"
#include "keyrig/filter/ground.hpp"
#include "keyrig/filter/root_from_feet.hpp"
#include "keyrig/filter/rotation_filter.hpp"
#include "keyrig/filter/running_quantile.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/solve/solve.hpp"

namespace keyrig::pipeline {

struct StreamPoseConfig {
  std::vector<std::string> point_names;  // the plan's point names, in order
  std::vector<int> point_parents;        // the layout's point tree (depth Auto); empty: no Auto
  bool clean = true;                     // StreamCleanup on keypoints
  filter::CleanupParams cleanup;
  DepthMode depth = DepthMode::None;     // None, Scale or Auto (Default is resolved by the caller)
  double depth_scale = 1.0;
  bool filter_rotations = true;
  filter::RotationFilterParams rotation;
  std::vector<filter::LegChain> legs;    // non-empty: foot lock on these legs
  std::vector<bool> level_feet;          // per leg (or empty): kept level (feet_to_level)
  filter::FootLockParams lock;
  double frame_time_s = 1.0 / 30.0;      // nominal, for the release fade's per-frame cap
  // Ground placement, causal (GroundMode::Place; offline: filter/ground_placement.hpp). The
  // offline offset is minus the 0.1 quantile, over the clip, of the lowest foot joint's height
  // above `place_standing_height_m`; here that quantile is a running one over the frames so far
  // whose root point is confident (others hold the root), used once it holds `place_after_s`
  // worth of them (at the nominal frame time), and the applied offset moves towards it by at most
  // `place_speed_mps` (metres per second, per nominal frame time), so the rig settles onto its
  // floor without a jump. Empty `place_feet` (the legs' foot joints): no placement.
  std::vector<int> place_feet;
  double place_standing_height_m = 0.0;
  double place_after_s = 0.5;
  double place_speed_mps = 0.05;
  // How far back the running estimates look (seconds at the nominal frame time): the bone-length,
  // scale-chain, floor and placement quantiles hold at most this much (filter::RunningQuantile's
  // capacity, thinned when full: older values count half, a quarter, ...), and the ground fit uses
  // the last `memory_s` to `memory_s` / 2 of foot points. So a live stream that runs for hours
  // keeps bounded memory and follows a change (a re-levelled tracker, a step onto a stage,
  // another person) within seconds rather than a fraction of everything since it started. Clips
  // shorter than this are posed exactly as with an unbounded memory.
  double memory_s = 20.0;
  // Depth Auto's floor levelling: until the first fit with a tilt, the frames are shifted so that
  // the median of each frame's lowest foot point is at y = 0; the first fit (32 frames), if it has
  // a tilt, is applied at once; later refits (the floor the stream settles on, or a new one), and a
  // first tilted fit that only comes at one of them, are approached, shift and tilt together, so
  // that the subject (its foot points) moves by at most this speed (metres per second; ≤ 0: the
  // floor stays), not jumped to. A refit without a tilt keeps the last fitted floor.
  double level_speed_mps = 0.05;
  // Over the stream's first level_settle_s (seconds at the nominal frame time) the floor is refitted
  // every quarter more frames (not at each doubling) and approached at up to
  // level_settle_speed_mps: a walk under a pitched camera (±10°) was still leaning 9.3° in its
  // third second with the slow approach alone, 3.9° now (docs/feet-and-depth.md). 0 s: always
  // level_speed_mps.
  double level_settle_s = 10.0;
  double level_settle_speed_mps = 0.3;
  // Root motion from the feet between the cleaning and the depth stage (filter/root_from_feet.hpp; PoseOptions::
  // root_motion): while the input's centre stays in place across the floor (filter::
  // FixedRootWatch on each frame as pushed, before cleaning; held in 3D, the height from the feet
  // too: filter::HeldCentre), or on every frame with root_always.
  bool root_from_feet = false;
  bool root_always = false;
  filter::RootFromFeetParams root;
};

class StreamPoser {
 public:
  // `skel` and `plan` must outlive the poser. Allocates here; per frame while the running estimates
  // grow, which they do up to memory_s worth of frames, and at each ground refit (its scratch).
  StreamPoser(const skeleton::Skeleton& skel, const solve::SolvePlan& plan, const solve::SolveParams& params,
              StreamPoseConfig config);
  // It keeps pointers to `skel` and `plan` and running state: not copied or moved.
  StreamPoser(const StreamPoser&) = delete;
  StreamPoser& operator=(const StreamPoser&) = delete;
  // One frame at `t_s` (increasing): `points` / `confidence` (one per point name, asserted) are
  // cleaned and depth-prepared in place (what the solver saw); `out_pose.local` (joint_count
  // entries, asserted) receives the pose.
  void push(double t_s, std::span<math::Vec3> points, std::span<float> confidence, skeleton::Pose& out_pose);
  // Per leg: in contact on the last frame pushed.
  const std::vector<bool>& contact() const { return contact_; }
  double root_scale() const { return root_scale_; }
  // Depth Auto: the tracker's depth gain and noise ratio over all the frames so far (not only the
  // last memory_s: a tracker's depth does not change with the subject); Scale: the scale; else 1.
  filter::TrackerDepth tracker_depth() const;
  // Depth Auto: the last floor fit that found a tilt, which the levelling approaches (tilt_fitted
  // false before the first).
  const filter::Ground& floor() const { return levelled_ground_; }
  // As constructed, with what the poser resolved (depth Auto without a point tree: None).
  const StreamPoseConfig& config() const { return config_; }
  const solve::FrameReport& totals() const { return totals_; }
  // The ground placement's offset on the last frame pushed (metres, world +Y; 0 without it).
  double ground_offset() const { return offset_; }
  // How far the feet moved the subject so far (metres; 0 without root_from_feet).
  double root_travel() const { return root_from_feet_ ? root_from_feet_->travelled_m() : 0.0; }
  const filter::OutlierReport& cleanup_report() const { return cleanup_.report(); }

 private:
  void prepare_depth(double t_s, std::span<math::Vec3> points, std::span<const float> confidence);
  // The ground placement of one frame; world_ holds `pose` before it. `held`: the source's centre
  // is held in 3D (filter::HeldCentre::Full), placed per frame (filter::held_ground_offsets).
  void place(std::span<const math::Vec3> points, std::span<const float> confidence, bool held, skeleton::Pose& pose);
  double update_root_scale(std::span<const math::Vec3> points, std::span<const float> confidence);

  const skeleton::Skeleton* skel_;
  const solve::SolvePlan* plan_;
  solve::SolveParams params_;
  StreamPoseConfig config_;
  filter::StreamCleanup cleanup_;
  // Depth Auto.
  filter::DepthModel depth_model_;
  filter::DepthGainEstimate depth_gain_;  // the tracker's depth compression, undone (over the frames so far)
  std::optional<filter::DepthNoiseEstimate> depth_noise_;  // its depth noise / across noise (depth Auto)
  std::vector<std::pair<int, int>> bones_;
  std::vector<filter::RunningQuantile> bone_quantiles_;
  std::vector<math::Vec3> previous_points_;
  bool have_previous_ = false;
  keypoints::KeypointClip ground_history_;  // the foot points of the repaired frames so far
  std::vector<int> feet_in_clip_;  // foot points (indices into the frame)
  std::vector<int> foot_points_;   // the same, as indices into ground_history_
  filter::BalancePoints balance_points_;
  std::vector<math::Vec3> balance_history_;  // per frame of ground_history_: filter::balance_direction
  filter::Ground levelled_ground_;  // the last floor fit that found a tilt
  // Depth Auto's levelling, levelled (floor y = 0) from the tracker's frame: the last fit that
  // found a tilt, and what is applied (approaching it at level_speed_mps).
  math::Transform levelled_from_tracker_target_;
  math::Transform levelled_from_tracker_;
  double level_lever_ = 0.0;       // the foot points' distance from the tracker origin, last seen
  bool levelling_ = false;         // since the first fit with a tilt
  filter::RunningQuantile provisional_floor_{0.5};  // until then: each frame's lowest foot point
  static constexpr long kFirstGroundFit = 32;  // frames
  long next_ground_fit_ = kFirstGroundFit;
  long depth_frames_ = 0;  // frames through the levelling so far (level_settle_s)
  long memory_frames_ = 0;  // memory_s in frames: the quantiles' capacity, the ground history's bound
  int depth_root_ = 0;
  // Solve.
  std::vector<filter::RunningQuantile> chain_quantiles_;
  std::vector<double> chain_medians_;  // chain_quantiles_' values, per frame
  double root_scale_ = 1.0;
  std::optional<filter::RootFromFeet> root_from_feet_;
  std::optional<filter::FixedRootWatch> root_watch_;
  double previous_t_s_ = std::numeric_limits<double>::quiet_NaN();
  solve::SolveWorkspace ws_;
  solve::FrameReport totals_;
  // Rotation filter and foot lock.
  std::optional<filter::RotationFilter> rotation_filter_;
  std::vector<math::Quat> driven_scratch_;
  std::vector<filter::FootContactDetector> detectors_;
  std::vector<filter::RunningQuantile> floor_quantiles_;
  std::vector<double> floors_;  // their values this frame
  std::optional<filter::FootLeveller> leveller_;
  std::optional<filter::FootLocker> locker_;
  std::vector<math::Mat4> world_;
  std::vector<bool> contact_;
  // Ground placement: the joints whose local translation moves (the root; feet that are IK
  // targets not under it) and their change per metre of world +Y.
  std::vector<int> place_joints_;
  std::vector<math::Vec3> place_shift_per_m_;
  filter::RunningQuantile place_quantile_{0.1};  // given its capacity in the constructor
  filter::RunningQuantile ankle_quantile_{0.1};  // held sources: the subject's lowest ankle, as place_quantile_
  std::array<int, 2> ankles_{-1, -1};            // ... its points (filter::ankle_points)
  bool held_placement_ = false;                   // the last frame was placed per frame
  long place_min_samples_ = 1;
  double offset_ = 0.0;
};

// A live stream set up exactly as `keyrig pose --filter stream` sets up a file (map choice, plan,
// joint limits, depth, feet, ground placement and their defaults resolved from `options` and the
// stream's layout): what a tracker or a network source feeds frame by frame.
//   auto session = open_stream(skel, header, {}, "", options);   // header: names, layout, fps
//   for each frame: session.value()->poser->push(t_s, points, confidence, pose);
// `header` is a KeypointClip with the stream's point names, layout and nominal fps; it needs no
// frames (marker-cluster maps need its first frame, their calibration). Points pushed are in
// keyrig's frame and metres, as readers produce them (convert units and up axis once at the source:
// docs/conventions.md). The session owns the plan the poser points at: it is handed out by
// pointer and can be neither copied nor moved, and its fields are for reading (assigning `planned`
// would pull the plan from under the poser; the configuration is poser->config()). The header must give the nominal
// frame rate (fps > 0) or, for a file, at least two frame times (keypoints::nominal_fps, the rule
// cleanup_clip and `keyrig bench` take too): it sets the smoothing's design, the memory, the
// settling speeds and the foot lock's release. Errors (InvalidArgument unless the planning's own): those of
// PoseOptions::validate as for a stream, of plan_pose for the header, no points, no frame rate.
struct StreamSession {
  PosePlan planned;             // the map, the plan the poser uses, the joint limits applied
  DepthMode depth = DepthMode::None;
  FeetMode feet = FeetMode::Free;
  GroundMode ground = GroundMode::Keep;
  std::optional<StreamPoser> poser;  // set by open_stream
  StreamSession() = default;
  StreamSession(const StreamSession&) = delete;
  StreamSession& operator=(const StreamSession&) = delete;
};
Result<std::unique_ptr<StreamSession>> open_stream(const skeleton::Skeleton& skel, const keypoints::KeypointClip& header,
                                                   const solve::SolveParams& params, const std::string& map_path,
                                                   const PoseOptions& options);

// pose_clip with options.filter == Stream: the same choices, results and errors as pose_clip,
// computed by a StreamPoser frame by frame (the output for frames [0, k) does not depend on
// frames ≥ k). Marker clusters are compiled from the raw clip's calibration frame.
Result<PoseResult> pose_clip_stream(const skeleton::Skeleton& skel, const keypoints::KeypointClip& clip,
                                    const solve::SolveParams& params, const std::string& map_path,
                                    const std::function<void(int, int)>& progress, const PoseOptions& options);

}  // namespace keyrig::pipeline
