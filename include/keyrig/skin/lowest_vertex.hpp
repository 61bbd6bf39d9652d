// keyrig/skin/lowest_vertex.hpp — the lowest point of a rig's skinned meshes in one pose: where
// the rig's soles are (ground placement, filter/ground_placement.hpp).
// Frames and units: world y (keyrig frame, +Y up), metres; `world_from_joint` as skin/lbs.hpp.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "keyrig/math/types.hpp"
#include "keyrig/skeleton/skeleton.hpp"
#include "keyrig/skin/lbs.hpp"

namespace keyrig::skin {

// The smallest world y of the meshes' vertices skinned with `world_from_joint` (joint_count
// entries, asserted), counting only vertices whose largest weight is on a joint with
// `joint_mask[joint]` (joint_count entries) when the mask is not empty; empty without such
// vertices or when none is finite. Allocates one mesh's worth of positions.
std::optional<double> lowest_vertex_height(const skeleton::Skeleton& skel, std::span<const SkinnedMesh> meshes,
                                           std::span<const math::Mat4> world_from_joint,
                                           const std::vector<bool>& joint_mask = {});

}  // namespace keyrig::skin
