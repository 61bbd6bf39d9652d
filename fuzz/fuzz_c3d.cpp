// libFuzzer target for the C3D reader (also with truncated files accepted, to reach the data loop).
#include <cstddef>
#include <cstdint>
#include <span>

#include "keyrig/io/c3d_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = std::as_bytes(std::span(data, size));
  (void)keyrig::io::read_c3d_from_memory(bytes, "fuzz.c3d");
  keyrig::io::C3dReadOptions o;
  o.allow_truncated = true;
  (void)keyrig::io::read_c3d_from_memory(bytes, "fuzz.c3d", o);
  return 0;
}
