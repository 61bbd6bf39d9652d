// glTF 2.0 reader: tinygltf parses, then every index/range/number is checked here (tinygltf 2.7
// leaves most of that to the caller), then the skin becomes a keyrig Skeleton, its meshes
// SkinnedMeshes and its animations keyrig Animations.
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <unordered_map>

#include "io/gltf/gltf_internal.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"

namespace keyrig::io {

namespace {

using gltf_detail::is_glb;

std::string at(const std::string& name, const std::string& pointer) { return name + ": " + pointer; }
std::string idx(const char* array, std::size_t i) { return std::string("/") + array + "/" + std::to_string(i); }
std::string str(std::size_t v) { return std::to_string(v); }

int component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;  // INT and DOUBLE are not glTF 2.0 accessor component types
  }
}

int component_count(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// ---- structural validation (before any data is read) -------------------------------------

Status check_buffer_views(const tinygltf::Model& m, const std::string& name) {
  for (std::size_t b = 0; b < m.buffers.size(); ++b)
    if (m.buffers[b].data.empty())
      return make_error(ErrorCode::Format, "buffer has no data (missing or empty uri?)",
                        at(name, idx("buffers", b)));
  for (std::size_t i = 0; i < m.bufferViews.size(); ++i) {
    const tinygltf::BufferView& bv = m.bufferViews[i];
    const std::string where = at(name, idx("bufferViews", i));
    if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= m.buffers.size())
      return make_error(ErrorCode::Format,
                        "buffer index " + std::to_string(bv.buffer) + " out of range [0, " +
                            str(m.buffers.size()) + ")",
                        where);
    const std::size_t size = m.buffers[static_cast<std::size_t>(bv.buffer)].data.size();
    if (bv.byteOffset > size || bv.byteLength > size - bv.byteOffset)
      return make_error(ErrorCode::Format,
                        "byteOffset " + str(bv.byteOffset) + " + byteLength " + str(bv.byteLength) +
                            " exceeds the buffer's " + str(size) + " bytes",
                        where);
    if (bv.byteStride != 0 && (bv.byteStride < 4 || bv.byteStride > 252 || bv.byteStride % 4 != 0))
      return make_error(ErrorCode::Format,
                        "byteStride " + str(bv.byteStride) + " is not a multiple of 4 in [4, 252]",
                        where);
  }
  return Ok{};
}

Status check_accessors(const tinygltf::Model& m, const std::string& name, const Limits& limits) {
  for (std::size_t i = 0; i < m.accessors.size(); ++i) {
    const tinygltf::Accessor& a = m.accessors[i];
    const std::string where = at(name, idx("accessors", i));
    const int cs = component_size(a.componentType);
    const int nc = component_count(a.type);
    if (cs == 0)
      return make_error(ErrorCode::Format, "invalid componentType " + std::to_string(a.componentType),
                        where);
    if (nc == 0) return make_error(ErrorCode::Format, "invalid accessor type", where);
    if (a.count == 0) return make_error(ErrorCode::Format, "count is 0, expected at least 1", where);
    if (a.bufferView < 0) {
      // All zeros (or sparse-only): no bytes to range-check, but reading would allocate.
      if (a.count > limits.max_file_bytes / (static_cast<std::size_t>(cs) * static_cast<std::size_t>(nc)))
        return make_error(ErrorCode::Limit,
                          "accessor without bufferView has " + str(a.count) + " elements, more than " +
                              "max_file_bytes allows",
                          where);
      continue;
    }
    if (static_cast<std::size_t>(a.bufferView) >= m.bufferViews.size())
      return make_error(ErrorCode::Format,
                        "bufferView index " + std::to_string(a.bufferView) + " out of range [0, " +
                            str(m.bufferViews.size()) + ")",
                        where);
    const tinygltf::BufferView& bv = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
    const std::size_t elem = static_cast<std::size_t>(cs) * static_cast<std::size_t>(nc);
    const std::size_t stride = bv.byteStride != 0 ? bv.byteStride : elem;
    if (stride < elem)
      return make_error(ErrorCode::Format,
                        "byteStride " + str(stride) + " is smaller than the element size " + str(elem),
                        where);
    // offset + (count - 1) * stride + elem <= byteLength, without overflow.
    const std::size_t len = bv.byteLength;
    bool fits = a.byteOffset <= len && elem <= len - a.byteOffset;
    if (fits) fits = (a.count - 1) <= (len - a.byteOffset - elem) / stride;
    if (!fits)
      return make_error(ErrorCode::Format,
                        "accessor of " + str(a.count) + " elements (" + str(elem) + " bytes, stride " +
                            str(stride) + ", byteOffset " + str(a.byteOffset) +
                            ") does not fit in bufferView " + std::to_string(a.bufferView) + " of " +
                            str(len) + " bytes",
                        where);
  }
  return Ok{};
}

bool index_ok(int i, std::size_t n) { return i >= 0 && static_cast<std::size_t>(i) < n; }

// Parent of each node (-1 for roots). Rejects out-of-range children, nodes with two parents
// and cycles, so walking up from any node terminates.
Result<std::vector<int>> node_parents(const tinygltf::Model& m, const std::string& name) {
  const std::size_t n = m.nodes.size();
  std::vector<int> parent(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const tinygltf::Node& node = m.nodes[i];
    for (std::size_t c = 0; c < node.children.size(); ++c) {
      const int child = node.children[c];
      const std::string where = at(name, idx("nodes", i) + "/children/" + str(c));
      if (!index_ok(child, n))
        return make_error(ErrorCode::Format,
                          "node index " + std::to_string(child) + " out of range [0, " + str(n) + ")",
                          where);
      if (parent[static_cast<std::size_t>(child)] != -1 || static_cast<std::size_t>(child) == i)
        return make_error(ErrorCode::Format,
                          "node " + std::to_string(child) + " has more than one parent", where);
      parent[static_cast<std::size_t>(child)] = static_cast<int>(i);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t steps = 0;
    for (int p = parent[i]; p >= 0; p = parent[static_cast<std::size_t>(p)])
      if (++steps > n)
        return make_error(ErrorCode::Format, "node hierarchy has a cycle", at(name, idx("nodes", i)));
  }
  return parent;
}

Status check_nodes(const tinygltf::Model& m, const std::string& name) {
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const tinygltf::Node& node = m.nodes[i];
    const std::string base = idx("nodes", i);
    auto bad_size = [&](const char* field, std::size_t got, std::size_t want) {
      return make_error(ErrorCode::Format,
                        std::string(field) + " has " + str(got) + " numbers, expected " + str(want),
                        at(name, base + "/" + field));
    };
    if (!node.translation.empty() && node.translation.size() != 3)
      return bad_size("translation", node.translation.size(), 3);
    if (!node.rotation.empty() && node.rotation.size() != 4)
      return bad_size("rotation", node.rotation.size(), 4);
    if (!node.scale.empty() && node.scale.size() != 3) return bad_size("scale", node.scale.size(), 3);
    if (!node.matrix.empty() && node.matrix.size() != 16)
      return bad_size("matrix", node.matrix.size(), 16);
    const std::pair<const char*, const std::vector<double>*> fields[] = {
        {"translation", &node.translation},
        {"rotation", &node.rotation},
        {"scale", &node.scale},
        {"matrix", &node.matrix}};
    for (const auto& [field, values] : fields)
      if (!all_finite(*values))
        return make_error(ErrorCode::Format, std::string(field) + " has a NaN or infinite number",
                          at(name, base + "/" + field));
    if (node.mesh != -1 && !index_ok(node.mesh, m.meshes.size()))
      return make_error(ErrorCode::Format, "mesh index " + std::to_string(node.mesh) + " out of range",
                        at(name, base + "/mesh"));
    if (node.skin != -1 && !index_ok(node.skin, m.skins.size()))
      return make_error(ErrorCode::Format, "skin index " + std::to_string(node.skin) + " out of range",
                        at(name, base + "/skin"));
  }
  for (std::size_t s = 0; s < m.scenes.size(); ++s)
    for (std::size_t k = 0; k < m.scenes[s].nodes.size(); ++k)
      if (!index_ok(m.scenes[s].nodes[k], m.nodes.size()))
        return make_error(ErrorCode::Format,
                          "node index " + std::to_string(m.scenes[s].nodes[k]) + " out of range",
                          at(name, idx("scenes", s) + "/nodes/" + str(k)));
  return Ok{};
}

Status check_meshes_and_animations(const tinygltf::Model& m, const std::string& name) {
  for (std::size_t i = 0; i < m.meshes.size(); ++i)
    for (std::size_t p = 0; p < m.meshes[i].primitives.size(); ++p) {
      const tinygltf::Primitive& prim = m.meshes[i].primitives[p];
      const std::string base = idx("meshes", i) + "/primitives/" + str(p);
      for (const auto& [attr, acc] : prim.attributes)
        if (!index_ok(acc, m.accessors.size()))
          return make_error(ErrorCode::Format, "accessor index " + std::to_string(acc) + " out of range",
                            at(name, base + "/attributes/" + attr));
      if (prim.indices != -1 && !index_ok(prim.indices, m.accessors.size()))
        return make_error(ErrorCode::Format,
                          "accessor index " + std::to_string(prim.indices) + " out of range",
                          at(name, base + "/indices"));
    }
  for (std::size_t i = 0; i < m.animations.size(); ++i) {
    const tinygltf::Animation& a = m.animations[i];
    for (std::size_t s = 0; s < a.samplers.size(); ++s) {
      const std::string base = idx("animations", i) + "/samplers/" + str(s);
      if (!index_ok(a.samplers[s].input, m.accessors.size()))
        return make_error(ErrorCode::Format, "input accessor index out of range", at(name, base + "/input"));
      if (!index_ok(a.samplers[s].output, m.accessors.size()))
        return make_error(ErrorCode::Format, "output accessor index out of range",
                          at(name, base + "/output"));
    }
    for (std::size_t c = 0; c < a.channels.size(); ++c) {
      const std::string base = idx("animations", i) + "/channels/" + str(c);
      if (!index_ok(a.channels[c].sampler, a.samplers.size()))
        return make_error(ErrorCode::Format, "sampler index out of range", at(name, base + "/sampler"));
      if (a.channels[c].target_node != -1 && !index_ok(a.channels[c].target_node, m.nodes.size()))
        return make_error(ErrorCode::Format, "target node index out of range",
                          at(name, base + "/target/node"));
    }
  }
  return Ok{};
}

// ---- accessor reading --------------------------------------------------------------------

struct AccessorData {
  std::size_t count = 0;
  int components = 0;
  std::vector<double> values;  // count * components
};

double read_component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(static_cast<double>(v) / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      std::uint8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? static_cast<double>(v) / 255.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(static_cast<double>(v) / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? static_cast<double>(v) / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? static_cast<double>(v) / 4294967295.0 : v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// Reads accessor `index` (already range-checked by check_accessors) after checking its type and
// component type against the allowed ones. Integer components are converted as glTF says for
// normalized accessors, else kept as integers.
Result<AccessorData> read_accessor(const tinygltf::Model& m, int index, const std::string& name,
                                   std::initializer_list<int> types,
                                   std::initializer_list<int> component_types, bool finite = true) {
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(index)];
  const std::string where = at(name, idx("accessors", static_cast<std::size_t>(index)));
  if (std::find(types.begin(), types.end(), a.type) == types.end())
    return make_error(ErrorCode::Format, "unexpected accessor type (" + std::to_string(a.type) + ")",
                      where);
  if (std::find(component_types.begin(), component_types.end(), a.componentType) ==
      component_types.end())
    return make_error(ErrorCode::Format,
                      "unexpected componentType " + std::to_string(a.componentType), where);
  if (a.sparse.isSparse)
    return make_error(ErrorCode::Unsupported, "sparse accessors are not supported here", where);
  AccessorData out;
  out.count = a.count;
  out.components = component_count(a.type);
  const std::size_t nc = static_cast<std::size_t>(out.components);
  out.values.assign(a.count * nc, 0.0);
  if (a.bufferView < 0) return out;
  const tinygltf::BufferView& bv = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  const std::size_t cs = static_cast<std::size_t>(component_size(a.componentType));
  const std::size_t stride = bv.byteStride != 0 ? bv.byteStride : cs * nc;
  const unsigned char* base =
      m.buffers[static_cast<std::size_t>(bv.buffer)].data.data() + bv.byteOffset + a.byteOffset;
  for (std::size_t e = 0; e < a.count; ++e)
    for (std::size_t c = 0; c < nc; ++c)
      out.values[e * nc + c] = read_component(base + e * stride + c * cs, a.componentType, a.normalized);
  if (finite)
    for (std::size_t k = 0; k < out.values.size(); ++k)
      if (!std::isfinite(out.values[k]))
        return make_error(ErrorCode::Format,
                          "element " + str(k / nc) + " has a NaN or infinite number", where);
  return out;
}

// ---- node transforms ---------------------------------------------------------------------

math::Mat4 node_matrix(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) return math::mat4_from_column_major(std::span<const double, 16>(node.matrix.data(), 16));
  math::Transform t;
  if (node.translation.size() == 3)
    t.translation = math::Vec3(node.translation[0], node.translation[1], node.translation[2]);
  if (node.rotation.size() == 4)
    t.rotation = math::quat_from_xyzw(node.rotation[0], node.rotation[1], node.rotation[2],
                                      node.rotation[3]).normalized();
  if (node.scale.size() == 3) t.scale = math::Vec3(node.scale[0], node.scale[1], node.scale[2]);
  return t.to_matrix();
}

// A joint node's local transform as TRS. `matrix` is decomposed; projective rows, mirroring,
// shear and non-uniform scale are rejected (keyrig joints are rotation + uniform scale).
Result<math::Transform> joint_transform(const tinygltf::Node& node, const std::string& where) {
  math::Transform t;
  if (node.matrix.size() != 16) {
    if (node.translation.size() == 3)
      t.translation = math::Vec3(node.translation[0], node.translation[1], node.translation[2]);
    if (node.rotation.size() == 4)
      t.rotation = math::quat_from_xyzw(node.rotation[0], node.rotation[1], node.rotation[2],
                                        node.rotation[3]);
    if (node.scale.size() == 3) t.scale = math::Vec3(node.scale[0], node.scale[1], node.scale[2]);
    return t;
  }
  const math::Mat4 m = math::mat4_from_column_major(std::span<const double, 16>(node.matrix.data(), 16));
  const std::string mw = where + "/matrix";
  if (std::abs(m(3, 0)) > 1e-6 || std::abs(m(3, 1)) > 1e-6 || std::abs(m(3, 2)) > 1e-6 ||
      std::abs(m(3, 3) - 1.0) > 1e-6)
    return make_error(ErrorCode::Format, "matrix is not affine (last row is not 0 0 0 1)", mw);
  const math::Mat3 lin = math::linear_of(m);
  const math::Vec3 s(lin.col(0).norm(), lin.col(1).norm(), lin.col(2).norm());
  if (!(s.minCoeff() > 1e-12))
    return make_error(ErrorCode::Unsupported, "matrix is degenerate (zero scale)", mw);
  if (lin.determinant() < 0)
    return make_error(ErrorCode::Unsupported, "matrix mirrors (negative determinant); joints must be rotations", mw);
  if (std::abs(s.x() - s.y()) > 1e-4 * s.x() || std::abs(s.x() - s.z()) > 1e-4 * s.x())
    return make_error(ErrorCode::Unsupported,
                      "matrix has non-uniform scale (" + std::to_string(s.x()) + ", " +
                          std::to_string(s.y()) + ", " + std::to_string(s.z()) +
                          "); keyrig needs uniform joint scale",
                      mw);
  const math::Mat3 r = lin / s.x();
  const math::Mat3 gram = r.transpose() * r;
  if ((gram - math::Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-4)
    return make_error(ErrorCode::Unsupported, "matrix has shear; joints must be rotation + uniform scale",
                      mw);
  t.translation = math::translation_of(m);
  t.rotation = math::rotation_of(m);
  t.scale = s;
  return t;
}

// ---- tinygltf plumbing -------------------------------------------------------------------

bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;  // images are irrelevant to rigging; the exporter copies them from the source
}

bool deny_exists(const std::string&, void*) { return false; }
std::string keep_path(const std::string& p, void*) { return p; }
bool deny_read(std::vector<unsigned char>*, std::string* err, const std::string& p, void*) {
  if (err) *err += "external file '" + p + "' is not read when loading from memory\n";
  return false;
}
bool deny_write(std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; }

std::string first_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

Result<tinygltf::Model> parse_with_tinygltf(std::span<const std::byte> bytes, const std::string& name,
                                            const std::string& base_dir, const Limits& limits) {
  if (bytes.size() > limits.max_file_bytes)
    return make_error(ErrorCode::Limit,
                      "input is " + str(bytes.size()) + " bytes, limit is " + str(limits.max_file_bytes),
                      name);
  if (bytes.size() > std::numeric_limits<unsigned int>::max())
    return make_error(ErrorCode::Limit, "input larger than 4 GiB", name);
  const bool binary = is_glb(bytes);
  std::span<const std::byte> json = bytes;
  if (binary) {
    Result<gltf_detail::GlbParts> parts = gltf_detail::split_glb(bytes, name);
    if (!parts) return parts.error();
    json = parts->json;
  }
  if (gltf_detail::json_depth(json, limits.max_json_depth) > limits.max_json_depth)
    return make_error(ErrorCode::Limit,
                      "JSON nesting deeper than " + std::to_string(limits.max_json_depth), name);

  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skip_image, nullptr);
  if (base_dir.empty())
    loader.SetFsCallbacks(tinygltf::FsCallbacks{&deny_exists, &keep_path, &deny_read, &deny_write, nullptr});
  tinygltf::Model model;
  std::string err, warn;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const auto len = static_cast<unsigned int>(bytes.size());
  const bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, len, base_dir)
                         : loader.LoadASCIIFromString(&model, &err, &warn,
                                                      reinterpret_cast<const char*>(data), len, base_dir);
  if (!ok) {
    err = first_line(err);
    if (err.empty()) err = "tinygltf could not load the file";
    // JSON syntax problems are Parse; everything tinygltf rejects after parsing is Format.
    const bool syntax = err.find("JSON") != std::string::npos || err.find("json") != std::string::npos ||
                        err.find("parse") != std::string::npos;
    return make_error(syntax ? ErrorCode::Parse : ErrorCode::Format, "tinygltf: " + err, name);
  }
  return model;
}

std::string joint_name(const tinygltf::Model& m, int node) {
  const std::string& n = m.nodes[static_cast<std::size_t>(node)].name;
  return n.empty() ? "node_" + std::to_string(node) : n;
}

Result<GltfModel> load_impl(std::span<const std::byte> bytes, const std::string& name,
                            const std::string& base_dir, const GltfLoadOptions& options) {
  Result<tinygltf::Model> parsed = parse_with_tinygltf(bytes, name, base_dir, options.limits);
  if (!parsed) return parsed.error();
  const tinygltf::Model& m = *parsed;

  KEYRIG_TRY_STATUS(check_buffer_views(m, name));
  KEYRIG_TRY_STATUS(check_accessors(m, name, options.limits));
  KEYRIG_TRY_STATUS(check_nodes(m, name));
  KEYRIG_TRY_STATUS(check_meshes_and_animations(m, name));
  Result<std::vector<int>> parents_r = node_parents(m, name);
  if (!parents_r) return parents_r.error();
  const std::vector<int>& node_parent = *parents_r;

  if (m.skins.empty())
    return make_error(ErrorCode::Format, "the file has no skin (nothing to rig)", name);
  if (!index_ok(options.skin, m.skins.size()))
    return make_error(ErrorCode::InvalidArgument,
                      "skin " + std::to_string(options.skin) + " requested, the file has " +
                          str(m.skins.size()) + " skin(s)",
                      name);
  const std::size_t skin_index = static_cast<std::size_t>(options.skin);
  const tinygltf::Skin& skin = m.skins[skin_index];
  const std::string skin_ptr = idx("skins", skin_index);
  const std::size_t joint_count = skin.joints.size();
  if (joint_count == 0) return make_error(ErrorCode::Format, "skin has no joints", at(name, skin_ptr));
  // SkinnedMesh stores joint indices as uint16.
  if (joint_count > static_cast<std::size_t>(std::clamp(options.limits.max_joints, 0, 65536)))
    return make_error(ErrorCode::Limit,
                      "skin has " + str(joint_count) + " joints, limit is " +
                          std::to_string(options.limits.max_joints),
                      at(name, skin_ptr + "/joints"));

  // Skin joint k -> node, and node -> skin joint k.
  std::unordered_map<int, int> joint_of_node;
  for (std::size_t k = 0; k < joint_count; ++k) {
    const int node = skin.joints[k];
    const std::string where = at(name, skin_ptr + "/joints/" + str(k));
    if (!index_ok(node, m.nodes.size()))
      return make_error(ErrorCode::Format,
                        "node index " + std::to_string(node) + " out of range [0, " +
                            str(m.nodes.size()) + ")",
                        where);
    if (!joint_of_node.emplace(node, static_cast<int>(k)).second)
      return make_error(ErrorCode::Format, "node " + std::to_string(node) + " is listed twice", where);
  }

  // Inverse bind matrices.
  std::vector<math::Mat4> ibm(joint_count, math::Mat4::Identity());
  if (skin.inverseBindMatrices != -1) {
    if (!index_ok(skin.inverseBindMatrices, m.accessors.size()))
      return make_error(ErrorCode::Format, "accessor index out of range",
                        at(name, skin_ptr + "/inverseBindMatrices"));
    Result<AccessorData> d = read_accessor(m, skin.inverseBindMatrices, name, {TINYGLTF_TYPE_MAT4},
                                           {TINYGLTF_COMPONENT_TYPE_FLOAT});
    if (!d) return d.error();
    if (d->count != joint_count)
      return make_error(ErrorCode::Format,
                        "inverseBindMatrices has " + str(d->count) + " matrices, expected " +
                            str(joint_count) + " (one per joint)",
                        at(name, idx("accessors", static_cast<std::size_t>(skin.inverseBindMatrices))));
    for (std::size_t k = 0; k < joint_count; ++k)
      ibm[k] = math::mat4_from_column_major(std::span<const double, 16>(d->values.data() + 16 * k, 16));
  }

  // Joint descriptions in skin order.
  skeleton::SkeletonDesc desc;
  desc.where = at(name, skin_ptr);
  desc.joints.resize(joint_count);
  std::unordered_map<std::string, int> name_count;
  for (std::size_t k = 0; k < joint_count; ++k) {
    const int node = skin.joints[k];
    skeleton::JointDesc& j = desc.joints[k];
    j.name = joint_name(m, node);
    if (name_count[j.name]++ > 0) j.name += "_node" + std::to_string(node);  // keep names unique
    j.source_index = node;
    j.joint_from_bind = ibm[k];
    Result<math::Transform> t = joint_transform(m.nodes[static_cast<std::size_t>(node)],
                                                at(name, idx("nodes", static_cast<std::size_t>(node))));
    if (!t) return t.error();
    j.rest_local = *t;
    // Nearest ancestor that is a joint of this skin.
    const int direct = node_parent[static_cast<std::size_t>(node)];
    int p = direct;
    while (p >= 0 && !joint_of_node.count(p)) p = node_parent[static_cast<std::size_t>(p)];
    if (p >= 0) {
      if (p != direct)
        return make_error(ErrorCode::Unsupported,
                          "node " + std::to_string(direct) + " ('" + joint_name(m, direct) +
                              "') lies between joints '" + joint_name(m, p) + "' and '" + j.name +
                              "' but is not a joint of the skin; keyrig needs joint parents to be joints",
                          at(name, skin_ptr + "/joints/" + str(k)));
      j.parent = joint_of_node.at(p);
    } else {
      math::Mat4 world_from_parent = math::Mat4::Identity();
      for (int a = direct; a >= 0; a = node_parent[static_cast<std::size_t>(a)])
        world_from_parent = node_matrix(m.nodes[static_cast<std::size_t>(a)]) * world_from_parent;
      j.world_from_root_parent = world_from_parent;
    }
  }

  // Meshes skinned by this skin (joint indices still in skin order).
  std::vector<skin::SkinnedMesh> meshes;
  for (std::size_t ni = 0; ni < m.nodes.size(); ++ni) {
    const tinygltf::Node& node = m.nodes[ni];
    if (node.skin != static_cast<int>(skin_index) || node.mesh < 0) continue;
    const tinygltf::Mesh& mesh = m.meshes[static_cast<std::size_t>(node.mesh)];
    for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = mesh.primitives[pi];
      const std::string pptr = idx("meshes", static_cast<std::size_t>(node.mesh)) + "/primitives/" + str(pi);
      auto attr = [&](const char* key) {
        auto it = prim.attributes.find(key);
        return it == prim.attributes.end() ? -1 : it->second;
      };
      const int pos_a = attr("POSITION"), jnt_a = attr("JOINTS_0"), wgt_a = attr("WEIGHTS_0"),
                nrm_a = attr("NORMAL");
      if (prim.mode != TINYGLTF_MODE_TRIANGLES || pos_a < 0 || jnt_a < 0 || wgt_a < 0) continue;
      skin::SkinnedMesh sm;
      sm.name = (mesh.name.empty() ? "mesh_" + std::to_string(node.mesh) : mesh.name) +
                (mesh.primitives.size() > 1 ? "_" + str(pi) : "");
      Result<AccessorData> pos = read_accessor(m, pos_a, name, {TINYGLTF_TYPE_VEC3},
                                               {TINYGLTF_COMPONENT_TYPE_FLOAT});
      if (!pos) return pos.error();
      const std::size_t nv = pos->count;
      auto count_error = [&](const char* what, std::size_t got) {
        return make_error(ErrorCode::Format,
                          std::string(what) + " has " + str(got) + " elements, POSITION has " + str(nv),
                          at(name, pptr + "/attributes/" + what));
      };
      Result<AccessorData> jnt = read_accessor(
          m, jnt_a, name, {TINYGLTF_TYPE_VEC4},
          {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
      if (!jnt) return jnt.error();
      if (jnt->count != nv) return count_error("JOINTS_0", jnt->count);
      if (m.accessors[static_cast<std::size_t>(jnt_a)].normalized)
        return make_error(ErrorCode::Format, "JOINTS_0 must not be normalized",
                          at(name, idx("accessors", static_cast<std::size_t>(jnt_a))));
      Result<AccessorData> wgt = read_accessor(
          m, wgt_a, name, {TINYGLTF_TYPE_VEC4},
          {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
           TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
      if (!wgt) return wgt.error();
      if (wgt->count != nv) return count_error("WEIGHTS_0", wgt->count);
      sm.positions.resize(nv);
      sm.joints.resize(nv);
      sm.weights.resize(nv);
      for (std::size_t v = 0; v < nv; ++v) {
        sm.positions[v] = math::Vec3f(static_cast<float>(pos->values[3 * v]),
                                      static_cast<float>(pos->values[3 * v + 1]),
                                      static_cast<float>(pos->values[3 * v + 2]));
        double sum = 0.0;
        for (std::size_t c = 0; c < 4; ++c) {
          const double w = wgt->values[4 * v + c];
          const double jv = jnt->values[4 * v + c];
          if (w < 0.0)
            return make_error(ErrorCode::Format,
                              "vertex " + str(v) + " has a negative weight " + std::to_string(w),
                              at(name, idx("accessors", static_cast<std::size_t>(wgt_a))));
          if (jv >= static_cast<double>(joint_count))
            return make_error(ErrorCode::Format,
                              "vertex " + str(v) + " refers to joint " +
                                  std::to_string(static_cast<long long>(jv)) + ", the skin has " +
                                  str(joint_count) + " joints (accessor " + std::to_string(jnt_a) + ")",
                              at(name, pptr + "/attributes/JOINTS_0"));
          sm.joints[v][c] = static_cast<std::uint16_t>(jv);
          sum += w;
        }
        if (!(sum > 1e-12))
          return make_error(ErrorCode::Format,
                            "vertex " + str(v) + " has all-zero skin weights",
                            at(name, idx("accessors", static_cast<std::size_t>(wgt_a))));
        for (std::size_t c = 0; c < 4; ++c)
          sm.weights[v][c] = static_cast<float>(wgt->values[4 * v + c] / sum);
      }
      if (nrm_a >= 0) {
        Result<AccessorData> nrm = read_accessor(m, nrm_a, name, {TINYGLTF_TYPE_VEC3},
                                                 {TINYGLTF_COMPONENT_TYPE_FLOAT});
        if (!nrm) return nrm.error();
        if (nrm->count != nv) return count_error("NORMAL", nrm->count);
        sm.normals.resize(nv);
        for (std::size_t v = 0; v < nv; ++v)
          sm.normals[v] = math::Vec3f(static_cast<float>(nrm->values[3 * v]),
                                      static_cast<float>(nrm->values[3 * v + 1]),
                                      static_cast<float>(nrm->values[3 * v + 2]));
      }
      if (prim.indices >= 0) {
        Result<AccessorData> ind = read_accessor(
            m, prim.indices, name, {TINYGLTF_TYPE_SCALAR},
            {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
             TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
        if (!ind) return ind.error();
        if (ind->count % 3 != 0)
          return make_error(ErrorCode::Format,
                            "TRIANGLES index count " + str(ind->count) + " is not a multiple of 3",
                            at(name, pptr + "/indices"));
        sm.indices.resize(ind->count);
        for (std::size_t i = 0; i < ind->count; ++i) {
          if (ind->values[i] >= static_cast<double>(nv))
            return make_error(ErrorCode::Format,
                              "index " + str(i) + " is " +
                                  std::to_string(static_cast<long long>(ind->values[i])) +
                                  ", the primitive has " + str(nv) + " vertices",
                              at(name, pptr + "/indices"));
          sm.indices[i] = static_cast<std::uint32_t>(ind->values[i]);
        }
      }
      meshes.push_back(std::move(sm));
    }
  }

  // Leaf tails from the skin: centroid of the vertices each leaf joint dominates.
  {
    std::vector<bool> has_child(joint_count, false);
    for (const auto& j : desc.joints)
      if (j.parent >= 0) has_child[static_cast<std::size_t>(j.parent)] = true;
    std::vector<math::Vec3> sum(joint_count, math::Vec3::Zero());
    std::vector<std::size_t> count(joint_count, 0);
    for (const auto& sm : meshes)
      for (std::size_t v = 0; v < sm.positions.size(); ++v) {
        std::size_t best = 0;
        for (std::size_t c = 1; c < 4; ++c)
          if (sm.weights[v][c] > sm.weights[v][best]) best = c;
        const std::size_t k = sm.joints[v][best];
        sum[k] += sm.positions[v].cast<double>();
        ++count[k];
      }
    for (std::size_t k = 0; k < joint_count; ++k) {
      if (has_child[k] || count[k] < 3) continue;
      const math::Vec3 centroid_bind = sum[k] / static_cast<double>(count[k]);
      const math::Vec3 tail = math::transform_point(ibm[k], centroid_bind);
      if (tail.allFinite() && tail.norm() >= 1e-3) desc.joints[k].tail_local = tail;
    }
  }

  Result<skeleton::Skeleton> skel = skeleton::build_skeleton(desc);
  if (!skel) return skel.error();

  std::unordered_map<int, int> skel_of_node;
  for (int j = 0; j < skel->joint_count(); ++j) skel_of_node.emplace(skel->source_index(j), j);
  std::vector<std::uint16_t> skel_of_skin(joint_count);
  for (std::size_t k = 0; k < joint_count; ++k)
    skel_of_skin[k] = static_cast<std::uint16_t>(skel_of_node.at(skin.joints[k]));
  for (auto& sm : meshes)
    for (auto& jv : sm.joints)
      for (auto& j : jv) j = skel_of_skin[j];

  GltfModel out;
  out.path = name;
  out.binary = is_glb(bytes);
  out.skin_index = static_cast<int>(skin_index);
  out.meshes = std::move(meshes);

  // Animations.
  for (std::size_t ai = 0; ai < m.animations.size(); ++ai) {
    const tinygltf::Animation& a = m.animations[ai];
    skeleton::Animation anim;
    anim.name = a.name.empty() ? "animation_" + str(ai) : a.name;
    for (std::size_t ci = 0; ci < a.channels.size(); ++ci) {
      const tinygltf::AnimationChannel& ch = a.channels[ci];
      skeleton::Channel c;
      if (ch.target_path == "translation") c.path = skeleton::ChannelPath::Translation;
      else if (ch.target_path == "rotation") c.path = skeleton::ChannelPath::Rotation;
      else if (ch.target_path == "scale") c.path = skeleton::ChannelPath::Scale;
      else continue;  // "weights" (morph targets) and extension paths do not move joints
      auto node_it = skel_of_node.find(ch.target_node);
      if (ch.target_node < 0 || node_it == skel_of_node.end()) continue;
      c.joint = node_it->second;
      const tinygltf::AnimationSampler& s = a.samplers[static_cast<std::size_t>(ch.sampler)];
      const std::string sptr = idx("animations", ai) + "/samplers/" + std::to_string(ch.sampler);
      if (s.interpolation.empty() || s.interpolation == "LINEAR") c.interpolation = skeleton::Interpolation::Linear;
      else if (s.interpolation == "STEP") c.interpolation = skeleton::Interpolation::Step;
      else if (s.interpolation == "CUBICSPLINE") c.interpolation = skeleton::Interpolation::CubicSpline;
      else
        return make_error(ErrorCode::Format, "unknown interpolation '" + s.interpolation + "'",
                          at(name, sptr + "/interpolation"));
      Result<AccessorData> in = read_accessor(m, s.input, name, {TINYGLTF_TYPE_SCALAR},
                                              {TINYGLTF_COMPONENT_TYPE_FLOAT});
      if (!in) return in.error();
      if (in->count > static_cast<std::size_t>(std::max<std::int64_t>(options.limits.max_frames, 0)))
        return make_error(ErrorCode::Limit,
                          str(in->count) + " keys, limit is " + std::to_string(options.limits.max_frames),
                          at(name, sptr + "/input"));
      for (std::size_t k = 1; k < in->count; ++k)
        if (in->values[k] < in->values[k - 1])
          return make_error(ErrorCode::Format,
                            "key times decrease at key " + str(k) + " (" + std::to_string(in->values[k - 1]) +
                                " then " + std::to_string(in->values[k]) + ")",
                            at(name, idx("accessors", static_cast<std::size_t>(s.input))));
      const bool rot = c.path == skeleton::ChannelPath::Rotation;
      Result<AccessorData> outv =
          rot ? read_accessor(m, s.output, name, {TINYGLTF_TYPE_VEC4},
                              {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT})
              : read_accessor(m, s.output, name, {TINYGLTF_TYPE_VEC3}, {TINYGLTF_COMPONENT_TYPE_FLOAT});
      if (!outv) return outv.error();
      const tinygltf::Accessor& oa = m.accessors[static_cast<std::size_t>(s.output)];
      if (oa.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !oa.normalized)
        return make_error(ErrorCode::Format, "integer rotation output must be normalized",
                          at(name, idx("accessors", static_cast<std::size_t>(s.output))));
      const std::size_t per_key = c.interpolation == skeleton::Interpolation::CubicSpline ? 3 : 1;
      if (outv->count != in->count * per_key)
        return make_error(ErrorCode::Format,
                          "output has " + str(outv->count) + " elements, expected " +
                              str(in->count * per_key) + " for " + str(in->count) + " keys",
                          at(name, sptr + "/output"));
      c.times_s = std::move(in->values);
      c.values = std::move(outv->values);
      anim.channels.push_back(std::move(c));
    }
    out.animation_names.push_back(anim.name);
    out.animations.push_back(std::move(anim));
  }

  out.skeleton = std::move(*skel);
  out.source.assign(bytes.begin(), bytes.end());
  return out;
}

}  // namespace

Result<GltfModel> load_gltf_from_memory(std::span<const std::byte> bytes, const std::string& name,
                                        const GltfLoadOptions& options) {
  try {
    return load_impl(bytes, name, std::string(), options);
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::Limit, "out of memory while loading", name);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::Parse, std::string("parser failure: ") + e.what(), name);
  } catch (...) {
    return make_error(ErrorCode::Parse, "parser failure", name);
  }
}

Result<GltfModel> load_gltf(const std::string& path, const GltfLoadOptions& options) {
  Result<std::vector<std::byte>> bytes = read_file(path, options.limits.max_file_bytes);
  if (!bytes) return bytes.error();
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  try {
    return load_impl(*bytes, path, dir, options);
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::Limit, "out of memory while loading", path);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::Parse, std::string("parser failure: ") + e.what(), path);
  } catch (...) {
    return make_error(ErrorCode::Parse, "parser failure", path);
  }
}

}  // namespace keyrig::io
