// libFuzzer target for the .npy keypoint reader.
#include <cstddef>
#include <cstdint>
#include <span>

#include "keyrig/io/npy_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)keyrig::io::read_npy_keypoints_from_memory(std::as_bytes(std::span(data, size)), "fuzz.npy");
  return 0;
}
