// Tests of the built-in demo content: the procedural humanoid (skeleton, mesh, GLB) and the
// synthetic MediaPipe clips.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/io/keypoints_io.hpp"
#include "keyrig/keypoints/layouts.hpp"
#include "keyrig/math/rotation.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/skeleton/skeleton.hpp"
#include "keyrig/skin/lbs.hpp"
#include "keyrig/io/file.hpp"
#include "support/data_dir.hpp"
#include "support/gltf_validator.hpp"

using namespace keyrig;
using math::Vec3;

namespace {

using Kind = demo::SyntheticMotion::Kind;

skeleton::Skeleton built_humanoid() {
  Result<skeleton::Skeleton> skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  EXPECT_TRUE(skel.ok()) << (skel.ok() ? "" : skel.error().to_string());
  return skel.ok() ? std::move(skel).value() : skeleton::Skeleton{};
}

Vec3 rest_position(const skeleton::Skeleton& skel, const char* name) {
  const int j = skel.find(name);
  EXPECT_GE(j, 0) << name;
  if (j < 0) return Vec3::Constant(std::nan(""));
  return math::translation_of(skel.rest_world()[static_cast<size_t>(j)]);
}

Vec3 rest_tail(const skeleton::Skeleton& skel, const char* name) {
  const int j = skel.find(name);
  EXPECT_GE(j, 0) << name;
  if (j < 0) return Vec3::Constant(std::nan(""));
  return math::transform_point(skel.rest_world()[static_cast<size_t>(j)], skel.tail_local(j));
}

std::span<const std::byte> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

Vec3 point(const keypoints::KeypointClip& clip, int frame, const char* name) {
  const int i = clip.find(name);
  EXPECT_GE(i, 0) << name;
  return i < 0 ? Vec3::Constant(std::nan("")) : clip.position(frame, i);
}

// Landmark pairs that lie on one rigid segment of the synthetic subject.
const std::vector<std::pair<const char*, const char*>>& rigid_pairs() {
  static const std::vector<std::pair<const char*, const char*>> pairs = {
      {"left_shoulder", "left_elbow"},   {"left_elbow", "left_wrist"},
      {"right_shoulder", "right_elbow"}, {"right_elbow", "right_wrist"},
      {"left_wrist", "left_index"},      {"left_wrist", "left_pinky"},
      {"left_wrist", "left_thumb"},      {"right_wrist", "right_index"},
      {"left_shoulder", "right_shoulder"}, {"left_hip", "right_hip"},
      {"left_hip", "left_knee"},         {"left_knee", "left_ankle"},
      {"right_hip", "right_knee"},       {"right_knee", "right_ankle"},
      {"left_ankle", "left_heel"},       {"left_ankle", "left_foot_index"},
      {"right_ankle", "right_heel"},     {"nose", "left_ear"},
      {"left_ear", "right_ear"},         {"left_eye", "mouth_right"}};
  return pairs;
}

}  // namespace

// ---- Humanoid character ------------------------------------------------------------------

TEST(Demo, HumanoidDescBuildsWithTwentyTwoNamedJoints) {
  const skeleton::SkeletonDesc desc = demo::build_humanoid_desc();
  ASSERT_EQ(desc.joints.size(), 22u);
  const skeleton::Skeleton skel = built_humanoid();
  ASSERT_EQ(skel.joint_count(), 22);
  const std::vector<std::string> expected = {
      "Hips",          "Spine",         "Chest",         "UpperChest",    "Neck",
      "Head",          "LeftShoulder",  "LeftUpperArm",  "LeftLowerArm",  "LeftHand",
      "RightShoulder", "RightUpperArm", "RightLowerArm", "RightHand",     "LeftUpperLeg",
      "LeftLowerLeg",  "LeftFoot",      "LeftToes",      "RightUpperLeg", "RightLowerLeg",
      "RightFoot",     "RightToes"};
  EXPECT_EQ(skel.names(), expected);
  ASSERT_EQ(demo::humanoid_joint_names().size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(demo::humanoid_joint_names()[i], expected[i]);
  EXPECT_EQ(skel.parent(0), -1);
  for (int j = 1; j < skel.joint_count(); ++j) EXPECT_GE(skel.parent(j), 0) << skel.name(j);
  EXPECT_EQ(skel.name(skel.parent(skel.find("LeftUpperArm"))), "LeftShoulder");
  EXPECT_EQ(skel.name(skel.parent(skel.find("RightUpperLeg"))), "Hips");
  EXPECT_EQ(skel.name(skel.parent(skel.find("LeftShoulder"))), "UpperChest");
}

TEST(Demo, HumanoidRestPoseIsUprightTPoseFacingPlusZ) {
  const skeleton::Skeleton skel = built_humanoid();
  ASSERT_EQ(skel.joint_count(), 22);
  const Vec3 hips = rest_position(skel, "Hips");
  const Vec3 head = rest_position(skel, "Head");
  EXPECT_GT(head.y(), hips.y() + 0.4);
  EXPECT_NEAR(head.x(), 0.0, 1e-9);
  // Own left at +X, arms horizontal (T-pose).
  const Vec3 lhand = rest_position(skel, "LeftHand");
  const Vec3 rhand = rest_position(skel, "RightHand");
  EXPECT_GT(lhand.x(), 0.5);
  EXPECT_LT(rhand.x(), -0.5);
  EXPECT_NEAR(lhand.y(), rest_position(skel, "LeftUpperArm").y(), 1e-9);
  EXPECT_NEAR(lhand.x(), -rhand.x(), 1e-9);
  EXPECT_GT(rest_position(skel, "LeftUpperLeg").x(), 0.0);
  // Feet on the floor, toes forward (+Z).
  for (const char* foot : {"LeftFoot", "RightFoot"}) EXPECT_LT(rest_position(skel, foot).y(), 0.1);
  for (const char* toes : {"LeftToes", "RightToes"}) {
    EXPECT_LT(rest_position(skel, toes).y(), 0.05);
    EXPECT_GT(rest_position(skel, toes).z(), 0.05);
    EXPECT_GT(rest_tail(skel, toes).z(), rest_position(skel, toes).z());
  }
  // Height: the top of the head (Head's tail) at 1.70 m.
  EXPECT_NEAR(rest_tail(skel, "Head").y(), demo::kHumanoidHeightM, 0.01);
  // Every bone's tail is where its (single) child starts.
  for (int j = 0; j < skel.joint_count(); ++j)
    if (skel.children(j).size() == 1) {
      const int c = skel.children(j)[0];
      EXPECT_LT((rest_tail(skel, skel.name(j).c_str()) -
                 math::translation_of(skel.rest_world()[static_cast<size_t>(c)]))
                    .norm(),
                1e-9)
          << skel.name(j);
    }
}

TEST(Demo, HumanoidLimbFramesRunAlongLocalPlusYWhileSpineIsIdentity) {
  const skeleton::Skeleton skel = built_humanoid();
  ASSERT_EQ(skel.joint_count(), 22);
  for (const char* name : {"Hips", "Spine", "Chest", "UpperChest", "Neck", "Head"}) {
    const math::Mat3 r = math::linear_of(skel.rest_world()[static_cast<size_t>(skel.find(name))]);
    EXPECT_LT((r - math::Mat3::Identity()).norm(), 1e-12) << name;
  }
  int non_identity_local = 0;
  for (const char* name : {"LeftShoulder", "LeftUpperArm", "LeftLowerArm", "LeftHand",
                           "RightShoulder", "RightLowerArm", "LeftUpperLeg", "RightLowerLeg",
                           "LeftFoot", "RightToes"}) {
    const int j = skel.find(name);
    const Vec3 tail = skel.tail_local(j);
    EXPECT_GT(tail.y(), 0.05) << name;
    EXPECT_NEAR(tail.x(), 0.0, 1e-9) << name;
    EXPECT_NEAR(tail.z(), 0.0, 1e-9) << name;
    if (math::angle_of(skel.rest_local(j).rotation) > 0.1) ++non_identity_local;
  }
  EXPECT_GE(non_identity_local, 4);  // shoulders, upper legs, feet and toes at least
  // Left arm: local +Y is world +X; right arm: world −X.
  const math::Mat3 l = math::linear_of(skel.rest_world()[static_cast<size_t>(skel.find("LeftLowerArm"))]);
  const math::Mat3 r = math::linear_of(skel.rest_world()[static_cast<size_t>(skel.find("RightLowerArm"))]);
  EXPECT_NEAR(l.col(1).x(), 1.0, 1e-12);
  EXPECT_NEAR(r.col(1).x(), -1.0, 1e-12);
  EXPECT_NEAR(l.determinant(), 1.0, 1e-12);
}

TEST(Demo, HumanoidMeshIsSmallSkinnedAndFacesFront) {
  const skeleton::Skeleton skel = built_humanoid();
  ASSERT_EQ(skel.joint_count(), 22);
  const skin::SkinnedMesh mesh = demo::build_humanoid_mesh();
  const size_t n = mesh.positions.size();
  EXPECT_GE(n, 300u);
  EXPECT_LE(n, 3000u);
  ASSERT_EQ(mesh.normals.size(), n);
  ASSERT_EQ(mesh.joints.size(), n);
  ASSERT_EQ(mesh.weights.size(), n);
  ASSERT_EQ(mesh.indices.size() % 3, 0u);
  for (std::uint32_t i : mesh.indices) ASSERT_LT(i, n);
  float min_y = 1e9f, max_y = -1e9f, max_z = -1e9f, y_at_max_z = 0.0f;  // max_z above the legs
  int blended = 0;
  std::vector<int> used(22, 0);
  for (size_t v = 0; v < n; ++v) {
    float sum = 0.0f;
    int influences = 0;
    for (int k = 0; k < 4; ++k) {
      const float w = mesh.weights[v][static_cast<size_t>(k)];
      EXPECT_GE(w, 0.0f);
      sum += w;
      ASSERT_LT(mesh.joints[v][static_cast<size_t>(k)], 22);
      if (w > 0.0f) {
        ++influences;
        used[mesh.joints[v][static_cast<size_t>(k)]] = 1;
      }
    }
    EXPECT_NEAR(sum, 1.0f, 1e-6f);
    if (influences > 1) ++blended;
    EXPECT_NEAR(mesh.normals[v].norm(), 1.0f, 1e-5f);
    min_y = std::min(min_y, mesh.positions[v].y());
    max_y = std::max(max_y, mesh.positions[v].y());
    if (mesh.positions[v].y() > 1.0f && mesh.positions[v].z() > max_z) {
      max_z = mesh.positions[v].z();
      y_at_max_z = mesh.positions[v].y();
    }
  }
  EXPECT_GT(blended, static_cast<int>(n / 5));  // smooth weights near joints
  for (int j = 0; j < 22; ++j) EXPECT_TRUE(used[static_cast<size_t>(j)]) << skel.name(j);
  EXPECT_NEAR(min_y, 0.0f, 0.005f);
  EXPECT_NEAR(max_y - min_y, 1.70f, 0.01f);
  // Above the legs, the most forward point is the nose tip at head height: front is obvious.
  EXPECT_GT(max_z, 0.13f);
  EXPECT_GT(y_at_max_z, 1.55f);
  EXPECT_LT(y_at_max_z, 1.65f);

  // Skinning with the rest pose reproduces the bind positions: inverse binds match rest world.
  std::vector<math::Mat4f> skin_m(22);
  skin::skinning_matrices(skel, skel.rest_world(), skin_m);
  std::vector<math::Vec3f> skinned(n), skinned_n(n);
  skin::skin_mesh(mesh, skin_m, skinned, skinned_n);
  for (size_t v = 0; v < n; ++v) ASSERT_LT((skinned[v] - mesh.positions[v]).norm(), 1e-5f) << v;
}

TEST(Demo, HumanoidGlbParsesWithTinyGltf) {
  const std::vector<std::byte> glb = demo::build_humanoid_glb();
  ASSERT_GT(glb.size(), 1000u);
  ASSERT_EQ(std::memcmp(glb.data(), "glTF", 4), 0);
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&model, &err, &warn,
                                          reinterpret_cast<const unsigned char*>(glb.data()),
                                          static_cast<unsigned int>(glb.size())))
      << err;
  EXPECT_TRUE(err.empty()) << err;
  ASSERT_EQ(model.skins.size(), 1u);
  ASSERT_EQ(model.skins[0].joints.size(), 22u);
  ASSERT_EQ(model.nodes.size(), 23u);
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.materials.size(), 1u);
  EXPECT_TRUE(model.animations.empty());
  for (int i = 0; i < 22; ++i)
    EXPECT_EQ(model.nodes[static_cast<size_t>(model.skins[0].joints[static_cast<size_t>(i)])].name,
              demo::humanoid_joint_names()[static_cast<size_t>(i)]);
  const tinygltf::Primitive& prim = model.meshes[0].primitives.at(0);
  ASSERT_TRUE(prim.attributes.count("JOINTS_0"));
  ASSERT_TRUE(prim.attributes.count("WEIGHTS_0"));
  ASSERT_TRUE(prim.attributes.count("NORMAL"));
  EXPECT_EQ(model.accessors[static_cast<size_t>(prim.attributes.at("JOINTS_0"))].componentType,
            TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  EXPECT_EQ(model.accessors[static_cast<size_t>(prim.attributes.at("WEIGHTS_0"))].componentType,
            TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_EQ(model.accessors[static_cast<size_t>(model.skins[0].inverseBindMatrices)].count, 22u);
  // Deterministic.
  EXPECT_EQ(demo::build_humanoid_glb(), glb);
}

TEST(Demo, HumanoidGlbPassesKhronosValidator) {
  const std::string glb_path = test::scratch_dir("demo") + "/humanoid.glb";
  ASSERT_TRUE(io::write_file_atomic(glb_path, demo::build_humanoid_glb()));
  const test::ValidatorReport r = test::run_gltf_validator(glb_path);
  ASSERT_TRUE(r.ran) << r.messages;
  EXPECT_EQ(r.errors, 0) << r.messages;
  EXPECT_EQ(r.warnings, 0) << r.messages;
  // What the validator's report info used to be checked for: no animation, a skin, one material.
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const std::vector<std::byte> glb = demo::build_humanoid_glb();
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(glb.data()),
                                          static_cast<unsigned int>(glb.size())))
      << err;
  EXPECT_EQ(model.animations.size(), 0u);
  EXPECT_FALSE(model.skins.empty());
  EXPECT_EQ(model.materials.size(), 1u);
}

TEST(Demo, HumanoidGlbLoadsWithKeyrigReader) {
  const std::vector<std::byte> glb = demo::build_humanoid_glb();
  const Result<io::GltfModel> model = io::load_gltf_from_memory(glb, "demo.glb");
  ASSERT_TRUE(model.ok()) << model.error().to_string();
  const skeleton::Skeleton& skel = model->skeleton;
  ASSERT_EQ(skel.joint_count(), 22);
  const skeleton::Skeleton ref = built_humanoid();
  ASSERT_EQ(ref.joint_count(), 22);
  for (int j = 0; j < 22; ++j) {
    const int k = skel.find(ref.name(j));
    ASSERT_GE(k, 0) << ref.name(j);
    EXPECT_LT((math::translation_of(skel.rest_world()[static_cast<size_t>(k)]) -
               math::translation_of(ref.rest_world()[static_cast<size_t>(j)]))
                  .norm(),
              1e-6)
        << ref.name(j);
  }
  ASSERT_FALSE(model->meshes.empty());
  for (const skin::SkinnedMesh& mesh : model->meshes) {
    ASSERT_FALSE(mesh.weights.empty());
    for (const std::array<float, 4>& w : mesh.weights)
      ASSERT_NEAR(w[0] + w[1] + w[2] + w[3], 1.0f, 1e-5f);
  }
}

// ---- Synthetic MediaPipe clips -----------------------------------------------------------

TEST(Demo, SyntheticClipHas33NamedPointsPerFrame) {
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({});
  EXPECT_EQ(clip.layout, "mediapipe33");
  EXPECT_EQ(clip.names, keypoints::layout_name_strings(keypoints::Layout::MediaPipe33));
  ASSERT_EQ(clip.point_count(), 33);
  EXPECT_EQ(clip.source, "<demo>");
  EXPECT_EQ(clip.fps, 30.0);
  ASSERT_EQ(clip.frame_count(), 121);  // 4 s at 30 fps, both ends included
  EXPECT_EQ(clip.positions.size(), 121u * 33u);
  EXPECT_EQ(clip.confidence.size(), 121u * 33u);
  for (int f = 0; f < clip.frame_count(); ++f) EXPECT_DOUBLE_EQ(clip.times_s[static_cast<size_t>(f)], f / 30.0);
  for (const Vec3& p : clip.positions) ASSERT_TRUE(p.allFinite());

  const keypoints::KeypointClip other =
      demo::synthesize_mediapipe_clip({.kind = Kind::RaiseLeftArm, .duration_s = 2.0, .fps = 10.0});
  EXPECT_EQ(other.frame_count(), 21);
  EXPECT_DOUBLE_EQ(other.times_s.back(), 2.0);
}

TEST(Demo, SyntheticClipBoneLengthsAreConstant) {
  for (Kind kind : {Kind::RaiseLeftArm, Kind::RaiseRightArm, Kind::Demo}) {
    const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.kind = kind});
    ASSERT_GT(clip.frame_count(), 10);
    const auto& pairs = rigid_pairs();
    for (const auto& [a, b] : pairs) {
      const double l0 = (point(clip, 0, a) - point(clip, 0, b)).norm();
      EXPECT_GT(l0, 0.01) << a << "-" << b;
      for (int f = 1; f < clip.frame_count(); ++f)
        ASSERT_NEAR((point(clip, f, a) - point(clip, f, b)).norm(), l0, 1e-9)
            << a << "-" << b << " frame " << f << " kind " << static_cast<int>(kind);
    }
  }
  // Guard: the check above is not vacuous; a non-rigid pair does change in the Demo motion.
  const keypoints::KeypointClip demo_clip = demo::synthesize_mediapipe_clip({});
  const double d0 = (point(demo_clip, 0, "left_shoulder") - point(demo_clip, 0, "left_wrist")).norm();
  const double d1 = (point(demo_clip, 45, "left_shoulder") - point(demo_clip, 45, "left_wrist")).norm();
  EXPECT_GT(std::abs(d1 - d0), 0.05);
}

TEST(Demo, SubjectProportionsDifferFromCharacter) {
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.kind = Kind::RaiseLeftArm});
  const skeleton::Skeleton skel = built_humanoid();
  ASSERT_EQ(skel.joint_count(), 22);
  const double subject_upper_arm = (point(clip, 0, "left_shoulder") - point(clip, 0, "left_elbow")).norm();
  const double char_upper_arm =
      (rest_position(skel, "LeftLowerArm") - rest_position(skel, "LeftUpperArm")).norm();
  EXPECT_GT(std::abs(subject_upper_arm - char_upper_arm), 0.01);
  const double subject_shoulders =
      (point(clip, 0, "left_shoulder") - point(clip, 0, "right_shoulder")).norm();
  const double char_shoulders =
      (rest_position(skel, "LeftUpperArm") - rest_position(skel, "RightUpperArm")).norm();
  EXPECT_GT(std::abs(subject_shoulders - char_shoulders), 0.01);
}

TEST(Demo, LeftLandmarksAreAtPlusXAtFrameZero) {
  for (Kind kind : {Kind::RaiseLeftArm, Kind::RaiseRightArm, Kind::Demo}) {
    const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.kind = kind});
    int checked = 0;
    for (int i = 0; i < clip.point_count(); ++i) {
      const std::string& name = clip.names[static_cast<size_t>(i)];
      if (name.rfind("left_", 0) == 0 || name == "mouth_left") {
        EXPECT_GT(clip.position(0, i).x(), 0.0) << name;
        ++checked;
      }
      if (name.rfind("right_", 0) == 0 || name == "mouth_right") {
        EXPECT_LT(clip.position(0, i).x(), 0.0) << name;
        ++checked;
      }
    }
    EXPECT_EQ(checked, 32);  // every landmark but the nose
    // Facing +Z: the nose is in front of the ears; feet on the floor.
    EXPECT_GT(point(clip, 0, "nose").z(), point(clip, 0, "left_ear").z() + 0.05);
    EXPECT_NEAR(point(clip, 0, "left_heel").y(), 0.0, 1e-12);
    EXPECT_NEAR(point(clip, 0, "right_foot_index").y(), 0.0, 1e-12);
    EXPECT_GT(point(clip, 0, "left_foot_index").z(), point(clip, 0, "left_heel").z());
    const double top = point(clip, 0, "left_eye").y();
    EXPECT_GT(top, 1.5);
    EXPECT_LT(top, 1.75);
  }
}

TEST(Demo, RaiseLeftArmEndsWithLeftWristAboveHead) {
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.kind = Kind::RaiseLeftArm});
  const int last = clip.frame_count() - 1;
  // Starts with both hands down beside the hips.
  const double hip_y0 = point(clip, 0, "left_hip").y();
  EXPECT_LT(point(clip, 0, "left_wrist").y(), hip_y0);
  EXPECT_LT(point(clip, 0, "right_wrist").y(), hip_y0);
  EXPECT_GT(point(clip, 0, "left_wrist").x(), point(clip, 0, "left_hip").x());
  // Ends with the left wrist well above the nose, still on the left side.
  EXPECT_GT(point(clip, last, "left_wrist").y(), point(clip, last, "nose").y() + 0.15);
  EXPECT_GT(point(clip, last, "left_wrist").x(), 0.0);
  // The right arm stays down all the time, and the wrist rises monotonically.
  double prev = -1.0;
  for (int f = 0; f <= last; ++f) {
    EXPECT_LT(point(clip, f, "right_wrist").y(), point(clip, f, "right_hip").y()) << f;
    const double y = point(clip, f, "left_wrist").y();
    EXPECT_GE(y, prev - 1e-12) << f;
    prev = y;
  }
  for (float c : clip.confidence) ASSERT_EQ(c, 1.0f);
}

TEST(Demo, RaiseRightArmMirrorsRaiseLeftArm) {
  const keypoints::KeypointClip l = demo::synthesize_mediapipe_clip({.kind = Kind::RaiseLeftArm});
  const keypoints::KeypointClip r = demo::synthesize_mediapipe_clip({.kind = Kind::RaiseRightArm});
  ASSERT_EQ(l.frame_count(), r.frame_count());
  const int last = r.frame_count() - 1;
  EXPECT_GT(point(r, last, "right_wrist").y(), point(r, last, "nose").y() + 0.15);
  EXPECT_LT(point(r, last, "right_wrist").x(), 0.0);
  EXPECT_LT(point(r, last, "left_wrist").y(), point(r, last, "left_hip").y());
  // Exact mirror in x with left/right names swapped.
  for (int f = 0; f <= last; f += 10)
    for (int i = 0; i < 33; ++i) {
      std::string name = l.names[static_cast<size_t>(i)];
      std::string mirrored = name;
      if (name.rfind("left_", 0) == 0) mirrored = "right_" + name.substr(5);
      if (name.rfind("right_", 0) == 0) mirrored = "left_" + name.substr(6);
      if (name == "mouth_left") mirrored = "mouth_right";
      if (name == "mouth_right") mirrored = "mouth_left";
      const Vec3 a = l.position(f, i);
      const Vec3 b = point(r, f, mirrored.c_str());
      EXPECT_LT((a - Vec3(-b.x(), b.y(), b.z())).norm(), 1e-12) << name << " frame " << f;
    }
}

TEST(Demo, DemoMotionBendsKneesForwardAndKeepsFeetPlanted) {
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({});
  double lowest_hip = 1e9, highest_wrist = -1e9;
  int squat_frame = 0;
  for (int f = 0; f < clip.frame_count(); ++f) {
    for (const char* side : {"left", "right"}) {
      const std::string s = side;
      const Vec3 hip = point(clip, f, (s + "_hip").c_str());
      const Vec3 knee = point(clip, f, (s + "_knee").c_str());
      const Vec3 ankle = point(clip, f, (s + "_ankle").c_str());
      EXPECT_GT(knee.z(), 0.5 * (hip.z() + ankle.z())) << "knee bends backward, frame " << f;
      EXPECT_LT((ankle - point(clip, 0, (s + "_ankle").c_str())).norm(), 1e-12);
      EXPECT_NEAR(point(clip, f, (s + "_heel").c_str()).y(), 0.0, 1e-12);
    }
    const double hip_y = point(clip, f, "left_hip").y();
    if (hip_y < lowest_hip) {
      lowest_hip = hip_y;
      squat_frame = f;
    }
    highest_wrist = std::max(highest_wrist, point(clip, f, "left_wrist").y() - point(clip, f, "nose").y());
    // Elbows bend the right way: the forearm never folds past the upper arm's line backward.
    const Vec3 sh = point(clip, f, "left_shoulder");
    const Vec3 el = point(clip, f, "left_elbow");
    const Vec3 wr = point(clip, f, "left_wrist");
    const double cos_elbow = (sh - el).normalized().dot((wr - el).normalized());
    EXPECT_LT(cos_elbow, 0.55) << "elbow flexed far more than 120 degrees at frame " << f;
  }
  // Elbows bend the right way: while waving the forearm points up; while squatting the right
  // forearm swings forward of the elbow (anterior flexion).
  EXPECT_GT(point(clip, 45, "left_wrist").y(), point(clip, 45, "left_elbow").y() + 0.15);
  EXPECT_GT(point(clip, squat_frame, "right_wrist").z(),
            point(clip, squat_frame, "right_elbow").z() + 0.02);
  EXPECT_LT(lowest_hip, point(clip, 0, "left_hip").y() - 0.05);  // a visible squat
  EXPECT_GT(squat_frame, 60);
  EXPECT_GT(highest_wrist, 0.0);  // the waving hand goes above the nose
  // Head turn: the nose moves toward +X (the subject's left, where it waves) at some point.
  double max_nose_x = -1e9;
  for (int f = 0; f < clip.frame_count(); ++f) max_nose_x = std::max(max_nose_x, point(clip, f, "nose").x());
  EXPECT_GT(max_nose_x, 0.03);
}

TEST(Demo, DemoMotionLowersRightWristConfidenceForAFewFrames) {
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({});
  const int wrist = clip.find("right_wrist");
  int low = 0;
  for (int f = 0; f < clip.frame_count(); ++f)
    for (int i = 0; i < clip.point_count(); ++i) {
      const float c = clip.conf(f, i);
      if (i == wrist && c < 1.0f) {
        EXPECT_FLOAT_EQ(c, 0.3f);
        EXPECT_GE(clip.times_s[static_cast<size_t>(f)], 1.5 - 1e-9);
        EXPECT_LT(clip.times_s[static_cast<size_t>(f)], 1.8);
        ++low;
      } else {
        EXPECT_EQ(c, 1.0f) << clip.names[static_cast<size_t>(i)] << " frame " << f;
      }
    }
  EXPECT_EQ(low, 9);  // t = 1.5 .. 1.7667 s at 30 fps
}

TEST(Demo, SyntheticMotionValidateRejectsEachBadField) {
  EXPECT_TRUE(demo::SyntheticMotion{}.validate().ok());
  const std::vector<std::pair<demo::SyntheticMotion, std::string>> bad = {
      {{.duration_s = 0.0}, "duration_s"},
      {{.duration_s = -1.0}, "duration_s"},
      {{.duration_s = std::nan("")}, "duration_s"},
      {{.fps = 0.0}, "fps"},
      {{.fps = INFINITY}, "fps"},
      {{.subject_height_m = 0.1}, "subject_height_m"},
      {{.subject_height_m = 5.0}, "subject_height_m"},
      {{.kind = static_cast<Kind>(42)}, "kind"},
  };
  for (const auto& [motion, field] : bad) {
    const Status s = motion.validate();
    ASSERT_FALSE(s.ok()) << field;
    EXPECT_EQ(s.error().code, ErrorCode::InvalidArgument);
    EXPECT_EQ(s.error().where, field);
  }
}

TEST(Demo, SubjectHeightScalesTheClip) {
  const keypoints::KeypointClip a = demo::synthesize_mediapipe_clip({.subject_height_m = 1.75});
  const keypoints::KeypointClip b = demo::synthesize_mediapipe_clip({.subject_height_m = 1.50});
  for (int f = 0; f < a.frame_count(); f += 7)
    for (int i = 0; i < 33; ++i)
      ASSERT_LT((b.position(f, i) - (1.50 / 1.75) * a.position(f, i)).norm(), 1e-12);
}

// ---- MediaPipe JSON ----------------------------------------------------------------------

TEST(Demo, MediaPipeJsonUsesMediaPipeAxes) {
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({.kind = Kind::RaiseLeftArm});
  const std::string text = demo::to_mediapipe_world_json(clip);
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  ASSERT_FALSE(doc.is_discarded());
  EXPECT_EQ(doc.at("fps").get<double>(), 30.0);
  const nlohmann::json& frames = doc.at("frames");
  ASSERT_EQ(frames.size(), static_cast<size_t>(clip.frame_count()));
  for (const nlohmann::json& frame : frames) {
    ASSERT_EQ(frame.size(), 33u);
    for (const nlohmann::json& p : frame) {
      ASSERT_TRUE(p.at("x").is_number());
      ASSERT_TRUE(p.at("y").is_number());
      ASSERT_TRUE(p.at("z").is_number());
      ASSERT_TRUE(p.at("visibility").is_number());
    }
    // Origin at the hip midpoint; up is −y; the nose is toward the camera (−z).
    EXPECT_NEAR(frame[23]["x"].get<double>() + frame[24]["x"].get<double>(), 0.0, 1e-12);
    EXPECT_NEAR(frame[23]["y"].get<double>() + frame[24]["y"].get<double>(), 0.0, 1e-12);
    EXPECT_LT(frame[0]["y"].get<double>(), -0.3);
    EXPECT_LT(frame[0]["z"].get<double>(), 0.0);
    EXPECT_GT(frame[29]["y"].get<double>(), 0.5);  // heels below the hips: +y
    EXPECT_GT(frame[11]["x"].get<double>(), 0.0);  // left shoulder: image right
  }
  // Exact mapping on one point.
  const Vec3 mid = 0.5 * (clip.position(5, 23) + clip.position(5, 24));
  const Vec3 p = clip.position(5, 15) - mid;
  EXPECT_DOUBLE_EQ(frames[5][15]["x"].get<double>(), p.x());
  EXPECT_DOUBLE_EQ(frames[5][15]["y"].get<double>(), -p.y());
  EXPECT_DOUBLE_EQ(frames[5][15]["z"].get<double>(), -p.z());
}

TEST(Demo, MediaPipeJsonRoundTripsThroughKeypointReader) {
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip({});
  const std::string text = demo::to_mediapipe_world_json(clip);
  io::KeypointReadOptions options;
  options.format = io::KeypointFormat::MediaPipeJson;
  const Result<keypoints::KeypointClip> back =
      io::read_keypoints_from_memory(as_bytes(text), "demo_mediapipe.json", options);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  ASSERT_EQ(back->point_count(), 33);
  ASSERT_EQ(back->frame_count(), clip.frame_count());
  EXPECT_EQ(back->names, clip.names);
  EXPECT_DOUBLE_EQ(back->fps, 30.0);
  // MediaPipe world landmarks are hip-relative per frame, so the absolute translation is lost;
  // the reader (documented) raises the clip so that its lowest confident foot point is at y = 0.
  double lowest_foot = 1e9;
  for (int f = 0; f < back->frame_count(); ++f)
    for (const char* n : {"left_heel", "right_heel", "left_foot_index", "right_foot_index",
                          "left_ankle", "right_ankle"})
      lowest_foot = std::min(lowest_foot, point(*back, f, n).y());
  EXPECT_NEAR(lowest_foot, 0.0, 1e-9);
  // Shapes are identical frame by frame: hip-relative positions match exactly (up to printing).
  for (int f = 0; f < clip.frame_count(); ++f) {
    const Vec3 mid = 0.5 * (clip.position(f, 23) + clip.position(f, 24));
    const Vec3 mid_back = 0.5 * (back->position(f, 23) + back->position(f, 24));
    for (int i = 0; i < 33; ++i) {
      ASSERT_LT(((back->position(f, i) - mid_back) - (clip.position(f, i) - mid)).norm(), 1e-9)
          << clip.names[static_cast<size_t>(i)] << " frame " << f;
      ASSERT_NEAR(back->conf(f, i), clip.conf(f, i), 1e-6f);
    }
  }
  // While the hips stay at the standing height (first frame), the floor shift restores the
  // original absolute height: feet planted at y = 0 in both clips.
  EXPECT_NEAR(back->position(0, clip.find("left_heel")).y(), 0.0, 1e-9);
  EXPECT_NEAR(back->position(0, clip.find("left_hip")).y(), clip.position(0, clip.find("left_hip")).y(),
              1e-9);
}
