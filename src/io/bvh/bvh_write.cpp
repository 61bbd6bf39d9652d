// BVH writer. BVH joints have identity rest rotations, keyrig joints (from glTF) need not, so
// each joint is written in a "BVH frame": the joint's origin with the world rotation
// world_from_joint · rest_world_rotation⁻¹ (identity at rest). See io/bvh.hpp.
#include <charconv>
#include <cmath>
#include <string>

#include "bvh_internal.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/math/conventions.hpp"
#include "keyrig/skeleton/fk.hpp"

namespace keyrig::io {
namespace {

void append_number(std::string& out, double v, int decimals) {
  char buf[64];
  const std::to_chars_result r =
      std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) {
    out += "0";  // unreachable for finite values of sane magnitude; inputs are checked finite
    return;
  }
  out.append(buf, r.ptr);
}

void append_vec3(std::string& out, const math::Vec3& v, int decimals) {
  for (int a = 0; a < 3; ++a) {
    if (a > 0) out += ' ';
    append_number(out, v[a], decimals);
  }
}

std::string bvh_name(const std::string& name, int joint) {
  if (name.empty()) return "joint_" + std::to_string(joint);
  std::string out = name;
  for (char& c : out) {
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '{' || c == '}') c = '_';
  }
  return out;
}

bool is_finite(const math::Transform& t) {
  return t.translation.allFinite() && t.rotation.coeffs().allFinite() && t.scale.allFinite();
}

}  // namespace

Status BvhWriteOptions::validate() const {
  if (!std::isfinite(metres_per_unit) || !(metres_per_unit > 0.0)) {
    return make_error(ErrorCode::InvalidArgument, "metres_per_unit must be finite and > 0",
                      "BvhWriteOptions.metres_per_unit");
  }
  if (decimals < 6 || decimals > 12) {
    return make_error(ErrorCode::InvalidArgument,
                      "decimals must be in 6..12, got " + std::to_string(decimals),
                      "BvhWriteOptions.decimals");
  }
  if (!std::isfinite(position_tolerance_m) || position_tolerance_m < 0.0) {
    return make_error(ErrorCode::InvalidArgument, "position_tolerance_m must be finite and ≥ 0",
                      "BvhWriteOptions.position_tolerance_m");
  }
  return Ok{};
}

Result<std::string> format_bvh(const skeleton::Skeleton& skel, double frame_time_s,
                               std::span<const skeleton::Pose> frames,
                               const BvhWriteOptions& options) {
  KEYRIG_TRY_STATUS(options.validate());
  if (!std::isfinite(frame_time_s) || !(frame_time_s > 0.0)) {
    return make_error(ErrorCode::InvalidArgument, "frame_time_s must be finite and > 0",
                      "write_bvh: frame_time_s");
  }
  if (frames.empty())
    return make_error(ErrorCode::InvalidArgument, "no frames", "write_bvh: frames");
  const int n = skel.joint_count();
  const auto nz = static_cast<std::size_t>(n);
  int root = -1;
  for (int j = 0; j < n; ++j) {
    if (skel.parent(j) >= 0) continue;
    if (root >= 0) {
      return make_error(
          ErrorCode::Unsupported,
          "multiple roots are not supported: '" + skel.name(root) + "' and '" + skel.name(j) + "'",
          "write_bvh: skeleton");
    }
    root = j;
  }
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const std::string where = "write_bvh: frames/" + std::to_string(f);
    if (frames[f].local.size() != nz) {
      return make_error(ErrorCode::InvalidArgument,
                        "expected " + std::to_string(n) + " joint transforms, got " +
                            std::to_string(frames[f].local.size()),
                        where);
    }
    for (const math::Transform& t : frames[f].local) {
      if (!is_finite(t))
        return make_error(ErrorCode::InvalidArgument, "non-finite transform", where);
    }
  }

  // Depth-first pre-order: the order of the hierarchy text and of every data row.
  std::vector<int> order;
  order.reserve(nz);
  std::vector<int> stack{root};
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    order.push_back(j);
    const std::vector<int>& ch = skel.children(j);
    for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back(*it);
  }

  const std::vector<math::Mat4>& rest_world = skel.rest_world();
  std::vector<math::Quat> rest_rot_inv(nz);
  std::vector<math::Vec3> rest_offset(nz, math::Vec3::Zero());  // BVH OFFSET in metres
  for (int j = 0; j < n; ++j) {
    const auto jz = static_cast<std::size_t>(j);
    rest_rot_inv[jz] = math::rotation_of(rest_world[jz]).conjugate();
    const int p = skel.parent(j);
    if (p >= 0) {
      rest_offset[jz] = math::translation_of(rest_world[jz]) -
                        math::translation_of(rest_world[static_cast<std::size_t>(p)]);
    }
  }

  // Per frame and joint: BVH local rotation and BVH offset (metres, in the parent's BVH frame).
  const std::size_t frame_count = frames.size();
  std::vector<math::Quat> local_rot(frame_count * nz);
  std::vector<math::Vec3> local_pos(frame_count * nz);
  std::vector<char> animated(nz, 0);
  std::vector<math::Mat4> world(nz);
  std::vector<math::Quat> bvh_world_rot(nz);
  for (std::size_t f = 0; f < frame_count; ++f) {
    skeleton::compute_world(skel, frames[f].local, world);
    for (std::size_t j = 0; j < nz; ++j) {
      math::Quat q = math::rotation_of(world[j]) * rest_rot_inv[j];
      q.normalize();
      bvh_world_rot[j] = q;
    }
    for (std::size_t j = 0; j < nz; ++j) {
      const int p = skel.parent(static_cast<int>(j));
      const std::size_t k = f * nz + j;
      if (p < 0) {
        local_rot[k] = bvh_world_rot[j];
        local_pos[k] = math::translation_of(world[j]);
        continue;
      }
      const auto pz = static_cast<std::size_t>(p);
      const math::Quat parent_inv = bvh_world_rot[pz].conjugate();
      math::Quat q = parent_inv * bvh_world_rot[j];
      q.normalize();
      local_rot[k] = q;
      const math::Vec3 d = math::translation_of(world[j]) - math::translation_of(world[pz]);
      local_pos[k] = parent_inv * d;
      if ((local_pos[k] - rest_offset[j]).norm() > options.position_tolerance_m) animated[j] = 1;
    }
  }

  const double inv_unit = 1.0 / options.metres_per_unit;
  const int dec = options.decimals;
  std::string out;
  out.reserve(frame_count * nz * 3 * 14 + nz * 120);
  out += "HIERARCHY\n";
  // Emit the hierarchy with an explicit stack of (joint, state) to close braces in order.
  std::vector<std::pair<int, bool>> todo{{root, false}};
  while (!todo.empty()) {
    auto [j, closing] = todo.back();
    todo.pop_back();
    const auto jz = static_cast<std::size_t>(j);
    int depth = 0;
    for (int p = skel.parent(j); p >= 0; p = skel.parent(p)) ++depth;
    const std::string indent(static_cast<std::size_t>(depth), '\t');
    if (closing) {
      out += indent + "}\n";
      continue;
    }
    out += indent + (j == root ? "ROOT " : "JOINT ") + bvh_name(skel.name(j), j) + "\n";
    out += indent + "{\n";
    out += indent + "\tOFFSET ";
    append_vec3(out, rest_offset[jz] * inv_unit, dec);
    out += "\n" + indent + "\tCHANNELS ";
    if (j == root || animated[jz]) {
      out += "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    } else {
      out += "3 Zrotation Xrotation Yrotation\n";
    }
    const std::vector<int>& ch = skel.children(j);
    if (ch.empty()) {
      const math::Vec3 tail = math::transform_vector(rest_world[jz], skel.tail_local(j));
      out += indent + "\tEnd Site\n" + indent + "\t{\n" + indent + "\t\tOFFSET ";
      append_vec3(out, tail * inv_unit, dec);
      out += "\n" + indent + "\t}\n";
    }
    todo.emplace_back(j, true);
    for (auto it = ch.rbegin(); it != ch.rend(); ++it) todo.emplace_back(*it, false);
  }
  out += "MOTION\nFrames: " + std::to_string(frame_count) + "\nFrame Time: ";
  append_number(out, frame_time_s, 9);
  out += "\n";
  for (std::size_t f = 0; f < frame_count; ++f) {
    bool first = true;
    for (const int j : order) {
      const auto jz = static_cast<std::size_t>(j);
      const std::size_t k = f * nz + jz;
      if (j == root || animated[jz]) {
        if (!first) out += ' ';
        append_vec3(out, local_pos[k] * inv_unit, dec);
        first = false;
      }
      const math::Mat3 r = local_rot[k].toRotationMatrix();
      const std::array<double, 3> zxy = bvh_detail::intrinsic_euler_from_matrix(r, 2, 0, 1);
      for (const double a : zxy) {
        if (!first) out += ' ';
        append_number(out, math::deg_from_rad(a), dec);
        first = false;
      }
    }
    out += '\n';
  }
  return out;
}

Status write_bvh(const std::string& path, const skeleton::Skeleton& skel, double frame_time_s,
                 std::span<const skeleton::Pose> frames, const BvhWriteOptions& options) {
  Result<std::string> text = format_bvh(skel, frame_time_s, frames, options);
  if (!text) return text.error();
  return write_file_atomic(path, *text);
}

}  // namespace keyrig::io
