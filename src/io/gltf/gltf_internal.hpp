// Private helpers shared by the glTF reader and writer (src/io/gltf only).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "keyrig/core/result.hpp"

// tinygltf exports its base64 coder from the shared library but declares it only inside the
// TINYGLTF_IMPLEMENTATION section of tiny_gltf.h, so we repeat the two declarations here
// (signatures from tiny_gltf.h 2.7.0; the symbols are in libtinygltf.so.2d).
namespace tinygltf {
std::string base64_encode(unsigned char const* bytes_to_encode, unsigned int in_len);
std::string base64_decode(std::string const& encoded_string);
}  // namespace tinygltf

namespace keyrig::io::gltf_detail {

inline constexpr std::uint32_t kGlbMagic = 0x46546C67;      // "glTF"
inline constexpr std::uint32_t kChunkJson = 0x4E4F534A;     // "JSON"
inline constexpr std::uint32_t kChunkBin = 0x004E4942;      // "BIN\0"

inline bool is_glb(std::span<const std::byte> bytes) {
  return bytes.size() >= 4 && bytes[0] == std::byte{'g'} && bytes[1] == std::byte{'l'} &&
         bytes[2] == std::byte{'T'} && bytes[3] == std::byte{'F'};
}

struct GlbParts {
  std::span<const std::byte> json;
  std::optional<std::span<const std::byte>> bin;
};

// Checks the GLB header (magic, version 2, length == file size) and the chunk layout (JSON
// first, optional BIN second, every chunk inside the file). Errors: Parse / Unsupported.
Result<GlbParts> split_glb(std::span<const std::byte> bytes, const std::string& name);

// Deepest nesting of JSON arrays/objects in `text` (strings skipped); stops counting past
// `stop_at`, so it is linear and allocation-free.
int json_depth(std::span<const std::byte> text, int stop_at);

// Decodes a `data:[<mime>][;base64],<payload>` URI. nullopt when it is not a base64 data URI
// or the payload has characters outside the base64 alphabet.
std::optional<std::string> decode_data_uri(const std::string& uri);
bool is_data_uri(const std::string& uri);

}  // namespace keyrig::io::gltf_detail
