// keyrig/solve/solve.hpp — poses a skeleton from keypoints, frame by frame.
//
// For each driven joint, parents first: its references (keypoints/joint_map.hpp) give rest
// directions in the joint's frame (a_i) and target directions in the world (b_i). Both are
// expressed in the parent's frame as currently posed; the joint's local rotation becomes
// delta · rest_rotation, where delta is
//   * the weighted Wahba/Kabsch rotation when two or more non-collinear references are valid,
//   * the swing (minimal rotation) of the single reference when the joint has only one,
//   * when a multi-reference joint degenerates (references collinear or some missing): the swing
//     of its strongest valid reference applied to the previous frame's rotation, which keeps
//     the previous frame's twist,
//   * when no reference is valid (points below `min_confidence`): the previous frame's rotation
//     (rest on the first frame).
// Local translations and scales keep their rest values, except the root joint's translation,
// which puts the rig's root point (JointMap::root_point_on_rig, by default the root joint's
// origin) at `root_scale × point(root)` in the world (metres), and attached joints' (below). Joints
// above the root and joints the map does not drive keep their rest local transforms.
// Attached joints (attach_joints; e.g. a foot that is an IK target, not a child of its lower
// leg) are solved as if they were children of the joint they are attached to, with their rest
// offset to it as rest local transform: world_from_joint = world_from_to · (rest world_from_to)⁻¹ ·
// (rest world_from_joint), and their references (if any) swing/twist them on top relative to that
// virtual parent. The result is expressed in the joint's real parent frame: local rotation and
// translation both change (scale stays at rest).
// Frames: keypoints in keyrig's internal frame (metres, +Y up); poses are parent_from_joint.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/filter/joint_limits.hpp"
#include "keyrig/keypoints/joint_map.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::solve {

struct SolveParams {
  // Points with confidence below this do not drive bones; [0, 1]. Default 0.5.
  double min_confidence = 0.5;
  // Metres of rig per metre of subject for the root translation; 0 (default) estimates it as
  // Σ rig lengths / Σ median subject lengths over the map's scale chains (JointMap::scale_chains;
  // by default the driven bones below the root).
  double root_scale = 0.0;
  // Minimum sine of a bend angle for a bend reference to count (weights scale with the sine).
  double min_bend_sine = 0.08;
  // Threads solve_clip may use (0: one per hardware thread; default 1). Frame ranges are solved
  // in parallel only where the result is the serial one exactly (see solve_clip); solve_frame
  // ignores it.
  int threads = 1;

  // Errors (InvalidArgument): min_confidence outside [0, 1], negative or non-finite root_scale,
  // min_bend_sine outside [0, 1), negative threads.
  [[nodiscard]] Status validate() const;
};

// A JointMap compiled against one skeleton and one list of point names. Immutable; shared by
// all frames. Built by compile_plan.
struct SolvePlan {
  struct PointSlot { int begin = 0, count = 0; };  // mean of point_indices[begin, begin+count)
  struct Ref {
    math::Vec3 rest_dir_local = math::Vec3::UnitY();  // unit, in the joint's own frame
    bool bend = false;
    // Bend references whose rig side is a hinge (RigVector::Kind::Bend): the rest bone direction
    // from → to in the joint's frame (unit). A bend smaller than RigVector::free_twist_from_deg
    // (cosine of the angle between the segments above bend_free_cos) has its normal sign-checked
    // against the rig's hinge carried by the bone's swing, in the posed parent (body) frame, from
    // rest (bend_twist_free false: so that a limb bent the wrong way, a backward knee, is seen as
    // such instead of twisting the bone 180°) or from the previous frame's rotation (true).
    bool bend_sign_check = false;
    bool bend_twist_free = false;
    double bend_free_cos = -1.0;
    math::Vec3 bend_bone_local = math::Vec3::UnitY();
    PointSlot from, to, c;                            // Points: to − from; Bend: cross(to−from, c−to)
    double weight = 1.0;
    std::string label;                                // for `keyrig info`
  };
  struct Joint {
    bool driven = false;
    int ref_begin = 0, ref_count = 0;
    bool multi = false;  // planned with ≥ 2 references
  };
  std::vector<int> point_indices;
  std::vector<Ref> refs;
  std::vector<Joint> joints;  // one per skeleton joint
  int point_count = 0;  // number of point names the plan was compiled for
  int root_joint = -1;
  math::Vec3 root_point_local = math::Vec3::Zero();  // the rig's root point in the root's frame
  PointSlot root_point;
  bool has_root_point = false;
  // Rig length and subject point chain (summed segment lengths) used to estimate root_scale.
  struct LengthPair { double rig_length = 0; std::vector<PointSlot> chain; };
  std::vector<LengthPair> length_pairs;
  std::vector<int> driven_joints;  // in skeleton order
  std::vector<math::Quat> root_parent_rotation;  // rotation_of(world_from_root_parent), per joint
  // Joint limits applied to each driven joint as soon as it is solved, before its children, so
  // that the children are solved against the limited parent (attach_joint_limits). Empty: none.
  std::vector<filter::JointLimit> limits;
  std::vector<int> limit_of_joint;  // per joint: index into `limits` or −1
  double limit_softness_rad = 0.0;
  // Joints solved as children of another joint (attach_joints). Empty: none.
  struct Attachment {
    int joint = -1;                      // the attached joint
    int to = -1;                         // its virtual parent
    math::Transform to_from_joint_rest;  // (rest world_from_to)⁻¹ · rest world_from_joint
  };
  std::vector<Attachment> attachments;
  std::vector<int> attachment_of_joint;  // per joint: index into `attachments` or −1 (or empty)
  // Joints in solve order, parents and virtual parents first; empty: skeleton order.
  std::vector<int> order;
};

// Makes solve_frame place `joint` as if it were a child of `to` (see the file comment), for each
// pair. Errors (InvalidArgument): a joint index out of range, a joint attached twice or to
// itself, an attachment to one of its own descendants or a cycle (where "attach_joints").
Status attach_joints(SolvePlan& plan, const skeleton::Skeleton& skel,
                     std::span<const std::pair<int, int>> joint_to);

// Moves the attached joints of `pose` with their virtual parents as the pose now stands (after
// rotation filtering or IK changed the chain): origin at the rest offset from the virtual parent;
// orientation kept in the real parent's frame for joints the plan drives, the rest offset's for
// the others. `world` is scratch with joint_count entries. Does not allocate.
void follow_attachments(const skeleton::Skeleton& skel, const SolvePlan& plan, skeleton::Pose& pose,
                        std::span<math::Mat4> world);

// Makes solve_frame apply `limits` (filter/joint_limits.hpp) joint by joint while solving.
void attach_joint_limits(SolvePlan& plan, const filter::JointLimits& limits);

// Compiles `map`. `body_axes` is the rig's rest body frame (columns: left, up, forward; world
// frame, orthonormal; see keypoints::humanoid_body_axes), needed only by maps with BodyAxis or
// Bend references. Errors: NotFound when the map names a joint or point that does not exist (the
// message lists it and `where` is map.source), Format when a reference is degenerate on the rig
// (zero-length rest direction) or a body axis is used without a body frame, InvalidArgument when
// nothing would be driven.
Result<SolvePlan> compile_plan(const skeleton::Skeleton& skel, const keypoints::JointMap& map,
                               const std::vector<std::string>& point_names,
                               const math::Mat3* body_axes = nullptr);

// State carried from frame to frame and scratch memory; sized once for one skeleton, so the
// per-frame call does not allocate.
struct SolveWorkspace {
  explicit SolveWorkspace(const skeleton::Skeleton& skel);
  void reset(const skeleton::Skeleton& skel);  // back to "first frame"
  std::vector<math::Quat> previous_local;  // last solved local rotation per joint
  math::Vec3 previous_root_translation = math::Vec3::Zero();
  std::vector<math::Quat> world_rotation;  // scratch
  std::vector<math::Mat4> world;           // scratch: world_from_joint, joints before the root joint only
  std::vector<math::Vec3> from, to;        // scratch for Wahba
  std::vector<double> weights;
  bool started = false;  // a frame was solved since reset
};

struct FrameReport {
  int wahba = 0;     // joints solved with full orientation
  int swing = 0;     // single-reference swings
  int fallback = 0;  // multi-reference joints that fell back to swing on the previous twist
  int held = 0;      // driven joints held for lack of confident references
  int continued = 0; // small bends of a free-twist hinge (an elbow) signed by the previous frame's twist
  FrameReport& operator+=(const FrameReport& o) {
    wahba += o.wahba, swing += o.swing, fallback += o.fallback, held += o.held, continued += o.continued;
    return *this;
  }
};

// Solves one frame. `points`/`confidence` have one entry per point name the plan was compiled
// with (asserted). `out_pose.local` must have joint_count entries (asserted); every entry is
// written. Does not allocate.
FrameReport solve_frame(const skeleton::Skeleton& skel, const SolvePlan& plan,
                        const SolveParams& params, double root_scale,
                        std::span<const math::Vec3> points, std::span<const float> confidence,
                        SolveWorkspace& ws, skeleton::Pose& out_pose);

// The subject's length of the plan's length pair `pair` (plan.length_pairs) on one frame: the
// summed distances along its chain of points (keypoint units), NaN when a point of the chain is
// below min_confidence.
double subject_chain_length(const SolvePlan& plan, size_t pair, std::span<const math::Vec3> points,
                            std::span<const float> confidence, double min_confidence);
// The root scale from one subject length per length pair (NaN or ≤ 0: unknown, skipped):
// Σ rig lengths / Σ subject lengths over the known pairs; 1 when none is known.
double root_scale_from_lengths(const SolvePlan& plan, std::span<const double> subject_lengths);

// root_scale as SolveParams documents (uses params.root_scale when > 0): root_scale_from_lengths
// of each pair's median subject_chain_length over the clip.
double estimate_root_scale(const SolvePlan& plan, const keypoints::KeypointClip& clip,
                           const SolveParams& params);

// A whole clip, solved: per frame one local rotation per driven or attached joint, the root's
// local translation and the attached joints' local translations.
struct SolvedClip {
  std::vector<double> times_s;
  std::vector<int> rotation_joints;        // plan.driven_joints ∪ attached joints, in skeleton order
  std::vector<math::Quat> rotations;       // [frame * rotation_joints.size() + k]
  int root_joint = -1;
  std::vector<math::Vec3> root_translations;  // [frame], parent_from_joint translation
  std::vector<int> translation_joints;        // non-root joints with translations: the attached ones
  std::vector<math::Vec3> translations;       // [frame * translation_joints.size() + k], parent_from_joint
  double root_scale = 1.0;
  FrameReport totals;
};

// Solves every frame of `clip`. `progress(done, total)` is called now and then when set, always
// on the calling thread. With params.threads != 1, frame ranges are solved on several threads:
// a range starts only at a frame whose solve does not depend on the previous frames (no joint
// held or falling back on the previous twist, no small elbow bend signed by it, root placed from
// the frame's points), so the result equals the single-threaded one bit for bit; a clip with no
// such frame is solved on one thread (relaxed arms, elbows bent 5–20° on every frame, are such a
// clip: FrameReport::continued). Allocates the output and, with threads, one workspace per thread.
// Errors: those of params.validate(), InvalidArgument when the clip's point count differs from
// the plan's.
Result<SolvedClip> solve_clip(const skeleton::Skeleton& skel, const SolvePlan& plan,
                              const keypoints::KeypointClip& clip, const SolveParams& params,
                              const std::function<void(int, int)>& progress = {});

// Flips each frame's rotation of every channel to the hemisphere of the previous frame's (q and
// −q are the same rotation): interpolating consecutive keys component-wise, as Blender's importer
// does per F-curve, then takes the short arc. One serial pass from frame 0; solve_clip's output
// is already so, and pose_clip (after its post-processing: foot lock, leveller) and the stream
// call it once more.
void keep_sign_continuity(SolvedClip& solved);

// The pose of frame `frame` of a solved clip (rest pose with the solved values applied).
void pose_at(const skeleton::Skeleton& skel, const SolvedClip& solved, int frame,
             skeleton::Pose& out_pose);

}  // namespace keyrig::solve
