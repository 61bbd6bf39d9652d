#include "keyrig/skeleton/animation.hpp"

#include <algorithm>
#include <cassert>

namespace keyrig::skeleton {

double Animation::duration_s() const {
  double d = 0.0;
  for (const auto& c : channels)
    if (!c.times_s.empty()) d = std::max(d, c.times_s.back());
  return d;
}

std::vector<double> Animation::key_times() const {
  std::vector<double> t;
  for (const auto& c : channels) t.insert(t.end(), c.times_s.begin(), c.times_s.end());
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

namespace {

template <int N>
Eigen::Matrix<double, N, 1> key_value(const Channel& c, size_t key, int part) {
  // part: 0 in-tangent, 1 value, 2 out-tangent (cubic); 1 only for other modes.
  const size_t stride = c.interpolation == Interpolation::CubicSpline ? 3 * N : N;
  const size_t offset = c.interpolation == Interpolation::CubicSpline ? static_cast<size_t>(part) * N : 0;
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = c.values[key * stride + offset + static_cast<size_t>(i)];
  return v;
}

template <int N>
Eigen::Matrix<double, N, 1> sample_channel(const Channel& c, double t) {
  const auto& ts = c.times_s;
  assert(!ts.empty());
  if (t <= ts.front()) return key_value<N>(c, 0, 1);
  if (t >= ts.back()) return key_value<N>(c, ts.size() - 1, 1);
  const size_t k1 = static_cast<size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin());
  const size_t k0 = k1 - 1;
  const double dt = ts[k1] - ts[k0];
  const double u = dt > 0 ? (t - ts[k0]) / dt : 0.0;
  switch (c.interpolation) {
    case Interpolation::Step:
      return key_value<N>(c, k0, 1);
    case Interpolation::CubicSpline: {
      using V = Eigen::Matrix<double, N, 1>;  // never `auto` with Eigen expressions
      const V p0 = key_value<N>(c, k0, 1);
      const V m0 = key_value<N>(c, k0, 2) * dt;
      const V p1 = key_value<N>(c, k1, 1);
      const V m1 = key_value<N>(c, k1, 0) * dt;
      const double u2 = u * u, u3 = u2 * u;
      return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 +
             (u3 - u2) * m1;
    }
    case Interpolation::Linear:
      break;
  }
  const Eigen::Matrix<double, N, 1> a = key_value<N>(c, k0, 1);
  const Eigen::Matrix<double, N, 1> b = key_value<N>(c, k1, 1);
  if constexpr (N == 4) {
    const math::Quat qa = math::quat_from_xyzw(a[0], a[1], a[2], a[3]).normalized();
    const math::Quat qb = math::quat_from_xyzw(b[0], b[1], b[2], b[3]).normalized();
    const math::Quat q = qa.slerp(u, qb);  // Eigen's slerp takes the shorter arc
    return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
  } else {
    return (1 - u) * a + u * b;
  }
}

}  // namespace

void sample_animation(const Skeleton& skel, const Animation& anim, double t_s, const Pose& base,
                      Pose& out_pose) {
  assert(static_cast<int>(base.local.size()) == skel.joint_count());
  out_pose.local = base.local;
  for (const auto& c : anim.channels) {
    if (c.joint < 0 || c.joint >= skel.joint_count() || c.times_s.empty()) continue;
    auto& tr = out_pose.local[static_cast<size_t>(c.joint)];
    switch (c.path) {
      case ChannelPath::Translation: tr.translation = sample_channel<3>(c, t_s); break;
      case ChannelPath::Scale: tr.scale = sample_channel<3>(c, t_s); break;
      case ChannelPath::Rotation: {
        const Eigen::Vector4d v = sample_channel<4>(c, t_s);
        tr.rotation = math::quat_from_xyzw(v[0], v[1], v[2], v[3]).normalized();
        break;
      }
    }
  }
}

}  // namespace keyrig::skeleton
