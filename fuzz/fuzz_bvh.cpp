// libFuzzer target for the BVH reader: any bytes must give a clip or an Error, never a crash.
// Dictionary: fuzz/bvh.dict. A successful read is also written back, to exercise the writer.
#include <cstddef>
#include <cstdint>
#include <span>

#include "keyrig/io/bvh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  keyrig::io::BvhReadOptions options;
  options.limits.max_file_bytes = std::size_t{1} << 20;
  options.limits.max_joints = 256;
  options.limits.max_frames = 4096;
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));
  keyrig::Result<keyrig::io::BvhClip> clip =
      keyrig::io::read_bvh_from_memory(bytes, "fuzz.bvh", options);
  if (clip) {
    const std::vector<keyrig::skeleton::Pose> poses = keyrig::io::bvh_frame_poses(*clip);
    (void)keyrig::io::format_bvh(clip->skeleton, clip->frame_time_s, poses);
  }
  return 0;
}
