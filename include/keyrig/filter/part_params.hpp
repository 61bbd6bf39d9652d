// keyrig/filter/part_params.hpp — one parameter set per body part (keypoints/body_parts.hpp), as
// the per-point keypoint filters (One Euro, Kalman) take them. No geometry.
#pragma once

#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/keypoints/body_parts.hpp"

namespace keyrig::filter {

// `P` has `Status validate() const` and `static constexpr const char* kFilterName` (named in
// validate()'s messages).
template <class P>
struct PartParams {
  P torso, head, arm, hand, leg, foot;

  const P& of(keypoints::BodyPart part) const {
    switch (part) {
      case keypoints::BodyPart::Torso: return torso;
      case keypoints::BodyPart::Head: return head;
      case keypoints::BodyPart::Arm: return arm;
      case keypoints::BodyPart::Hand: return hand;
      case keypoints::BodyPart::Leg: return leg;
      case keypoints::BodyPart::Foot: return foot;
    }
    return torso;
  }
  P& of(keypoints::BodyPart part) { return const_cast<P&>(static_cast<const PartParams&>(*this).of(part)); }

  // Each part's validate(); the message names the filter and the part.
  [[nodiscard]] Status validate() const {
    using keypoints::BodyPart;
    for (BodyPart part : {BodyPart::Torso, BodyPart::Head, BodyPart::Arm, BodyPart::Hand, BodyPart::Leg, BodyPart::Foot}) {
      Status s = of(part).validate();
      if (!s) {
        Error e = s.error();
        e.message = std::string(P::kFilterName) + " " + std::string(keypoints::body_part_id(part)) + ": " + e.message;
        return e;
      }
    }
    return Ok{};
  }

  // The set of each named point, by keypoints::body_part_of(name).
  std::vector<P> per_point(const std::vector<std::string>& point_names) const {
    std::vector<P> out;
    out.reserve(point_names.size());
    for (const std::string& n : point_names) out.push_back(of(keypoints::body_part_of(n)));
    return out;
  }
};

}  // namespace keyrig::filter
