#include "keyrig/skeleton/pose.hpp"

namespace keyrig::skeleton {

Pose rest_pose(const Skeleton& skel) { return Pose{skel.rest_locals()}; }

}  // namespace keyrig::skeleton
