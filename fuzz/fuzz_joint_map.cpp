// libFuzzer target for the keyrig map reader.
#include <cstddef>
#include <cstdint>
#include <span>

#include "keyrig/io/joint_map_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = std::as_bytes(std::span(data, size));
  (void)keyrig::io::read_joint_map_from_memory(bytes, "fuzz.map.json");
  return 0;
}
