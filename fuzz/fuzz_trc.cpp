// libFuzzer target for the TRC marker reader (forced format, so every input reaches it).
#include <cstddef>
#include <cstdint>
#include <span>

#include "keyrig/io/keypoints_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  keyrig::io::KeypointReadOptions o;
  o.format = keyrig::io::KeypointFormat::Trc;
  (void)keyrig::io::read_keypoints_from_memory(std::as_bytes(std::span(data, size)), "fuzz.trc", o);
  return 0;
}
