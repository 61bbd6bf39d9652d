// libFuzzer target for the glTF reader: any bytes must give a model or an Error, never a crash.
#include <cstddef>
#include <cstdint>
#include <span>

#include "keyrig/io/gltf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  keyrig::io::GltfLoadOptions options;
  options.limits.max_file_bytes = std::size_t{64} << 20;
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));
  (void)keyrig::io::load_gltf_from_memory(bytes, "fuzz.gltf", options);
  return 0;
}
