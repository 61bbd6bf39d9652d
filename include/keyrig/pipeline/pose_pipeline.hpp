// keyrig/pipeline/pose_pipeline.hpp — the end-to-end job behind `keyrig pose`: choose a map for
// a rig and a keypoint clip, solve every frame, and turn the result into a glTF animation.
// Frames and units as in solve/solve.hpp (metres, +Y up, parent_from_joint poses).
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <string>

#include "keyrig/core/result.hpp"
#include "keyrig/filter/camera_depth.hpp"
#include "keyrig/filter/cleanup.hpp"
#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/filter/foot_lock.hpp"
#include "keyrig/filter/ground.hpp"
#include "keyrig/filter/rotation_filter.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/keypoints/joint_map.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/skin/lbs.hpp"
#include "keyrig/solve/solve.hpp"

namespace keyrig::pipeline {

struct MapChoice {
  keypoints::JointMap map;
  keypoints::HumanoidMatch match;           // always computed
  std::optional<math::Mat3> body_axes;      // when the rig is recognised as a humanoid
  std::string description;                  // one line for users
  bool builtin_humanoid = false;            // the built-in humanoid map for the clip's layout
};

// True when the keypoints look recorded from this rig: at least two joints, and at least half of
// the rig's joints or half of the points, share names.
bool names_match(const skeleton::Skeleton& skel, const std::vector<std::string>& point_names);

// Chooses the map, in this order: `map_path` when given (read from file); the identity map when
// names_match (a clip recorded from this rig); the
// built-in MediaPipe-33 humanoid map when the clip's layout is mediapipe33 and the rig is
// recognised as a humanoid. Errors: those of the map reader; NotFound when nothing applies
// (the message suggests `keyrig map` and --map).
Result<MapChoice> choose_map(const skeleton::Skeleton& skel, const keypoints::KeypointClip& clip,
                             const std::string& map_path = {});

// How pose_clip cleans the motion (docs/filtering.md) and treats monocular depth, feet and joint
// limits (docs/feet-and-depth.md).
enum class DepthMode {
  Default,  // Auto for the monocular layouts (mediapipe33, h36m17, coco17, body25), None otherwise
  None,     // keypoints used as read
  Scale,    // camera depth (keyrig Z, filter/depth_repair.hpp) multiplied by depth_scale
  Auto,     // calibrated bone lengths restored per frame, then the floor levelled (gravity prior)
};
enum class FeetMode {
  Default,  // Lock with the built-in humanoid maps (tracker or mocap keypoints retargeted onto a
            // humanoid rig with both legs: upper leg, lower leg, foot); Free with the identity map
            // (the rig's own motion) and map files
  Free,     // feet as solved
  Lock,     // foot contact detected on the rig's feet and held by two-bone leg IK
};
// Root height (filter/ground_placement.hpp, docs/feet-and-depth.md "Ground placement").
enum class GroundMode {
  Default,  // Place for keypoints and mocap retargeted through a built-in humanoid map onto a rig
            // with humanoid legs and a known sole height (PoseOptions::rest_sole_height_m: a mesh,
            // or a BVH skeleton's toes, rest_sole_height), depth auto included (the gravity prior
            // puts the subject on its floor, not the rig on its own; the demo character floated
            // 6.7 cm), streams too (a running offset: StreamPoseConfig::place_feet); Keep
            // otherwise: no sole height given, the identity map (the rig's own motion is on its
            // floor), map files
  Keep,     // the subject's root height, scaled by the root scale
  Place,    // one vertical offset of the root (a stream: a running one) puts the rig's standing
            // foot at its standing height; a source held in 3D (filter::HeldCentre::Full) is placed
            // per frame (filter::held_ground_offsets)
};
// Root motion for keypoints that have none (filter/root_from_feet.hpp): after the cleaning and
// before the depth stage (its steps along the depth axis × the clip's depth gain,
// filter/depth_gain.hpp), every point of a frame moved by the step that keeps the standing foot in
// place, along the floor's slope; a source held in 3D also gets its height from the feet.
enum class RootMotion {
  Default,  // for the monocular layouts (resolve_root_motion; else Keep): Feet when the clip's
            // body centre stays in place across the floor (MediaPipe's
            // hip-centred world landmarks, root-relative lifters such as video2bvh): the subject
            // walks instead of walking on the spot; a clip that moves its root itself is left as
            // it is (offline the whole clip's verdict; a stream from the frame its centre moves
            // by 1 cm)
  Keep,     // the root as given
  Feet,     // always moved by the feet; on a source with its own root motion the feet's motion
            // is added on top of it
};
// Joint limits (filter/joint_limits.hpp), applied inside the solve joint by joint; they need a
// recognised humanoid rig (body axes), else they are Off whatever was asked.
enum class JointLimitMode {
  Default,  // Hinges with the built-in humanoid maps (tracker keypoints and mocap retargeted onto a
            // humanoid); Off with the identity map (the rig's own motion) and map files
  Off,
  Hinges,  // knees and elbows never bent backwards, past 5° and 4° of hyper-extension
           // (filter::HumanoidLimitSet::Hinges)
  All,     // every humanoid preset, the hinges too; the cones about rest directions clamp rigs
           // whose rest pose is not neutral (video2bvh's cxk.bvh head: docs/feet-and-depth.md)
};
struct PoseOptions {
  // None: keypoints solved as read. Stream: causal, frame by frame (what live use gets): outliers
  // and gaps held, One Euro on keypoints, One Euro on swing/twist after the solve. Offline
  // (default, for files): may look ahead: gaps interpolated, zero-phase low-pass on keypoints and
  // on swing/twist. Both repair left/right swaps and gate teleporting points first.
  // Stream runs every stage causally, frame by frame (pipeline/stream_pose.hpp: bone lengths,
  // floor, root scale and foot floors are running estimates from the frames so far).
  filter::FilterMode filter = filter::FilterMode::Offline;
  filter::CleanupParams cleanup;          // keypoint stages (outliers, One Euro, zero-phase)
  bool filter_rotations = true;           // the rotation stage after the solve (not in None)
  filter::RotationFilterParams rotation;  // its parameters
  DepthMode depth = DepthMode::Default;  // default: by layout (see DepthMode::Default)
  double depth_scale = 1.0;              // Scale mode only; > 0
  // 2D image points of the clip's points (--image-points): Auto then repairs depth with a fitted
  // pinhole camera (filter/camera_depth.hpp) instead of the orthographic rule. Offline and None
  // filtering only (the camera is fitted on the whole clip).
  std::optional<keypoints::ImagePoints> image_points;
  filter::CameraFitParams camera;  // field of view (--camera-fov), rotation fit
  FeetMode feet = FeetMode::Default;     // default: see FeetMode::Default
  GroundMode ground = GroundMode::Default;  // default: see GroundMode::Default
  RootMotion root_motion = RootMotion::Default;  // default: see RootMotion::Default
  // The rig's soles in its rest pose (world y, metres): rest_sole_height (the CLI passes it).
  // Placement keeps the rig's feet that far above their soles (filter::standing_foot_height);
  // empty (no mesh): GroundMode::Default keeps the root height, and Place puts the foot joints on y = 0.
  std::optional<double> rest_sole_height_m;
  JointLimitMode joint_limits = JointLimitMode::Default;  // default: see JointLimitMode::Default
  // Threads for the whole-clip stages (cleaning, bone lengths, solve, rotation smoothing, foot
  // lock input); 0 (default): one per hardware thread. Results do not depend on it (bit for
  // bit; core/parallel.hpp). Overrides the stages' own `threads` fields.
  int threads = 0;
  // Stream only: how far back its running estimates look (StreamPoseConfig::memory_s), seconds.
  double stream_memory_s = 20.0;
  // Errors (InvalidArgument): depth_scale not a positive finite number (where "--depth"), threads
  // negative, image_points with stream filtering, stream_memory_s not a positive number; those of
  // the nested validate()s. (pose_clip refuses image_points it would ignore: depth not Auto once
  // resolved, or a layout without a bone tree.)
  [[nodiscard]] Status validate() const;
};

struct PoseResult {
  MapChoice map;
  solve::SolvePlan plan;
  solve::SolvedClip solved;
  // What pose_clip did beyond the solve (options resolved from their defaults).
  DepthMode depth = DepthMode::None;
  FeetMode feet = FeetMode::Free;
  GroundMode ground = GroundMode::Keep;
  double ground_offset_m = 0.0;             // Place: the root's world height change (metres, +Y; a stream: on its last frame; placed per frame: the median)
  double root_travel_m = 0.0;               // how far the feet moved the subject (RootMotion; metres, keypoint scale)
  filter::TrackerDepth tracker_depth;       // Auto: the depth gain and noise ratio measured (a stream: so far)
  filter::Ground floor;                     // Auto: the floor fitted (levelled when tilt_fitted; a stream: its last fit with a tilt)
  JointLimitMode joint_limits = JointLimitMode::Off;
  keypoints::KeypointClip prepared;         // the clip the solver saw (after cleaning and depth)
  std::optional<filter::PinholeCamera> camera;  // Auto with image points: the fitted camera
  filter::CameraRepairCounts camera_counts;     // and what the camera repair did
  filter::CleanupReport cleanup;            // what the keypoint cleaning did
  std::vector<std::vector<bool>> contact;   // Lock: per leg (left, right), per frame
};

// Chooses the map, compiles its marker clusters against the clip (keypoints/marker_cluster.hpp)
// and the map against the rig, and solves the clip. `progress(done, total)` as solve_clip.
// In order: keypoint cleaning (options.filter: swaps → velocity gate → gaps → smoothing) → root
// motion from the feet (options.root_motion) → depth (options.depth) → solve, with joint limits applied joint by joint when on → rotation filtering
// → feet that are not below their lower legs put back on them (solve::follow_attachments) → ground
// placement (options.ground) → foot lock (options.feet). The solver's root scale comes from the prepared clip's bone
// lengths, which depth repair calibrates.
// Errors: those of params.validate() and options.validate(), of the map and of the solve.
Result<PoseResult> pose_clip(const skeleton::Skeleton& skel, const keypoints::KeypointClip& clip,
                             const solve::SolveParams& params, const std::string& map_path = {},
                             const std::function<void(int, int)>& progress = {}, const PoseOptions& options = {});

// The same, taking the clip over instead of copying it (a long clip is cleaned in place).
Result<PoseResult> pose_clip(const skeleton::Skeleton& skel, keypoints::KeypointClip&& clip,
                             const solve::SolveParams& params, const std::string& map_path = {},
                             const std::function<void(int, int)>& progress = {}, const PoseOptions& options = {});

// Steps shared by pose_clip and pose_clip_stream (pipeline/stream_pose.hpp).
struct PosePlan {
  MapChoice map;
  solve::SolvePlan plan;
  JointLimitMode joint_limits = JointLimitMode::Off;  // options.joint_limits resolved: attached to the plan
};
// The map (choose_map), its marker clusters compiled against `clip` (its calibration frame), the
// plan compiled against the rig with humanoid feet that are IK targets attached to their lower
// legs (keypoints::detached_leg_bones, solve::attach_joints) and joint limits when on; Format when
// the clip's times would not survive glTF's 32-bit floats.
Result<PosePlan> plan_pose(const skeleton::Skeleton& skel, const keypoints::KeypointClip& clip,
                           const std::string& map_path, double min_confidence, const PoseOptions& options);
// DepthMode::Default resolved: Auto for monocular tracker layouts (MediaPipe-33, H36M-17, COCO-17,
// BODY_25), None for every other source.
DepthMode resolve_depth(DepthMode requested, const std::string& layout);
// The point tree of `clip`'s layout (keypoints/point_tree.hpp) when it has one entry per point of
// the clip; else empty (custom layouts, a clip that does not match its layout).
std::vector<int> layout_point_tree(const keypoints::KeypointClip& clip);
// RootMotion::Default for the monocular layouts (as DepthMode::Default: trackers and lifters,
// whose hips may be held in place), Keep otherwise (mocap markers, custom layouts: a walk loop
// kept in place is meant to stay there); anything else as requested. The CLI also keeps the root
// of .bvh keypoint files (mocap, read as Human3.6M-17 points) unless --root-motion is given.
RootMotion resolve_root_motion(RootMotion requested, const std::string& layout);
// FeetMode::Default resolved: Lock with the built-in humanoid maps; Free whenever the rig has no
// humanoid legs.
FeetMode resolve_feet(FeetMode requested, const skeleton::Skeleton& skel, const MapChoice& map);
// PoseOptions::rest_sole_height_m for a rig: the lowest rest-pose vertex of its feet (vertices
// whose largest weight is on a humanoid leg's foot joint or below it, skin::lowest_vertex_height),
// so that a cape, tail or prop below the feet does not count; the whole mesh's when no vertex is
// on a foot. Without meshes (a BVH rig, or a glTF rig without a skinned mesh; empty before
// 2026-12-21): per leg, the lowest rest origin of the joints below its foot joint (its toes stand
// on the floor), or for a foot without toes its foot joint's height less 8% of the leg (the rest
// hip-to-ankle height: an ankle's height is 0.039 of stature, hip to ankle 0.49); the lower leg's. Empty without legs. World y, metres.
std::optional<double> rest_sole_height(const skeleton::Skeleton& skel, std::span<const skin::SkinnedMesh> meshes);
// Per leg: whether the foot lock keeps its foot level (filter/foot_level.hpp): a foot the plan does
// not drive (no heel or toe points: BVH and Human3.6M-17 clips end at the ankle) that stands in the
// rest pose (within 5 cm of the lowest foot joint; girl.glb's rest pose is mid-run, its right foot
// up and pointing down, and level means the rest-pose orientation).
std::vector<bool> feet_to_level(const skeleton::Skeleton& skel, const std::vector<filter::LegChain>& legs,
                                const solve::SolvePlan& plan);
// GroundMode::Default resolved (see there) from the map and whether the rig's sole height is known.
GroundMode resolve_ground(GroundMode requested, const skeleton::Skeleton& skel, const MapChoice& map, bool has_sole);
// Format when a root translation would leave 32-bit float range.
Status check_root_range(const solve::SolvedClip& solved, const std::string& source);
// NotFound naming `source` when a clip with frames posed no joint from its keypoints on any frame
// (solved.totals: every driven joint held): all of its points were missing or below the
// confidence threshold, so the output would be the rest pose throughout.
Status check_something_posed(const solve::SolvedClip& solved, const std::string& source, double min_confidence);

// The solved clip as an animation to append: rotation channels for every driven joint and a
// translation channel for the root and for each attached joint (a foot that is an IK target, moved
// with its lower leg: solve::attach_joints). Times are shifted to start at 0.
io::NewAnimation to_new_animation(const solve::SolvedClip& solved, const std::string& name);

}  // namespace keyrig::pipeline
