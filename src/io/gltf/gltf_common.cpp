#include <cstring>

#include "io/gltf/gltf_internal.hpp"

namespace keyrig::io::gltf_detail {

namespace {

std::uint32_t read_u32(std::span<const std::byte> bytes, std::size_t offset) {
  // GLB is little-endian; assemble explicitly so the host's byte order does not matter.
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(std::to_integer<std::uint8_t>(bytes[offset + i])) << (8 * i);
  return v;
}

}  // namespace

Result<GlbParts> split_glb(std::span<const std::byte> bytes, const std::string& name) {
  if (bytes.size() < 12)
    return make_error(ErrorCode::Parse,
                      "truncated GLB: " + std::to_string(bytes.size()) +
                          " bytes, the header alone needs 12",
                      name);
  if (read_u32(bytes, 0) != kGlbMagic)
    return make_error(ErrorCode::Parse, "not a GLB file (bad magic)", name);
  const std::uint32_t version = read_u32(bytes, 4);
  if (version != 2)
    return make_error(ErrorCode::Unsupported,
                      "GLB container version " + std::to_string(version) + ", expected 2", name);
  const std::uint32_t length = read_u32(bytes, 8);
  if (length != bytes.size())
    return make_error(ErrorCode::Parse,
                      "GLB header says the file is " + std::to_string(length) + " bytes, but it has " +
                          std::to_string(bytes.size()) +
                          (length > bytes.size() ? " (truncated)" : ""),
                      name);
  if (bytes.size() < 20)
    return make_error(ErrorCode::Parse, "truncated GLB: no JSON chunk header", name);
  const std::uint32_t json_len = read_u32(bytes, 12);
  if (read_u32(bytes, 16) != kChunkJson)
    return make_error(ErrorCode::Parse, "GLB: the first chunk is not JSON", name);
  if (json_len > bytes.size() - 20)
    return make_error(ErrorCode::Parse,
                      "GLB JSON chunk of " + std::to_string(json_len) + " bytes runs past the end",
                      name);
  GlbParts parts;
  parts.json = bytes.subspan(20, json_len);
  std::size_t at = 20 + std::size_t{json_len};
  // The spec pads chunks to 4 bytes; tolerate writers that did not when locating BIN.
  if (bytes.size() - at >= 8) {
    const std::uint32_t bin_len = read_u32(bytes, at);
    const std::uint32_t type = read_u32(bytes, at + 4);
    if (bin_len > bytes.size() - at - 8)
      return make_error(ErrorCode::Parse,
                        "GLB chunk of " + std::to_string(bin_len) + " bytes runs past the end", name);
    if (type == kChunkBin) parts.bin = bytes.subspan(at + 8, bin_len);
  } else if (bytes.size() != at && bytes.size() - at < 8) {
    return make_error(ErrorCode::Parse, "truncated GLB: partial chunk header at the end", name);
  }
  return parts;
}

int json_depth(std::span<const std::byte> text, int stop_at) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (std::byte b : text) {
    const char c = static_cast<char>(b);
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth > deepest) deepest = depth;
      if (deepest > stop_at) return deepest;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

bool is_data_uri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

std::optional<std::string> decode_data_uri(const std::string& uri) {
  if (!is_data_uri(uri)) return std::nullopt;
  const std::size_t comma = uri.find(',');
  if (comma == std::string::npos) return std::nullopt;
  const std::string header = uri.substr(0, comma);
  if (header.size() < 7 || header.compare(header.size() - 7, 7, ";base64") != 0) return std::nullopt;
  std::string payload = uri.substr(comma + 1);
  std::size_t pad = 0;
  for (char c : payload) {
    const bool alpha = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                       c == '+' || c == '/';
    if (c == '=') {
      ++pad;
      continue;
    }
    if (!alpha || pad > 0) return std::nullopt;
  }
  if (pad > 2) return std::nullopt;
  return tinygltf::base64_decode(payload);
}

}  // namespace keyrig::io::gltf_detail
