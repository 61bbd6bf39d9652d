#include "keyrig/filter/foot_level.hpp"

#include <cassert>
#include <cmath>


namespace keyrig::filter {

math::Quat heading_of(const math::Quat& q) {
  const double norm = std::hypot(q.w(), q.y());
  if (!(norm > 1e-12)) return math::Quat::Identity();
  return math::Quat(q.w() / norm, 0.0, q.y() / norm, 0.0);
}

namespace {

// The chain from `joint`'s root down to `joint` (empty for -1), with the root's scene rotation.
template <class Chain>
Chain chain_to(const skeleton::Skeleton& skel, int joint) {
  Chain c;
  if (joint < 0) return c;
  for (int j = joint; j >= 0; j = skel.parent(j)) c.joints.insert(c.joints.begin(), j);
  c.above = math::rotation_of(skel.world_from_root_parent(c.joints.front()));
  return c;
}

}  // namespace

FootLeveller::FootLeveller(const skeleton::Skeleton& skel, const std::vector<LegChain>& legs,
                           const std::vector<bool>& level) {
  assert(level.size() == legs.size());
  const auto& rest = skel.rest_world();
  for (size_t k = 0; k < legs.size(); ++k) {
    if (!level[k]) continue;
    Leg l;
    l.foot = legs[k].foot;
    l.lower = chain_to<Chain>(skel, legs[k].lower);
    l.parent = chain_to<Chain>(skel, skel.parent(legs[k].foot));
    if (l.parent.joints.empty()) l.parent.above = math::rotation_of(skel.world_from_root_parent(l.foot));
    l.rest_lower_inverse = math::rotation_of(rest[static_cast<size_t>(legs[k].lower)]).conjugate();
    l.rest_foot = math::rotation_of(rest[static_cast<size_t>(l.foot)]);
    legs_.push_back(std::move(l));
  }
}

math::Quat FootLeveller::world_rotation(const Chain& chain, const skeleton::Pose& pose) const {
  math::Quat q = chain.above;
  for (int j : chain.joints) q = q * pose.local[static_cast<size_t>(j)].rotation;
  return q;
}

void FootLeveller::apply(skeleton::Pose& pose) const {
  for (const Leg& l : legs_) {
    const math::Quat turn = world_rotation(l.lower, pose) * l.rest_lower_inverse;
    const math::Quat world_foot = heading_of(turn.normalized()) * l.rest_foot;
    pose.local[static_cast<size_t>(l.foot)].rotation =
        (world_rotation(l.parent, pose).conjugate() * world_foot).normalized();
  }
}

}  // namespace keyrig::filter
