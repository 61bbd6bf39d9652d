#include "keyrig/pipeline/explain.hpp"

#include <cmath>

#include "keyrig/math/rotation.hpp"

namespace keyrig::pipeline {

JointDifference joint_difference(const math::Mat4& posed, const math::Mat4& rest) {
  JointDifference d;
  d.difference = posed * rest.inverse();
  const math::Quat q = math::rotation_of(d.difference);
  const Eigen::AngleAxisd aa(q);
  d.angle_deg = math::deg_from_rad(aa.angle());
  d.axis = aa.axis();
  if (d.angle_deg > 180.0) {
    d.angle_deg = 360.0 - d.angle_deg;
    d.axis = -d.axis;
  }
  d.rest_position = math::translation_of(rest);
  d.posed_position = math::translation_of(posed);
  d.scale = std::cbrt(std::abs(math::linear_of(d.difference).determinant()));
  return d;
}

}  // namespace keyrig::pipeline
