// keyrig/io/limits.hpp — limits every reader enforces on untrusted input (ErrorCode::Limit).
// Callers may pass their own; the defaults suit a desktop tool.
#pragma once

#include <cstddef>
#include <cstdint>

namespace keyrig::io {

struct Limits {
  std::size_t max_file_bytes = std::size_t{2} << 30;  // 2 GiB
  std::int64_t max_frames = 10'000'000;
  int max_points = 4096;      // keypoints per frame
  int max_joints = 4096;      // joints per skeleton
  int max_json_depth = 64;
};

}  // namespace keyrig::io
