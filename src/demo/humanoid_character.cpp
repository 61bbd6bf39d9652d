#include "keyrig/demo/humanoid_character.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>

#include "keyrig/math/conventions.hpp"
#include "keyrig/math/types.hpp"

namespace keyrig::demo {

namespace {

using math::Mat3;
using math::Mat4;
using math::Quat;
using math::Vec3;

enum Joint : int {
  kHips,
  kSpine,
  kChest,
  kUpperChest,
  kNeck,
  kHead,
  kLeftShoulder,
  kLeftUpperArm,
  kLeftLowerArm,
  kLeftHand,
  kRightShoulder,
  kRightUpperArm,
  kRightLowerArm,
  kRightHand,
  kLeftUpperLeg,
  kLeftLowerLeg,
  kLeftFoot,
  kLeftToes,
  kRightUpperLeg,
  kRightLowerLeg,
  kRightFoot,
  kRightToes,
};

constexpr std::array<std::string_view, kHumanoidJointCount> kNames = {
    "Hips",          "Spine",         "Chest",         "UpperChest",    "Neck",
    "Head",          "LeftShoulder",  "LeftUpperArm",  "LeftLowerArm",  "LeftHand",
    "RightShoulder", "RightUpperArm", "RightLowerArm", "RightHand",     "LeftUpperLeg",
    "LeftLowerLeg",  "LeftFoot",      "LeftToes",      "RightUpperLeg", "RightLowerLeg",
    "RightFoot",     "RightToes"};

// How a joint's rest frame is oriented in the world.
enum class Frame {
  World,      // identity (spine, neck, head)
  AlongBone,  // Blender convention: local +Y along the bone, local +Z toward `z_hint`
};

struct JointSpec {
  int parent;
  Vec3 head_world;  // joint origin at rest
  Vec3 tail_world;  // bone end at rest
  Frame frame;
  Vec3 z_hint;
};

// Rest layout in metres (T-pose, facing +Z, left at +X). Mirrored joints differ only in the
// sign of x. Proportions: legs 0.84 m, arms 0.72 m from shoulder to finger tips.
std::array<JointSpec, kHumanoidJointCount> joint_specs() {
  const Vec3 up = Vec3::UnitY();
  const Vec3 fwd = Vec3::UnitZ();
  std::array<JointSpec, kHumanoidJointCount> s{};
  s[kHips] = {-1, {0, 0.95, 0}, {0, 1.05, 0}, Frame::World, fwd};
  s[kSpine] = {kHips, {0, 1.05, 0}, {0, 1.17, 0}, Frame::World, fwd};
  s[kChest] = {kSpine, {0, 1.17, 0}, {0, 1.30, 0}, Frame::World, fwd};
  s[kUpperChest] = {kChest, {0, 1.30, 0}, {0, 1.44, 0}, Frame::World, fwd};
  s[kNeck] = {kUpperChest, {0, 1.44, 0}, {0, 1.53, 0}, Frame::World, fwd};
  s[kHead] = {kNeck, {0, 1.53, 0}, {0, 1.70, 0}, Frame::World, fwd};
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const int o = side == 0 ? 0 : kRightShoulder - kLeftShoulder;
    s[static_cast<size_t>(kLeftShoulder + o)] = {kUpperChest, {sx * 0.04, 1.40, 0},
                                                 {sx * 0.17, 1.40, 0}, Frame::AlongBone, fwd};
    s[static_cast<size_t>(kLeftUpperArm + o)] = {kLeftShoulder + o, {sx * 0.17, 1.40, 0},
                                                 {sx * 0.45, 1.40, 0}, Frame::AlongBone, fwd};
    s[static_cast<size_t>(kLeftLowerArm + o)] = {kLeftUpperArm + o, {sx * 0.45, 1.40, 0},
                                                 {sx * 0.71, 1.40, 0}, Frame::AlongBone, fwd};
    s[static_cast<size_t>(kLeftHand + o)] = {kLeftLowerArm + o, {sx * 0.71, 1.40, 0},
                                             {sx * 0.89, 1.40, 0}, Frame::AlongBone, fwd};
    const int l = side == 0 ? 0 : kRightUpperLeg - kLeftUpperLeg;
    s[static_cast<size_t>(kLeftUpperLeg + l)] = {kHips, {sx * 0.09, 0.92, 0},
                                                 {sx * 0.09, 0.50, 0}, Frame::AlongBone, fwd};
    s[static_cast<size_t>(kLeftLowerLeg + l)] = {kLeftUpperLeg + l, {sx * 0.09, 0.50, 0},
                                                 {sx * 0.09, 0.08, 0}, Frame::AlongBone, fwd};
    s[static_cast<size_t>(kLeftFoot + l)] = {kLeftLowerLeg + l, {sx * 0.09, 0.08, 0},
                                             {sx * 0.09, 0.035, 0.12}, Frame::AlongBone, up};
    s[static_cast<size_t>(kLeftToes + l)] = {kLeftFoot + l, {sx * 0.09, 0.035, 0.12},
                                             {sx * 0.09, 0.035, 0.20}, Frame::AlongBone, up};
  }
  return s;
}

// world_from_joint rotation at rest: columns X = Y × Z, Y = bone direction, Z = hint made
// orthogonal to Y, so the frame is right-handed by construction.
Mat3 world_rotation(const JointSpec& j) {
  if (j.frame == Frame::World) return Mat3::Identity();
  const Vec3 y = (j.tail_world - j.head_world).normalized();
  const Vec3 z = (j.z_hint - j.z_hint.dot(y) * y).normalized();
  const Vec3 x = y.cross(z);
  return math::mat3_from_columns(x, y, z);
}

// One low-poly elliptic cylinder (with end caps) around a bone segment.
struct Part {
  int bone;
  Vec3 a, b;            // axis end points, world = bind space
  double ru_a, rv_a;    // semi-axes at a (along u, along v)
  double ru_b, rv_b;    // semi-axes at b
  Vec3 u_hint;          // direction of the u semi-axis (made orthogonal to the axis)
  int blend_a = -1;     // bone sharing the weights near a, or -1
  int blend_b = -1;     // bone sharing the weights near b, or -1
};

std::vector<Part> body_parts() {
  const std::array<JointSpec, kHumanoidJointCount> s = joint_specs();
  const Vec3 x = Vec3::UnitX();
  const Vec3 y = Vec3::UnitY();
  std::vector<Part> p;
  p.push_back({kHips, {0, 0.84, 0}, {0, 1.05, 0}, 0.16, 0.11, 0.145, 0.10, x, -1, kSpine});
  p.push_back({kSpine, {0, 1.05, 0}, {0, 1.17, 0}, 0.145, 0.10, 0.15, 0.105, x, kHips, kChest});
  p.push_back({kChest, {0, 1.17, 0}, {0, 1.30, 0}, 0.15, 0.105, 0.165, 0.11, x, kSpine,
               kUpperChest});
  p.push_back({kUpperChest, {0, 1.30, 0}, {0, 1.44, 0}, 0.165, 0.11, 0.13, 0.09, x, kChest, -1});
  p.push_back({kNeck, {0, 1.42, 0}, {0, 1.54, 0}, 0.05, 0.05, 0.045, 0.045, x, kUpperChest, kHead});
  p.push_back({kHead, {0, 1.53, 0.01}, {0, 1.70, 0.01}, 0.085, 0.095, 0.08, 0.09, x, kNeck, -1});
  // The nose: a small cone on the +Z side of the head, so front and back are obvious.
  p.push_back({kHead, {0, 1.61, 0.09}, {0, 1.61, 0.14}, 0.022, 0.018, 0.006, 0.005, x, -1, -1});
  for (int side = 0; side < 2; ++side) {
    const int o = side == 0 ? 0 : kRightShoulder - kLeftShoulder;
    const int l = side == 0 ? 0 : kRightUpperLeg - kLeftUpperLeg;
    const auto at = [&](int j) { return s[static_cast<size_t>(j)]; };
    p.push_back({kLeftShoulder + o, at(kLeftShoulder + o).head_world,
                 at(kLeftShoulder + o).tail_world, 0.055, 0.05, 0.055, 0.05, y, kUpperChest,
                 kLeftUpperArm + o});
    p.push_back({kLeftUpperArm + o, at(kLeftUpperArm + o).head_world,
                 at(kLeftUpperArm + o).tail_world, 0.05, 0.05, 0.042, 0.042, y,
                 kLeftShoulder + o, kLeftLowerArm + o});
    p.push_back({kLeftLowerArm + o, at(kLeftLowerArm + o).head_world,
                 at(kLeftLowerArm + o).tail_world, 0.04, 0.04, 0.03, 0.032, y, kLeftUpperArm + o,
                 kLeftHand + o});
    p.push_back({kLeftHand + o, at(kLeftHand + o).head_world, at(kLeftHand + o).tail_world, 0.018,
                 0.04, 0.014, 0.035, y, kLeftLowerArm + o, -1});
    const double sx = side == 0 ? 1.0 : -1.0;
    p.push_back({kLeftUpperLeg + l, {sx * 0.09, 0.93, 0}, at(kLeftUpperLeg + l).tail_world, 0.075,
                 0.075, 0.055, 0.055, x, kHips, kLeftLowerLeg + l});
    p.push_back({kLeftLowerLeg + l, at(kLeftLowerLeg + l).head_world, {sx * 0.09, 0.07, 0}, 0.052,
                 0.052, 0.038, 0.038, x, kLeftUpperLeg + l, kLeftFoot + l});
    // Feet: boxes-ish from behind the heel to the toes, soles on y = 0.
    p.push_back({kLeftFoot + l, {sx * 0.09, 0.04, -0.05}, {sx * 0.09, 0.04, 0.12}, 0.045, 0.04,
                 0.048, 0.035, x, -1, kLeftToes + l});
    p.push_back({kLeftToes + l, {sx * 0.09, 0.035, 0.12}, {sx * 0.09, 0.03, 0.20}, 0.048, 0.035,
                 0.04, 0.03, x, kLeftFoot + l, -1});
  }
  return p;
}

constexpr int kSides = 10;
constexpr std::array<double, 7> kRings = {0.0, 0.1, 0.2, 0.5, 0.8, 0.9, 1.0};
constexpr double kBlendZone = 0.25;  // fraction of a part's length blended with its neighbour

struct Influence {
  std::array<std::uint16_t, 4> joints{};
  std::array<float, 4> weights{};
};

// Weights at axial parameter t: half-and-half at the part's ends, fading linearly to the part's
// own bone over kBlendZone. Neighbouring parts meet with the same 50/50 split, so the skin is
// continuous across a joint. Influences are sorted by weight, unused slots are (0, 0), and the
// last used weight is 1 minus the others in float, so each vertex sums to 1 exactly.
Influence influence_at(const Part& part, double t) {
  const double wa = part.blend_a >= 0 ? 0.5 * std::max(0.0, 1.0 - t / kBlendZone) : 0.0;
  const double wb = part.blend_b >= 0 ? 0.5 * std::max(0.0, 1.0 - (1.0 - t) / kBlendZone) : 0.0;
  std::array<std::pair<double, int>, 3> w = {
      std::pair{1.0 - wa - wb, part.bone}, std::pair{wa, part.blend_a},
      std::pair{wb, part.blend_b}};
  std::sort(w.begin(), w.end(), [](const auto& l, const auto& r) { return l.first > r.first; });
  Influence inf;
  float sum = 0.0f;
  int used = 0;
  for (const auto& [weight, joint] : w)
    if (weight > 1e-9 && joint >= 0) {
      inf.joints[static_cast<size_t>(used)] = static_cast<std::uint16_t>(joint);
      inf.weights[static_cast<size_t>(used)] = static_cast<float>(weight);
      ++used;
    }
  for (int i = 1; i < used; ++i) sum += inf.weights[static_cast<size_t>(i)];
  inf.weights[0] = 1.0f - sum;
  return inf;
}

void add_part(const Part& part, skin::SkinnedMesh& mesh) {
  const Vec3 axis = part.b - part.a;
  const Vec3 d = axis.normalized();
  const Vec3 u = (part.u_hint - part.u_hint.dot(d) * d).normalized();
  const Vec3 v = d.cross(u);
  const auto push = [&](const Vec3& p, const Vec3& n, const Influence& inf) {
    mesh.positions.push_back(p.cast<float>());
    mesh.normals.push_back(n.normalized().cast<float>());
    mesh.joints.push_back(inf.joints);
    mesh.weights.push_back(inf.weights);
    return static_cast<std::uint32_t>(mesh.positions.size() - 1);
  };
  const auto ring_point = [&](double t, int k) {
    const double phi = 2.0 * math::kPi * k / kSides;
    const double ru = part.ru_a + (part.ru_b - part.ru_a) * t;
    const double rv = part.rv_a + (part.rv_b - part.rv_a) * t;
    const Vec3 c = part.a + t * axis;
    const Vec3 p = c + ru * std::cos(phi) * u + rv * std::sin(phi) * v;
    const Vec3 n = (std::cos(phi) / ru) * u + (std::sin(phi) / rv) * v;
    return std::pair{p, n};
  };
  // Side: rings of kSides vertices (smooth normals around, one vertex per ring corner).
  const std::uint32_t side0 = static_cast<std::uint32_t>(mesh.positions.size());
  for (double t : kRings) {
    const Influence inf = influence_at(part, t);
    for (int k = 0; k < kSides; ++k) {
      const auto [p, n] = ring_point(t, k);
      push(p, n, inf);
    }
  }
  const std::uint32_t sides = kSides;
  for (std::uint32_t r = 0; r + 1 < kRings.size(); ++r)
    for (std::uint32_t k = 0; k < sides; ++k) {
      const std::uint32_t a0 = side0 + r * sides + k;
      const std::uint32_t a1 = side0 + r * sides + (k + 1) % sides;
      const std::uint32_t b0 = a0 + sides;
      const std::uint32_t b1 = a1 + sides;
      mesh.indices.insert(mesh.indices.end(), {a0, a1, b0, a1, b1, b0});
    }
  // Caps: flat, with their own vertices so the normals are the axis.
  for (int end = 0; end < 2; ++end) {
    const double t = end == 0 ? 0.0 : 1.0;
    const Vec3 n = end == 0 ? Vec3(-d) : d;
    const Influence inf = influence_at(part, t);
    const std::uint32_t c = push(part.a + t * axis, n, inf);
    for (int k = 0; k < kSides; ++k) push(ring_point(t, k).first, n, inf);
    for (std::uint32_t k = 0; k < sides; ++k) {
      const std::uint32_t r0 = c + 1 + k;
      const std::uint32_t r1 = c + 1 + (k + 1) % sides;
      if (end == 0)
        mesh.indices.insert(mesh.indices.end(), {c, r1, r0});
      else
        mesh.indices.insert(mesh.indices.end(), {c, r0, r1});
    }
  }
}

// ---- GLB writing -------------------------------------------------------------------------

template <class T>
void append_bytes(std::vector<unsigned char>& buf, const T* data, size_t count) {
  const size_t n = sizeof(T) * count;
  const size_t at = buf.size();
  buf.resize(at + n);
  if (n > 0) std::memcpy(buf.data() + at, data, n);
  while (buf.size() % 4 != 0) buf.push_back(0);
}

int add_view(tinygltf::Model& model, size_t offset, size_t length, int target) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = length;
  view.target = target;
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size() - 1);
}

template <class T>
int add_accessor(tinygltf::Model& model, const std::vector<T>& items, size_t components_per_item,
                 int component_type, int type, int target, std::vector<double> min = {},
                 std::vector<double> max = {}) {
  std::vector<unsigned char>& buf = model.buffers[0].data;
  const size_t offset = buf.size();
  append_bytes(buf, items.data(), items.size());
  const int view = add_view(model, offset, sizeof(T) * items.size(), target);
  tinygltf::Accessor acc;
  acc.bufferView = view;
  acc.byteOffset = 0;
  acc.componentType = component_type;
  acc.type = type;
  acc.count = items.size() / components_per_item;
  acc.minValues = std::move(min);
  acc.maxValues = std::move(max);
  model.accessors.push_back(acc);
  return static_cast<int>(model.accessors.size() - 1);
}

}  // namespace

std::span<const std::string_view> humanoid_joint_names() { return kNames; }

skeleton::SkeletonDesc build_humanoid_desc() {
  const std::array<JointSpec, kHumanoidJointCount> specs = joint_specs();
  skeleton::SkeletonDesc desc;
  desc.where = "<demo humanoid>";
  for (int i = 0; i < kHumanoidJointCount; ++i) {
    const JointSpec& s = specs[static_cast<size_t>(i)];
    const Mat3 world_r = world_rotation(s);
    Mat3 parent_r = Mat3::Identity();
    Vec3 parent_t = Vec3::Zero();
    if (s.parent >= 0) {
      parent_r = world_rotation(specs[static_cast<size_t>(s.parent)]);
      parent_t = specs[static_cast<size_t>(s.parent)].head_world;
    }
    skeleton::JointDesc j;
    j.name = std::string(kNames[static_cast<size_t>(i)]);
    j.parent = s.parent;
    // parent_from_joint = inverse(world_from_parent) * world_from_joint (rigid).
    j.rest_local.translation = parent_r.transpose() * (s.head_world - parent_t);
    j.rest_local.rotation = Quat(Mat3(parent_r.transpose() * world_r)).normalized();
    j.tail_local = world_r.transpose() * (s.tail_world - s.head_world);
    j.source_index = i;
    desc.joints.push_back(std::move(j));
  }
  return desc;
}

skin::SkinnedMesh build_humanoid_mesh() {
  skin::SkinnedMesh mesh;
  mesh.name = "Body";
  for (const Part& part : body_parts()) add_part(part, mesh);
  return mesh;
}

std::vector<std::byte> build_humanoid_glb() {
  const skeleton::SkeletonDesc desc = build_humanoid_desc();
  const skin::SkinnedMesh mesh = build_humanoid_mesh();
  assert(mesh.positions.size() < std::numeric_limits<std::uint16_t>::max());

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "keyrig demo humanoid";
  model.buffers.resize(1);

  // Joint nodes: node i = joint i; rest world transforms for the inverse bind matrices.
  std::vector<Mat4> world(desc.joints.size());
  for (size_t i = 0; i < desc.joints.size(); ++i) {
    const skeleton::JointDesc& j = desc.joints[i];
    tinygltf::Node node;
    node.name = j.name;
    node.translation = {j.rest_local.translation.x(), j.rest_local.translation.y(),
                        j.rest_local.translation.z()};
    const std::array<double, 4> q = math::to_xyzw(j.rest_local.rotation);
    node.rotation = {q[0], q[1], q[2], q[3]};
    for (size_t c = 0; c < desc.joints.size(); ++c)
      if (desc.joints[c].parent == static_cast<int>(i)) node.children.push_back(static_cast<int>(c));
    model.nodes.push_back(node);
    const Mat4 parent_from_joint = j.rest_local.to_matrix();
    world[i] = j.parent >= 0 ? Mat4(world[static_cast<size_t>(j.parent)] * parent_from_joint)
                             : parent_from_joint;
  }

  std::vector<float> positions, normals, weights, ibm;
  std::vector<std::uint16_t> joints, indices;
  std::vector<double> pmin(3, std::numeric_limits<double>::max());
  std::vector<double> pmax(3, std::numeric_limits<double>::lowest());
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    for (int c = 0; c < 3; ++c) {
      const float p = mesh.positions[v][c];
      positions.push_back(p);
      normals.push_back(mesh.normals[v][c]);
      pmin[static_cast<size_t>(c)] = std::min(pmin[static_cast<size_t>(c)], double{p});
      pmax[static_cast<size_t>(c)] = std::max(pmax[static_cast<size_t>(c)], double{p});
    }
    for (int k = 0; k < 4; ++k) {
      joints.push_back(mesh.joints[v][static_cast<size_t>(k)]);
      weights.push_back(mesh.weights[v][static_cast<size_t>(k)]);
    }
  }
  for (std::uint32_t i : mesh.indices) indices.push_back(static_cast<std::uint16_t>(i));
  for (const Mat4& w : world) {
    // Rigid inverse, exact up to rounding: [Rᵀ, −Rᵀt].
    Mat4 joint_from_bind = Mat4::Identity();
    joint_from_bind.block<3, 3>(0, 0) = math::linear_of(w).transpose();
    joint_from_bind.block<3, 1>(0, 3) = -(math::linear_of(w).transpose() * math::translation_of(w));
    for (double x : math::to_column_major(joint_from_bind)) ibm.push_back(static_cast<float>(x));
  }

  const int pos_acc = add_accessor(model, positions, 3, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                   TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, pmin, pmax);
  const int nrm_acc = add_accessor(model, normals, 3, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                   TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int jnt_acc = add_accessor(model, joints, 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                   TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int wgt_acc = add_accessor(model, weights, 4, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                   TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int idx_acc = add_accessor(model, indices, 1, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                   TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  const int ibm_acc = add_accessor(model, ibm, 16, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                   TINYGLTF_TYPE_MAT4, /*target: none, not vertex data*/ 0);
  model.buffers[0].name = "demo";

  tinygltf::Material material;
  material.name = "Skin";
  material.pbrMetallicRoughness.baseColorFactor = {0.82, 0.62, 0.48, 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.8;
  model.materials.push_back(material);

  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = pos_acc;
  prim.attributes["NORMAL"] = nrm_acc;
  prim.attributes["JOINTS_0"] = jnt_acc;
  prim.attributes["WEIGHTS_0"] = wgt_acc;
  prim.indices = idx_acc;
  prim.material = 0;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh gmesh;
  gmesh.name = mesh.name;
  gmesh.primitives.push_back(prim);
  model.meshes.push_back(gmesh);

  tinygltf::Skin skin;
  skin.name = "Armature";
  skin.inverseBindMatrices = ibm_acc;
  skin.skeleton = 0;
  for (int i = 0; i < kHumanoidJointCount; ++i) skin.joints.push_back(i);
  model.skins.push_back(skin);

  tinygltf::Node mesh_node;
  mesh_node.name = "Body";
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  model.nodes.push_back(mesh_node);

  tinygltf::Scene scene;
  scene.name = "Demo";
  scene.nodes = {0, static_cast<int>(model.nodes.size() - 1)};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  const bool written = writer.WriteGltfSceneToStream(&model, out, false, true);
  assert(written);
  (void)written;
  const std::string bytes = out.str();
  std::vector<std::byte> result(bytes.size());
  if (!bytes.empty()) std::memcpy(result.data(), bytes.data(), bytes.size());
  return result;
}

}  // namespace keyrig::demo
