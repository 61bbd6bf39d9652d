// glTF writer: the source file's JSON is edited, not regenerated, so everything keyrig does not
// model (materials, images, extensions, extras, other skins and animations) survives unchanged.
// The new animation's data is appended to buffer 0; the output is GLB (buffer 0 as the BIN
// chunk) or .gltf (every buffer as a base64 data: URI).
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <set>

#include "io/gltf/gltf_internal.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"

namespace keyrig::io {

namespace {

using nlohmann::json;
using gltf_detail::is_data_uri;

constexpr int kFloat = 5126;

Status validate_new_animation(const GltfModel& model, const NewAnimation& a) {
  const std::string where = "NewAnimation '" + a.name + "'";
  auto bad = [&](std::string msg) { return make_error(ErrorCode::InvalidArgument, std::move(msg), where); };
  const std::size_t n = a.times_s.size();
  if (n == 0) return bad("times_s is empty, expected at least one key");
  if (a.rotation_joints.empty() && a.translation_joints.empty())
    return bad("no rotation_joints and no translation_joints: a glTF animation needs a channel");
  for (std::size_t i = 0; i < n; ++i) {
    const double t = a.times_s[i];
    if (!std::isfinite(static_cast<float>(t)) || t < 0.0)
      return bad("times_s[" + std::to_string(i) + "] = " + std::to_string(t) +
                 ", expected a time >= 0 that fits a 32-bit float");
    // Strictly increasing also after rounding to float32, as the file stores it.
    if (i > 0 && !(static_cast<float>(t) > static_cast<float>(a.times_s[i - 1])))
      return bad("times_s is not strictly increasing (as float32) at index " + std::to_string(i));
  }
  const int jc = model.skeleton.joint_count();
  auto check_joints = [&](const std::vector<int>& joints, const char* what) -> Status {
    std::set<int> seen;
    for (int j : joints) {
      if (j < 0 || j >= jc)
        return bad(std::string(what) + " has joint " + std::to_string(j) + ", expected [0, " +
                   std::to_string(jc) + ")");
      if (!seen.insert(j).second) return bad(std::string(what) + " lists joint " + std::to_string(j) + " twice");
      if (model.skeleton.source_index(j) < 0)
        return bad(std::string(what) + ": joint " + std::to_string(j) + " has no glTF node");
    }
    return Ok{};
  };
  KEYRIG_TRY_STATUS(check_joints(a.rotation_joints, "rotation_joints"));
  KEYRIG_TRY_STATUS(check_joints(a.translation_joints, "translation_joints"));
  if (a.rotations.size() != n * a.rotation_joints.size())
    return bad("rotations has " + std::to_string(a.rotations.size()) + " entries, expected " +
               std::to_string(n * a.rotation_joints.size()) + " (frames x rotation_joints)");
  if (a.translations.size() != n * a.translation_joints.size())
    return bad("translations has " + std::to_string(a.translations.size()) + " entries, expected " +
               std::to_string(n * a.translation_joints.size()) + " (frames x translation_joints)");
  for (std::size_t i = 0; i < a.rotations.size(); ++i)
    if (!a.rotations[i].coeffs().allFinite() || !(a.rotations[i].norm() > 1e-9))
      return bad("rotations[" + std::to_string(i) + "] is not finite or has zero length");
  for (std::size_t i = 0; i < a.translations.size(); ++i)
    if (!a.translations[i].cast<float>().allFinite())
      return bad("translations[" + std::to_string(i) + "] does not fit 32-bit floats");
  return Ok{};
}

std::string percent_decode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string encode_data_uri(const std::vector<unsigned char>& bytes, const std::string& mime) {
  return "data:" + mime + ";base64," +
         tinygltf::base64_encode(bytes.data(), static_cast<unsigned int>(bytes.size()));
}

// Bytes behind a buffer/image `uri`: a data: URI is decoded; any other URI is a path relative to
// the source model's file, read from disk.
Result<std::vector<unsigned char>> uri_bytes(const std::string& uri, const GltfModel& model,
                                             const std::string& pointer) {
  const std::string where = model.path + ": " + pointer;
  if (is_data_uri(uri)) {
    std::optional<std::string> d = gltf_detail::decode_data_uri(uri);
    if (!d) return make_error(ErrorCode::Format, "data: URI is not valid base64", where);
    return std::vector<unsigned char>(d->begin(), d->end());
  }
  const std::filesystem::path file =
      std::filesystem::path(model.path).parent_path() / percent_decode(uri);
  Result<std::vector<std::byte>> r = read_file(file.string());
  if (!r)
    return make_error(r.error().code,
                      "external resource '" + uri + "' (" + file.string() + "): " + r.error().message,
                      where);
  std::vector<unsigned char> out(r->size());
  if (!r->empty()) std::memcpy(out.data(), r->data(), r->size());
  return out;
}

std::string image_mime(const json& image, const std::string& uri) {
  if (image.contains("mimeType") && image["mimeType"].is_string()) return image["mimeType"].get<std::string>();
  const std::string ext = file_extension(uri);
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".webp") return "image/webp";
  if (ext == ".ktx2") return "image/ktx2";
  return "application/octet-stream";
}

void append_float(std::vector<unsigned char>& buf, double v) {
  const float f = static_cast<float>(v);
  unsigned char b[4];
  std::memcpy(b, &f, 4);
  buf.insert(buf.end(), b, b + 4);
}

void append_u32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>((v >> (8 * i)) & 0xFFu));
}

Status export_impl(const GltfModel& model, const NewAnimation& anim, const std::string& out_path) {
  const std::string ext = file_extension(out_path);
  if (ext != ".glb" && ext != ".gltf")
    return make_error(ErrorCode::InvalidArgument,
                      "output must end in .glb or .gltf, got '" + ext + "'", out_path);
  KEYRIG_TRY_STATUS(validate_new_animation(model, anim));
  if (model.source.empty())
    return make_error(ErrorCode::InvalidArgument, "model has no source bytes (not loaded by load_gltf?)",
                      model.path);

  std::span<const std::byte> json_bytes = model.source;
  std::optional<std::span<const std::byte>> bin;
  if (gltf_detail::is_glb(model.source)) {
    Result<gltf_detail::GlbParts> parts = gltf_detail::split_glb(model.source, model.path);
    if (!parts) return parts.error();
    json_bytes = parts->json;
    bin = parts->bin;
  }
  // Writers may pad the JSON chunk with NULs; nlohmann accepts only whitespace.
  while (!json_bytes.empty() && json_bytes.back() == std::byte{0}) json_bytes = json_bytes.first(json_bytes.size() - 1);
  const auto* jb = reinterpret_cast<const char*>(json_bytes.data());
  json doc = json::parse(jb, jb + json_bytes.size(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded() || !doc.is_object())
    return make_error(ErrorCode::Parse, "source JSON does not parse as an object", model.path);

  // Buffer 0 receives the new data.
  if (!doc.contains("buffers") || !doc["buffers"].is_array()) doc["buffers"] = json::array();
  json& buffers = doc["buffers"];
  if (buffers.empty()) buffers.push_back(json{{"byteLength", 0}});
  std::vector<unsigned char> buf0;
  {
    json& b0 = buffers[0];
    if (!b0.is_object()) return make_error(ErrorCode::Format, "buffer is not an object", model.path + ": /buffers/0");
    std::size_t declared = 0;
    if (b0.contains("byteLength") && b0["byteLength"].is_number_unsigned())
      declared = b0["byteLength"].get<std::size_t>();
    if (b0.contains("uri") && b0["uri"].is_string()) {
      Result<std::vector<unsigned char>> d = uri_bytes(b0["uri"].get<std::string>(), model, "/buffers/0");
      if (!d) return d.error();
      buf0 = std::move(*d);
    } else if (bin) {
      buf0.resize(bin->size());
      if (!bin->empty()) std::memcpy(buf0.data(), bin->data(), bin->size());
    } else if (declared > 0) {
      return make_error(ErrorCode::Format, "buffer 0 has no uri and there is no GLB BIN chunk",
                        model.path + ": /buffers/0");
    }
    if (buf0.size() < declared)
      return make_error(ErrorCode::Format,
                        "buffer 0 has " + std::to_string(buf0.size()) + " bytes, byteLength says " +
                            std::to_string(declared),
                        model.path + ": /buffers/0");
    buf0.resize(declared);  // drop GLB chunk padding
    while (buf0.size() % 4 != 0) buf0.push_back(0);
  }

  if (!doc.contains("bufferViews") || !doc["bufferViews"].is_array()) doc["bufferViews"] = json::array();
  if (!doc.contains("accessors") || !doc["accessors"].is_array()) doc["accessors"] = json::array();
  if (!doc.contains("animations") || !doc["animations"].is_array()) doc["animations"] = json::array();
  json& views = doc["bufferViews"];
  json& accessors = doc["accessors"];

  // One bufferView + accessor per block of floats; returns the accessor index.
  auto add_block = [&](const std::vector<double>& values, const char* type, std::size_t count,
                       bool with_min_max) {
    const std::size_t offset = buf0.size();
    for (double v : values) append_float(buf0, v);
    views.push_back(json{{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * 4}});
    json acc{{"bufferView", views.size() - 1}, {"componentType", kFloat}, {"count", count}, {"type", type}};
    if (with_min_max) {
      // The exact float32 values, so the validator's min/max check matches the data.
      acc["min"] = json::array({static_cast<double>(static_cast<float>(values.front()))});
      acc["max"] = json::array({static_cast<double>(static_cast<float>(values.back()))});
    }
    accessors.push_back(std::move(acc));
    return accessors.size() - 1;
  };

  const std::size_t n = anim.times_s.size();
  // Room for every float appended below at once (a long clip's buffer is tens of megabytes).
  buf0.reserve(buf0.size() + 4 * (n + 4 * anim.rotations.size() + 3 * anim.translations.size()));
  const std::size_t input = add_block(anim.times_s, "SCALAR", n, true);
  json samplers = json::array(), channels = json::array();
  const std::size_t nr = anim.rotation_joints.size(), nt = anim.translation_joints.size();
  for (std::size_t k = 0; k < nr; ++k) {
    std::vector<double> v;
    v.reserve(4 * n);
    for (std::size_t f = 0; f < n; ++f) {
      const math::Quat q = anim.rotations[f * nr + k].normalized();
      v.insert(v.end(), {q.x(), q.y(), q.z(), q.w()});
    }
    const std::size_t out = add_block(v, "VEC4", n, false);
    samplers.push_back(json{{"input", input}, {"output", out}, {"interpolation", "LINEAR"}});
    channels.push_back(json{{"sampler", samplers.size() - 1},
                            {"target", {{"node", model.skeleton.source_index(anim.rotation_joints[k])},
                                        {"path", "rotation"}}}});
  }
  for (std::size_t k = 0; k < nt; ++k) {
    std::vector<double> v;
    v.reserve(3 * n);
    for (std::size_t f = 0; f < n; ++f) {
      const math::Vec3& t = anim.translations[f * nt + k];
      v.insert(v.end(), {t.x(), t.y(), t.z()});
    }
    const std::size_t out = add_block(v, "VEC3", n, false);
    samplers.push_back(json{{"input", input}, {"output", out}, {"interpolation", "LINEAR"}});
    channels.push_back(json{{"sampler", samplers.size() - 1},
                            {"target", {{"node", model.skeleton.source_index(anim.translation_joints[k])},
                                        {"path", "translation"}}}});
  }
  doc["animations"].push_back(json{{"name", anim.name}, {"channels", channels}, {"samplers", samplers}});

  // Other buffers and images: external URIs are embedded so the output stands alone.
  for (std::size_t i = 1; i < buffers.size(); ++i) {
    if (!buffers[i].is_object() || !buffers[i].contains("uri") || !buffers[i]["uri"].is_string()) continue;
    const std::string uri = buffers[i]["uri"].get<std::string>();
    if (is_data_uri(uri)) continue;
    Result<std::vector<unsigned char>> d = uri_bytes(uri, model, "/buffers/" + std::to_string(i));
    if (!d) return d.error();
    buffers[i]["uri"] = encode_data_uri(*d, "application/octet-stream");
  }
  if (doc.contains("images") && doc["images"].is_array()) {
    json& images = doc["images"];
    for (std::size_t i = 0; i < images.size(); ++i) {
      if (!images[i].is_object() || !images[i].contains("uri") || !images[i]["uri"].is_string()) continue;
      const std::string uri = images[i]["uri"].get<std::string>();
      if (is_data_uri(uri)) continue;
      Result<std::vector<unsigned char>> d = uri_bytes(uri, model, "/images/" + std::to_string(i));
      if (!d) return d.error();
      images[i]["uri"] = encode_data_uri(*d, image_mime(images[i], uri));
    }
  }

  buffers[0]["byteLength"] = buf0.size();
  const bool glb_out = ext == ".glb";
  if (glb_out) buffers[0].erase("uri");
  else buffers[0]["uri"] = encode_data_uri(buf0, "application/octet-stream");

  std::string text = doc.dump(-1, ' ', false, json::error_handler_t::replace);
  if (!glb_out) return write_file_atomic(out_path, text);

  while (text.size() % 4 != 0) text.push_back(' ');
  std::vector<unsigned char> bin_chunk = std::move(buf0);
  while (bin_chunk.size() % 4 != 0) bin_chunk.push_back(0);
  const std::size_t total = 12 + 8 + text.size() + 8 + bin_chunk.size();
  if (total > 0xFFFFFFFFu)
    return make_error(ErrorCode::Limit, "GLB output would exceed 4 GiB", out_path);
  std::vector<unsigned char> out;
  out.reserve(total);
  append_u32(out, gltf_detail::kGlbMagic);
  append_u32(out, 2);
  append_u32(out, static_cast<std::uint32_t>(total));
  append_u32(out, static_cast<std::uint32_t>(text.size()));
  append_u32(out, gltf_detail::kChunkJson);
  out.insert(out.end(), text.begin(), text.end());
  append_u32(out, static_cast<std::uint32_t>(bin_chunk.size()));
  append_u32(out, gltf_detail::kChunkBin);
  out.insert(out.end(), bin_chunk.begin(), bin_chunk.end());
  return write_file_atomic(out_path, std::as_bytes(std::span<const unsigned char>(out)));
}

}  // namespace

Status export_gltf_with_animation(const GltfModel& model, const NewAnimation& anim,
                                  const std::string& out_path) {
  try {
    return export_impl(model, anim, out_path);
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::Limit, "out of memory while exporting", out_path);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::Format, std::string("cannot edit the source JSON: ") + e.what(), out_path);
  } catch (...) {
    return make_error(ErrorCode::Format, "cannot edit the source JSON", out_path);
  }
}

}  // namespace keyrig::io
