// keyrig/filter/ground_placement.hpp — puts a retargeted rig on its own floor: one vertical offset
// of the root so that the rig's standing foot is at the height its feet have when the rig stands.
//
// Retargeting keeps the subject's root height scaled by the root scale; the subject's ankle
// height, leg proportions and mocap floor are not the rig's, so the rig's feet float or sink
// (CMU 02_01 onto the Quaternius robot: its lowest foot 0.12 m above standing height). The floor is
// y = 0. A rig's standing foot height is its foot joint's height above its sole: in the rest pose,
// the lowest foot joint's height above the feet meshes' lowest vertex (pipeline::rest_sole_height). That
// holds for a rest pose that is not standing too (girl.glb's rest pose is mid-run: right foot
// joint 0.37 m up, the left one on the ground). A rig without a mesh (BVH) has no sole: its foot
// joints stand on the floor. A source held in 3D (filter::HeldCentre::Full: no root height of its
// own) is placed per frame instead (held_ground_offsets).
// Heights in metres, keyrig frame (+Y up).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <span>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/filter/foot_lock.hpp"
#include "keyrig/keypoints/keypoint_clip.hpp"
#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/skeleton.hpp"

namespace keyrig::filter {

struct GroundPlacementParams {
  // Default 0.1: the quantile, over frames, of the lowest foot's height above its standing height
  // that is moved to 0. Low, because the lowest foot is flat (at standing height) in mid-stance
  // and higher at heel strike, heel rise and in the air; not the minimum, which one glitch or a
  // deep lunge would set. Frames where every foot is in the air (jumps, runs) sit at the top of
  // this distribution, but they count in its rank: a share a of them makes the value the
  // q / (1 − a) quantile of the standing frames, i.e. lowers the rig somewhat (a jump over 17% of
  // CMU 02_01: under 1 cm, tested).
  double quantile = 0.1;
  // Errors (InvalidArgument): quantile outside [0, 1].
  [[nodiscard]] Status validate() const;
};

// The lowest of the legs' foot joints in the rest pose (world y, metres); NaN without legs.
double lowest_rest_foot_height(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs);
// Per joint: a leg's foot joint or a joint below it (toes); the feet's skin weights are on these.
std::vector<bool> foot_joints(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs);

// The height (world y, metres) of the rig's foot joints when it stands on y = 0: the lowest of
// the legs' foot joints in the rest pose minus `rest_sole_height_m` (the rig's soles in the rest
// pose, world y); 0 without it (no mesh). NaN without legs.
double standing_foot_height(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs,
                            std::optional<double> rest_sole_height_m);

// The vertical offset (metres, add to the root's world height) that puts the rig on its floor:
// minus the `params.quantile` of, per frame, the lowest foot track's height above
// `standing_height_m`. `tracks[leg][frame]` are foot joint positions (world, metres); tracks of
// unequal length are asserted; non-finite heights are skipped. 0 when no frame has a finite height.
double ground_offset(const std::vector<std::vector<math::Vec3>>& tracks, double standing_height_m,
                     const GroundPlacementParams& params = {});

// Per frame, for a source whose centre is held in 3D (its height comes from its feet:
// filter::HeldCentre::Full, so there is no root height of its own to keep, and one offset for the
// clip would leave the rig's proportions in the knee bends: its scaled hip height drops more or
// less than its legs' reach): the offset that puts the rig's lowest foot track at
// `standing_height_m` + `scale` × `lift[f]`, the subject's lowest ankle above its standing height
// (metres; NaN: unknown). A frame with no finite height or lift takes the previous frame's offset
// (the first frames: the first offset found). Empty when no frame has one (place the clip with
// ground_offset then). `lift` has one value per frame of the tracks (asserted).
std::vector<double> held_ground_offsets(const std::vector<std::vector<math::Vec3>>& tracks, double standing_height_m,
                                        std::span<const double> lift, double scale);

// A keypoint clip's `left_ankle` and `right_ankle` (indices into its names; −1: missing).
std::array<int, 2> ankle_points(const std::vector<std::string>& names);
// The lowest confident, finite one of `ankles` in one frame (world y, metres); NaN when none.
double lowest_ankle(std::span<const math::Vec3> points, std::span<const float> confidence, std::array<int, 2> ankles,
                    double min_confidence);

// The subject's lowest ankle (its `left_ankle` and `right_ankle`, confident ones) above its
// standing height, per frame of a levelled clip (+Y up, metres): minus the `params.quantile` of
// the lowest ankle's height over frames, as ground_offset places the rig. NaN where no ankle is
// confident; empty when the clip names no ankles.
std::vector<double> ankle_lift(const keypoints::KeypointClip& clip, double min_confidence,
                               const GroundPlacementParams& params = {});

// The change of a joint's local translation (in its parent's frame) that moves it, and so its
// subtree, by `world_shift` (metres) when its parent does not move: `world_from_parent` is the
// parent's world transform (for a root, world_from_root_parent). Its scale is undone too.
math::Vec3 local_shift(const math::Mat4& world_from_parent, const math::Vec3& world_shift);

// The joints a vertical offset of the root moves: the root, and each of `translated` (joints
// whose local translation the solve writes: feet that are IK targets) with neither the root nor
// another of them above it. Their parents are not posed by the solve (they stay at rest), so each
// one's shift is local_shift(rest_world_from_parent(skel, j), ...).
std::vector<int> joints_moved_by_root_offset(const skeleton::Skeleton& skel, int root, std::span<const int> translated);
// A joint's parent's world transform at rest; world_from_root_parent for a root.
math::Mat4 rest_world_from_parent(const skeleton::Skeleton& skel, int joint);

}  // namespace keyrig::filter
