// keyrig/keypoints/keypoint_clip.hpp — a clip of 3D keypoints, already converted by a reader.
//
// Frame and units: metres, right-handed, +Y up (math/conventions.hpp). The subject's own left
// side should be at +X when it faces +Z; readers document how they achieve this for their
// source (e.g. MediaPipe's x-right/y-down/z-away world landmarks become (x, −y, −z)).
// Time: `times_s[f]` in seconds, `fps` the nominal sample rate.
// Confidence: per point in [0, 1]; 1 when the source gives none. A missing point (JSON null,
// empty CSV cell) has confidence 0 and position (0, 0, 0); it must never drive a bone.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "keyrig/math/types.hpp"

namespace keyrig::keypoints {

// Index of the point named `name` in `names`, or -1.
inline int find_point(const std::vector<std::string>& names, std::string_view name) {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

struct KeypointClip {
  std::string layout = "custom";   // "mediapipe33", "h36m17", "coco17", "body25" or "custom"
  std::vector<std::string> names;  // one per point; layouts use keypoints/layouts.hpp names
  double fps = 30.0;
  std::vector<double> times_s;          // size frame_count()
  std::vector<math::Vec3> positions;    // frame-major: [frame * point_count() + point]
  std::vector<float> confidence;        // same indexing as positions
  std::string source;                   // file name (or "<memory>") for messages

  int point_count() const { return static_cast<int>(names.size()); }
  int frame_count() const { return static_cast<int>(times_s.size()); }
  const math::Vec3& position(int frame, int point) const {
    return positions[static_cast<size_t>(frame) * names.size() + static_cast<size_t>(point)];
  }
  float conf(int frame, int point) const {
    return confidence[static_cast<size_t>(frame) * names.size() + static_cast<size_t>(point)];
  }
  // Index of the point named `name`, or -1.
  int find(const std::string& name) const { return find_point(names, name); }
};

}  // namespace keyrig::keypoints
