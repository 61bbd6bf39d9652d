// libFuzzer target for the keypoint reader with format MediaPipeJson: any bytes must give a clip or an
// Error, never a crash. Dictionary: fuzz/mediapipe.dict.
#include <cstddef>
#include <cstdint>
#include <span>

#include "keyrig/io/keypoints_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  keyrig::io::KeypointReadOptions options;
  options.format = keyrig::io::KeypointFormat::MediaPipeJson;
  options.limits.max_file_bytes = std::size_t{64} << 20;
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));
  (void)keyrig::io::read_keypoints_from_memory(bytes, "fuzz.jsonl", options);
  return 0;
}
