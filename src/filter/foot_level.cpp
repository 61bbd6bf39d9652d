#include "keyrig/filter/foot_level.hpp"

#include <cassert>
#include <cmath>

#include "keyrig/skeleton/fk.hpp"

namespace keyrig::filter {

math::Quat heading_of(const math::Quat& q) {
  const double norm = std::hypot(q.w(), q.y());
  if (!(norm > 1e-12)) return math::Quat::Identity();
  return math::Quat(q.w() / norm, 0.0, q.y() / norm, 0.0);
}

void level_feet(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs, const std::vector<bool>& level,
                skeleton::Pose& pose, std::span<math::Mat4> world) {
  assert(level.size() == legs.size());
  assert(static_cast<int>(world.size()) == skel.joint_count());
  skeleton::compute_world(skel, pose.local, world);
  const auto& rest = skel.rest_world();
  for (size_t k = 0; k < legs.size(); ++k) {
    if (!level[k]) continue;
    const auto lower = static_cast<size_t>(legs[k].lower), foot = static_cast<size_t>(legs[k].foot);
    const math::Quat turn = math::rotation_of(world[lower]) * math::rotation_of(rest[lower]).conjugate();
    const math::Quat world_foot = heading_of(turn) * math::rotation_of(rest[foot]);
    const int p = skel.parent(legs[k].foot);
    const math::Mat4& world_from_parent = p >= 0 ? world[static_cast<size_t>(p)] : skel.world_from_root_parent(legs[k].foot);
    pose.local[foot].rotation = (math::rotation_of(world_from_parent).conjugate() * world_foot).normalized();
  }
}

}  // namespace keyrig::filter
