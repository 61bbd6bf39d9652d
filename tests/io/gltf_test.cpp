// Tests for io/gltf.hpp: loading the third-party sample models, checking the rig against an
// independent reading of the JSON, skinning, animation sampling, export round trips validated by
// the Khronos glTF-Validator, and malformed fixtures (tests/data/bad/gltf, made by
// make_bad_gltf.py there).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/skeleton/animation.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "keyrig/skin/lbs.hpp"
#include "support/data_dir.hpp"
#include "support/gltf_validator.hpp"

namespace keyrig {
namespace {

namespace fs = std::filesystem;
using io::GltfModel;
using math::Mat4;
using math::Quat;
using math::Vec3;

struct Sample {
  const char* file;
  int joints;
  bool glb;
};
const Sample kSamples[] = {
    {"Fox.glb", 24, true},          {"CesiumMan.glb", 19, true},
    {"RiggedFigure.glb", 19, true}, {"RiggedSimple.gltf", 2, false},
    {"SimpleSkin.gltf", 2, false},  {"robot_quaternius.glb", 43, true},
    {"girl.glb", 23, true},         {"greenman.glb", 12, true},
};

std::string sample_path(const std::string& file) { return test::require_data_file("models/gltf/" + file); }

GltfModel load_or_die(const std::string& path) {
  Result<GltfModel> r = io::load_gltf(path);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().to_string());
  if (!r.ok()) return GltfModel{};
  return std::move(r).value();
}

// The file's JSON, read without tinygltf (GLB JSON chunk or the whole .gltf).
nlohmann::json raw_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.rfind("glTF", 0) == 0) {
    std::uint32_t len = 0;
    std::memcpy(&len, bytes.data() + 12, 4);
    return nlohmann::json::parse(bytes.substr(20, len));
  }
  return nlohmann::json::parse(bytes);
}

// World matrix of every node from the raw JSON (independent of the loader).
std::vector<Mat4> raw_world(const nlohmann::json& j) {
  const auto& nodes = j["nodes"];
  const std::size_t n = nodes.size();
  std::vector<int> parent(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    if (nodes[i].contains("children"))
      for (int c : nodes[i]["children"]) parent[static_cast<std::size_t>(c)] = static_cast<int>(i);
  std::vector<Mat4> local(n, Mat4::Identity());
  for (std::size_t i = 0; i < n; ++i) {
    const auto& node = nodes[i];
    if (node.contains("matrix")) {
      std::array<double, 16> a{};
      for (std::size_t k = 0; k < 16; ++k) a[k] = node["matrix"][k].get<double>();
      local[i] = math::mat4_from_column_major(a);
      continue;
    }
    math::Transform t;
    if (node.contains("translation"))
      t.translation = Vec3(node["translation"][0], node["translation"][1], node["translation"][2]);
    if (node.contains("rotation"))
      t.rotation = math::quat_from_xyzw(node["rotation"][0], node["rotation"][1], node["rotation"][2],
                                        node["rotation"][3]);
    if (node.contains("scale")) t.scale = Vec3(node["scale"][0], node["scale"][1], node["scale"][2]);
    local[i] = t.to_matrix();
  }
  std::vector<Mat4> world(n);
  for (std::size_t i = 0; i < n; ++i) {
    Mat4 w = local[i];
    for (int p = parent[i]; p >= 0; p = parent[static_cast<std::size_t>(p)]) w = local[static_cast<std::size_t>(p)] * w;
    world[i] = w;
  }
  return world;
}

double quat_distance(const Quat& a, const Quat& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

double model_size(const GltfModel& m) {
  Eigen::AlignedBox3f box;
  for (const auto& mesh : m.meshes)
    for (const auto& p : mesh.positions) box.extend(p);
  return box.isEmpty() ? 1.0 : static_cast<double>(box.diagonal().norm());
}

TEST(Gltf, LoadsEverySampleModelWithItsJointCount) {
  int checked = 0;
  for (const Sample& s : kSamples) {
    SCOPED_TRACE(s.file);
    const GltfModel m = load_or_die(sample_path(s.file));
    EXPECT_EQ(m.skeleton.joint_count(), s.joints);
    EXPECT_EQ(m.binary, s.glb);
    EXPECT_FALSE(m.meshes.empty());
    EXPECT_FALSE(m.source.empty());
    EXPECT_EQ(m.animations.size(), m.animation_names.size());
    EXPECT_FALSE(m.animations.empty());
    for (int j = 0; j < m.skeleton.joint_count(); ++j) {
      EXPECT_LT(m.skeleton.parent(j), j);
      EXPECT_GE(m.skeleton.source_index(j), 0);
    }
    for (const auto& mesh : m.meshes) {
      ASSERT_EQ(mesh.joints.size(), mesh.positions.size());
      for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
        float sum = 0;
        for (int k = 0; k < 4; ++k) {
          EXPECT_LT(mesh.joints[v][static_cast<std::size_t>(k)], m.skeleton.joint_count());
          sum += mesh.weights[v][static_cast<std::size_t>(k)];
        }
        EXPECT_NEAR(sum, 1.0f, 1e-5f);
      }
      for (std::uint32_t i : mesh.indices) EXPECT_LT(i, mesh.positions.size());
    }
    ++checked;
  }
  EXPECT_EQ(checked, 8);
}

TEST(Gltf, AnimationNamesFollowFileOrder) {
  const GltfModel fox = load_or_die(sample_path("Fox.glb"));
  EXPECT_EQ(fox.animation_names, (std::vector<std::string>{"Survey", "Walk", "Run"}));
  for (const auto& a : fox.animations) EXPECT_EQ(a.channels.size(), 21u);
  const GltfModel cesium = load_or_die(sample_path("CesiumMan.glb"));
  EXPECT_EQ(cesium.animation_names, (std::vector<std::string>{"animation_0"}));
  ASSERT_EQ(cesium.animations.size(), 1u);
  EXPECT_EQ(cesium.animations[0].channels.size(), 57u);
}

TEST(Gltf, RestWorldMatchesAnIndependentReadingOfTheNodes) {
  int checked = 0;
  for (const Sample& s : kSamples) {
    SCOPED_TRACE(s.file);
    const std::string path = sample_path(s.file);
    const GltfModel m = load_or_die(path);
    const std::vector<Mat4> world = raw_world(raw_json(path));
    for (int j = 0; j < m.skeleton.joint_count(); ++j) {
      const Mat4& expected = world[static_cast<std::size_t>(m.skeleton.source_index(j))];
      EXPECT_LT((m.skeleton.rest_world()[static_cast<std::size_t>(j)] - expected).cwiseAbs().maxCoeff(), 1e-6)
          << m.skeleton.name(j);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 8);
}

TEST(Gltf, CesiumManZUpNodeIsFoldedSoTheHeadIsAboveTheFeet) {
  const GltfModel m = load_or_die(sample_path("CesiumMan.glb"));
  const int head = m.skeleton.find("Skeleton_neck_joint_2");
  const int foot = m.skeleton.find("leg_joint_L_5");
  ASSERT_GE(head, 0);
  ASSERT_GE(foot, 0);
  const int root = 0;
  EXPECT_EQ(m.skeleton.parent(root), -1);
  EXPECT_FALSE(m.skeleton.world_from_root_parent(root).isIdentity(1e-6));
  const Vec3 h = math::translation_of(m.skeleton.rest_world()[static_cast<std::size_t>(head)]);
  const Vec3 f = math::translation_of(m.skeleton.rest_world()[static_cast<std::size_t>(foot)]);
  EXPECT_GT(h.y() - f.y(), 1.0);                       // CesiumMan is about 1.5 m tall
  EXPECT_LT(std::abs(h.z() - f.z()), 0.5 * (h.y() - f.y()));  // mostly vertical, i.e. Y-up
}

TEST(Gltf, VrmWithoutSkinFailsWithAClearError) {
  const std::string path =
      test::require_data_file("models/vrm/VRMC_materials_mtoon_UV_Animation_Test.vrm");
  Result<GltfModel> r = io::load_gltf(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::Format);
  EXPECT_NE(r.error().message.find("no skin"), std::string::npos) << r.error().to_string();
  EXPECT_NE(r.error().where.find(".vrm"), std::string::npos);
}

// How each sample's bind pose relates to its rest pose (node TRS). world_from_bind_j =
// rest_world_j * IBM_j is where joint j puts the bind-space mesh at rest:
//  * Identity: bind == rest, IBM * rest_world == I.
//  * Rigid: the same matrix C for every joint: the rest pose is the bind pose moved as one
//    piece (e.g. by a Z_UP node above the joints that the IBMs do not include).
//  * Other: joints disagree (the bind pose is a different pose).
enum class BindRest { Identity, Rigid, Other };
const std::map<std::string, BindRest> kBindRest = {
    {"Fox.glb", BindRest::Identity},       {"CesiumMan.glb", BindRest::Rigid},
    {"RiggedFigure.glb", BindRest::Rigid}, {"RiggedSimple.gltf", BindRest::Rigid},
    {"SimpleSkin.gltf", BindRest::Rigid},  {"robot_quaternius.glb", BindRest::Identity},
    {"girl.glb", BindRest::Other},         {"greenman.glb", BindRest::Identity},
};

struct BindRestError {
  double identity = 0;  // max |IBM * rest_world - I|
  double spread = 0;    // max |rest_world_j * IBM_j - rest_world_0 * IBM_0|
};

BindRestError bind_rest_error(const GltfModel& m) {
  BindRestError e;
  const Mat4 c0 = m.skeleton.rest_world()[0] * m.skeleton.joint_from_bind(0);
  for (int j = 0; j < m.skeleton.joint_count(); ++j) {
    const Mat4& w = m.skeleton.rest_world()[static_cast<std::size_t>(j)];
    const Mat4 p = m.skeleton.joint_from_bind(j) * w;
    e.identity = std::max(e.identity, (p - Mat4::Identity()).cwiseAbs().maxCoeff());
    const Mat4 c = w * m.skeleton.joint_from_bind(j);
    e.spread = std::max(e.spread, (c - c0).cwiseAbs().maxCoeff());
  }
  return e;
}

TEST(Gltf, InverseBindTimesRestWorldIsIdentityWhereBindEqualsRest) {
  int checked = 0, identity = 0;
  for (const Sample& s : kSamples) {
    SCOPED_TRACE(s.file);
    const GltfModel m = load_or_die(sample_path(s.file));
    const BindRestError e = bind_rest_error(m);
    std::printf("[ bind/rest ] %-22s max|IBM*rest_world - I| = %-9.3g joint spread of rest*IBM = %.3g\n",
                s.file, e.identity, e.spread);
    switch (kBindRest.at(s.file)) {
      case BindRest::Identity:
        EXPECT_LT(e.identity, 1e-4);
        ++identity;
        break;
      case BindRest::Rigid:
        EXPECT_GT(e.identity, 1e-3);
        EXPECT_LT(e.spread, 1e-4);
        break;
      case BindRest::Other:
        EXPECT_GT(e.spread, 1e-3);
        break;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 8);
  EXPECT_EQ(identity, 3);
}

// The skinned rest pose equals C * bind position (C = rest_world_0 * IBM_0, identity when
// bind == rest) for every model whose joints agree on C.

TEST(Gltf, RestPoseSkinningLeavesVerticesAtTheirBindPositions) {
  int checked = 0, rigid = 0;
  for (const Sample& s : kSamples) {
    SCOPED_TRACE(s.file);
    const GltfModel m = load_or_die(sample_path(s.file));
    std::vector<math::Mat4f> skin(static_cast<std::size_t>(m.skeleton.joint_count()));
    skin::skinning_matrices(m.skeleton, m.skeleton.rest_world(), skin);
    const double tol = 1e-4 * model_size(m);
    const Mat4 world_from_bind = m.skeleton.rest_world()[0] * m.skeleton.joint_from_bind(0);
    double worst = 0, worst_rigid = 0;
    for (const auto& mesh : m.meshes) {
      std::vector<math::Vec3f> out(mesh.positions.size()), nout(mesh.normals.size());
      skin::skin_mesh(mesh, skin, out, nout);
      for (std::size_t v = 0; v < out.size(); ++v) {
        worst = std::max(worst, static_cast<double>((out[v] - mesh.positions[v]).norm()));
        const Vec3 moved = math::transform_point(world_from_bind, mesh.positions[v].cast<double>());
        worst_rigid = std::max(worst_rigid, (out[v].cast<double>() - moved).norm());
      }
    }
    std::printf("[ rest skin ] %-22s max vertex offset %.3g (model size %.3g)\n", s.file, worst,
                model_size(m));
    const BindRest kind = kBindRest.at(s.file);
    if (kind == BindRest::Identity) {
      EXPECT_LT(worst, tol);
      ++checked;
    } else {
      EXPECT_GT(worst, tol);  // the check can tell the difference
    }
    if (kind == BindRest::Rigid) {
      EXPECT_LT(worst_rigid, tol);
      ++rigid;
    }
  }
  EXPECT_EQ(checked, 3);
  EXPECT_EQ(rigid, 4);
}

TEST(Gltf, LeafTailsComeFromTheSkinWeights) {
  // SimpleSkin's second joint is a leaf that dominates the upper vertices: its tail is the
  // centroid of those, which lies along +Y of the joint (the strip is vertical).
  const GltfModel m = load_or_die(sample_path("SimpleSkin.gltf"));
  ASSERT_EQ(m.skeleton.joint_count(), 2);
  const Vec3 tail = m.skeleton.tail_local(1);
  EXPECT_GT(tail.y(), 0.1);
  EXPECT_LT(std::abs(tail.z()), 1e-6);
}

TEST(Gltf, FoxWalkSamplesFinitePosesAndHitsKeyValues) {
  const GltfModel m = load_or_die(sample_path("Fox.glb"));
  ASSERT_EQ(m.animations.size(), 3u);
  const skeleton::Animation& walk = m.animations[1];
  ASSERT_EQ(walk.name, "Walk");
  ASSERT_GT(walk.duration_s(), 0.1);
  const skeleton::Pose rest = skeleton::rest_pose(m.skeleton);
  skeleton::Pose pose;
  for (int i = 0; i <= 10; ++i) {
    const double t = walk.duration_s() * i / 10.0;
    skeleton::sample_animation(m.skeleton, walk, t, rest, pose);
    for (const auto& tr : pose.local) {
      EXPECT_TRUE(tr.translation.allFinite());
      EXPECT_TRUE(tr.rotation.coeffs().allFinite());
      EXPECT_NEAR(tr.rotation.norm(), 1.0, 1e-9);
    }
  }
  // A key time reproduces the key's value.
  int rotation_channels = 0;
  for (const auto& c : walk.channels) {
    if (c.path != skeleton::ChannelPath::Rotation || c.times_s.size() < 3) continue;
    const std::size_t k = c.times_s.size() / 2;
    skeleton::sample_animation(m.skeleton, walk, c.times_s[k], rest, pose);
    const Quat key = math::quat_from_xyzw(c.values[4 * k], c.values[4 * k + 1], c.values[4 * k + 2],
                                          c.values[4 * k + 3]).normalized();
    EXPECT_LT(quat_distance(pose.local[static_cast<std::size_t>(c.joint)].rotation, key), 1e-9);
    ++rotation_channels;
  }
  EXPECT_GT(rotation_channels, 10);
}

// ---- export ------------------------------------------------------------------------------

Quat test_rotation(int frame, int k) {
  const Vec3 axis = Vec3(0.3 + 0.1 * k, 0.5, 0.8 - 0.2 * k).normalized();
  return Quat(Eigen::AngleAxisd(0.15 * frame + 0.3 * (k + 1), axis));
}

io::NewAnimation make_animation(const GltfModel& m, const std::string& name) {
  io::NewAnimation a;
  a.name = name;
  a.times_s = {0.0, 0.25, 0.5, 0.75, 1.0};
  const int jc = m.skeleton.joint_count();
  for (int k = 0; k < std::min(3, jc); ++k) a.rotation_joints.push_back(jc - 1 - k);
  a.translation_joints = {0};
  for (std::size_t f = 0; f < a.times_s.size(); ++f) {
    for (std::size_t k = 0; k < a.rotation_joints.size(); ++k)
      a.rotations.push_back(test_rotation(static_cast<int>(f), static_cast<int>(k)));
    const Vec3 root = m.skeleton.rest_local(0).translation;
    a.translations.push_back(root + Vec3(0.1 * static_cast<double>(f), 0.02, -0.05 * static_cast<double>(f)));
  }
  return a;
}

void expect_round_trip(const GltfModel& original, const io::NewAnimation& a, const std::string& out) {
  SCOPED_TRACE(out);
  const GltfModel back = load_or_die(out);
  ASSERT_EQ(back.animations.size(), original.animations.size() + 1);
  ASSERT_EQ(back.animation_names.size(), original.animation_names.size() + 1);
  EXPECT_EQ(back.animation_names.back(), a.name);
  EXPECT_EQ(back.animations.back().name, a.name);
  for (std::size_t i = 0; i < original.animations.size(); ++i) {
    EXPECT_EQ(back.animation_names[i], original.animation_names[i]);
    ASSERT_EQ(back.animations[i].channels.size(), original.animations[i].channels.size());
    for (std::size_t c = 0; c < original.animations[i].channels.size(); ++c) {
      EXPECT_EQ(back.animations[i].channels[c].times_s, original.animations[i].channels[c].times_s);
      EXPECT_EQ(back.animations[i].channels[c].values, original.animations[i].channels[c].values);
    }
  }
  ASSERT_EQ(back.skeleton.joint_count(), original.skeleton.joint_count());
  for (int j = 0; j < back.skeleton.joint_count(); ++j) {
    EXPECT_EQ(back.skeleton.name(j), original.skeleton.name(j));
    EXPECT_EQ(back.skeleton.source_index(j), original.skeleton.source_index(j));
  }
  ASSERT_EQ(back.meshes.size(), original.meshes.size());
  for (std::size_t i = 0; i < back.meshes.size(); ++i) {
    EXPECT_EQ(back.meshes[i].positions, original.meshes[i].positions);
    EXPECT_EQ(back.meshes[i].indices, original.meshes[i].indices);
    EXPECT_EQ(back.meshes[i].joints, original.meshes[i].joints);
  }
  const skeleton::Animation& added = back.animations.back();
  EXPECT_EQ(added.channels.size(), a.rotation_joints.size() + a.translation_joints.size());
  const skeleton::Pose rest = skeleton::rest_pose(back.skeleton);
  skeleton::Pose pose;
  for (std::size_t f = 0; f < a.times_s.size(); ++f) {
    skeleton::sample_animation(back.skeleton, added, a.times_s[f], rest, pose);
    for (std::size_t k = 0; k < a.rotation_joints.size(); ++k) {
      const Quat want = a.rotations[f * a.rotation_joints.size() + k].normalized();
      EXPECT_LT(quat_distance(pose.local[static_cast<std::size_t>(a.rotation_joints[k])].rotation, want), 1e-6)
          << "frame " << f << " joint " << a.rotation_joints[k];
    }
    for (std::size_t k = 0; k < a.translation_joints.size(); ++k) {
      const Vec3 want = a.translations[f * a.translation_joints.size() + k];
      EXPECT_LT((pose.local[static_cast<std::size_t>(a.translation_joints[k])].translation - want).norm(),
                1e-6 * std::max(1.0, want.norm()));
    }
  }
}

void expect_valid(const std::string& path) {
  const test::ValidatorReport r = test::run_gltf_validator(path);
  ASSERT_TRUE(r.ran) << "glTF-Validator did not run (node and " KEYRIG_SOURCE_DIR
                        "/node_modules/gltf-validator are required): "
                     << r.messages;
  EXPECT_EQ(r.errors, 0) << path << "\n" << r.messages;
  std::printf("[ validator ] %s: %d errors, %d warnings\n", fs::path(path).filename().c_str(), r.errors,
              r.warnings);
}

TEST(Gltf, ValidatorHarnessRunsAndReportsErrors) {
  const std::string good = test::fixture("../../fuzz/corpus/gltf/minimal_skin.gltf");
  const test::ValidatorReport ok = test::run_gltf_validator(good);
  ASSERT_TRUE(ok.ran) << ok.messages;
  EXPECT_EQ(ok.errors, 0) << ok.messages;
  const test::ValidatorReport bad = test::run_gltf_validator(test::fixture("bad/gltf/accessor_out_of_range.gltf"));
  ASSERT_TRUE(bad.ran) << bad.messages;
  EXPECT_GT(bad.errors, 0);
}

TEST(Gltf, ExportFoxRoundTripKeepsTheModelAndAddsTheAnimation) {
  const GltfModel fox = load_or_die(sample_path("Fox.glb"));
  const io::NewAnimation a = make_animation(fox, "keyrig_test");
  // Pick named joints to be sure of non-trivial, non-root rotations.
  io::NewAnimation named = a;
  named.rotation_joints = {fox.skeleton.find("b_Spine01_02"), fox.skeleton.find("b_Neck_04"),
                           fox.skeleton.find("b_Tail01_012")};
  for (int j : named.rotation_joints) ASSERT_GE(j, 0);
  named.translation_joints = {fox.skeleton.find("b_Root_00")};
  ASSERT_GE(named.translation_joints[0], 0);
  const std::string dir = test::scratch_dir("gltf_export_fox");
  for (const char* ext : {".glb", ".gltf"}) {
    const std::string out = dir + "/fox_out" + ext;
    const Status st = io::export_gltf_with_animation(fox, named, out);
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    expect_round_trip(fox, named, out);
    expect_valid(out);
  }
  // Images, materials and textures survive unchanged in the JSON.
  const nlohmann::json before = raw_json(sample_path("Fox.glb"));
  const nlohmann::json after = raw_json(dir + "/fox_out.glb");
  for (const char* key : {"materials", "textures", "images", "skins", "meshes", "nodes", "scenes", "asset"})
    EXPECT_EQ(after.value(key, nlohmann::json()), before.value(key, nlohmann::json())) << key;
  EXPECT_EQ(after["animations"].size(), before["animations"].size() + 1);
  for (std::size_t i = 0; i < before["animations"].size(); ++i)
    EXPECT_EQ(after["animations"][i], before["animations"][i]);
}

TEST(Gltf, ExportGltfInputsAsGltfAndGlb) {
  const std::string dir = test::scratch_dir("gltf_export_text");
  int checked = 0;
  for (const char* file : {"SimpleSkin.gltf", "RiggedSimple.gltf"}) {
    const GltfModel m = load_or_die(sample_path(file));
    const io::NewAnimation a = make_animation(m, std::string("anim_") + file);
    for (const char* ext : {".gltf", ".glb"}) {
      const std::string out = dir + "/" + io::file_stem(file) + "_out" + ext;
      const Status st = io::export_gltf_with_animation(m, a, out);
      ASSERT_TRUE(st.ok()) << st.error().to_string();
      expect_round_trip(m, a, out);
      expect_valid(out);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 4);
}

TEST(Gltf, ExportOfEverySampleModelPassesTheValidator) {
  const std::string dir = test::scratch_dir("gltf_export_all");
  int checked = 0;
  for (const Sample& s : kSamples) {
    SCOPED_TRACE(s.file);
    const GltfModel m = load_or_die(sample_path(s.file));
    const io::NewAnimation a = make_animation(m, "keyrig");
    const std::string out = dir + "/" + io::file_stem(s.file) + (s.glb ? ".glb" : ".gltf");
    const Status st = io::export_gltf_with_animation(m, a, out);
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    expect_valid(out);
    expect_round_trip(m, a, out);
    ++checked;
  }
  EXPECT_EQ(checked, 8);
}

TEST(Gltf, ExportEmbedsExternalBuffersOfTheInput) {
  // Rewrite the minimal model with its buffer in a separate .bin file next to it.
  const std::string src_dir = test::scratch_dir("gltf_external_in");
  const std::string out_dir = test::scratch_dir("gltf_external_out");
  nlohmann::json j = raw_json(test::fixture("../../fuzz/corpus/gltf/minimal_skin.gltf"));
  const std::string uri = j["buffers"][0]["uri"];
  const std::string payload = uri.substr(uri.find(',') + 1);
  // A plain base64 decoder, independent of the library's.
  static const std::string kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string bin;
  int val = 0, bits = -8;
  for (char c : payload) {
    const auto p = kAlphabet.find(c);
    if (p == std::string::npos) break;
    val = (val << 6) + static_cast<int>(p);
    bits += 6;
    if (bits >= 0) {
      bin.push_back(static_cast<char>((val >> bits) & 0xFF));
      bits -= 8;
    }
  }
  ASSERT_EQ(bin.size(), j["buffers"][0]["byteLength"].get<std::size_t>());
  std::ofstream(src_dir + "/data file.bin", std::ios::binary) << bin;
  j["buffers"][0]["uri"] = "data%20file.bin";
  std::ofstream(src_dir + "/external.gltf") << j.dump();

  const GltfModel m = load_or_die(src_dir + "/external.gltf");
  ASSERT_EQ(m.skeleton.joint_count(), 2);
  // From memory, external files are not read.
  Result<GltfModel> mem = io::load_gltf_from_memory(m.source, "external.gltf");
  ASSERT_FALSE(mem.ok());
  EXPECT_EQ(mem.error().where, "external.gltf");

  const io::NewAnimation a = make_animation(m, "ext");
  for (const char* ext : {".gltf", ".glb"}) {
    const std::string out = out_dir + "/external_out" + ext;
    const Status st = io::export_gltf_with_animation(m, a, out);
    ASSERT_TRUE(st.ok()) << st.error().to_string();
    expect_round_trip(m, a, out);
    expect_valid(out);
  }
}

TEST(Gltf, ExportRejectsBadArgumentsAndLeavesNothingBehind) {
  const GltfModel m = load_or_die(test::fixture("../../fuzz/corpus/gltf/minimal_skin.gltf"));
  const io::NewAnimation good = make_animation(m, "x");
  const std::string dir = test::scratch_dir("gltf_export_bad");

  const Status wrong_ext = io::export_gltf_with_animation(m, good, dir + "/out.fbx");
  ASSERT_FALSE(wrong_ext.ok());
  EXPECT_EQ(wrong_ext.error().code, ErrorCode::InvalidArgument);
  EXPECT_FALSE(fs::exists(dir + "/out.fbx"));

  const std::string missing = dir + "/no/such/dir/out.glb";
  const Status no_dir = io::export_gltf_with_animation(m, good, missing);
  ASSERT_FALSE(no_dir.ok());
  EXPECT_EQ(no_dir.error().code, ErrorCode::Io);
  EXPECT_FALSE(fs::exists(dir + "/no"));
  EXPECT_TRUE(fs::is_empty(dir)) << "export left files behind in " << dir;

  auto expect_invalid = [&](const io::NewAnimation& a, const char* what) {
    const Status st = io::export_gltf_with_animation(m, a, dir + "/bad.glb");
    ASSERT_FALSE(st.ok()) << what;
    EXPECT_EQ(st.error().code, ErrorCode::InvalidArgument) << what << ": " << st.error().to_string();
    EXPECT_FALSE(fs::exists(dir + "/bad.glb")) << what;
  };
  io::NewAnimation a = good;
  a.rotations.pop_back();
  expect_invalid(a, "rotation count");
  a = good;
  a.translations.push_back(Vec3::Zero());
  expect_invalid(a, "translation count");
  a = good;
  a.times_s[2] = a.times_s[1];
  expect_invalid(a, "times not increasing");
  a = good;
  a.times_s[0] = std::nan("");
  expect_invalid(a, "NaN time");
  a = good;
  a.rotations[1] = math::quat_from_xyzw(0, std::numeric_limits<double>::infinity(), 0, 1);
  expect_invalid(a, "infinite rotation");
  a = good;
  a.translations[0].x() = std::nan("");
  expect_invalid(a, "NaN translation");
  a = good;
  a.rotation_joints[0] = m.skeleton.joint_count();
  expect_invalid(a, "joint out of range");
  a = good;
  a.times_s.clear();
  a.rotations.clear();
  a.translations.clear();
  expect_invalid(a, "no frames");
}

// ---- malformed inputs --------------------------------------------------------------------

struct BadCase {
  const char* file;
  ErrorCode code;
  const char* where_contains;  // JSON pointer (or "" for container errors)
};

TEST(Gltf, MalformedFixturesReturnTheirSpecificError) {
  const BadCase cases[] = {
      {"truncated.glb", ErrorCode::Parse, ""},
      {"wrong_length.glb", ErrorCode::Parse, ""},
      {"not_json.gltf", ErrorCode::Parse, ""},
      {"accessor_out_of_range.gltf", ErrorCode::Format, "/accessors/2"},
      {"joints0_out_of_range.gltf", ErrorCode::Format, "/meshes/0/primitives/0/attributes/JOINTS_0"},
      {"skin_joint_out_of_range.gltf", ErrorCode::Format, "/skins/0/joints/1"},
      {"nan_translation.gltf", ErrorCode::Parse, ""},
      {"nan_inverse_bind_matrix.gltf", ErrorCode::Format, "/accessors/3"},
      {"ibm_count_mismatch.gltf", ErrorCode::Format, "/accessors/3"},
      {"non_uniform_joint_scale.gltf", ErrorCode::Unsupported, "/skins/0/joints/1"},
      {"joint_matrix_shear.gltf", ErrorCode::Unsupported, "/nodes/2/matrix"},
      {"non_joint_between_joints.gltf", ErrorCode::Unsupported, "/skins/0/joints/1"},
      {"no_skin.gltf", ErrorCode::Format, ""},
  };
  int checked = 0;
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string path = test::fixture(std::string("bad/gltf/") + c.file);
    ASSERT_TRUE(fs::exists(path));
    EXPECT_LT(fs::file_size(path), 8000u);
    Result<GltfModel> r = io::load_gltf(path);
    ASSERT_FALSE(r.ok());
    std::printf("[ bad ] %s\n", r.error().to_string().c_str());
    EXPECT_EQ(r.error().code, c.code) << r.error().to_string();
    EXPECT_FALSE(r.error().message.empty());
    EXPECT_NE(r.error().where.find(c.file), std::string::npos) << r.error().where;
    EXPECT_NE(r.error().where.find(c.where_contains), std::string::npos) << r.error().where;
    // The memory overload gives the same answer.
    Result<std::vector<std::byte>> bytes = io::read_file(path);
    ASSERT_TRUE(bytes.ok());
    Result<GltfModel> rm = io::load_gltf_from_memory(*bytes, c.file);
    ASSERT_FALSE(rm.ok());
    EXPECT_EQ(rm.error().code, c.code);
    ++checked;
  }
  EXPECT_EQ(checked, 13);
}

TEST(Gltf, EveryPrefixOfAValidGlbFailsCleanly) {
  Result<std::vector<std::byte>> bytes = io::read_file(test::fixture("../../fuzz/corpus/gltf/minimal_skin.glb"));
  ASSERT_TRUE(bytes.ok());
  ASSERT_TRUE(io::load_gltf_from_memory(*bytes, "minimal.glb").ok());
  for (std::size_t n = 0; n < bytes->size(); n += 7) {
    Result<GltfModel> r = io::load_gltf_from_memory(std::span(bytes->data(), n), "minimal.glb");
    ASSERT_FALSE(r.ok()) << n;
    EXPECT_EQ(r.error().where, "minimal.glb");
  }
}

TEST(Gltf, LimitsAreEnforced) {
  const std::string path = test::fixture("../../fuzz/corpus/gltf/minimal_skin.gltf");
  io::GltfLoadOptions o;
  o.limits.max_joints = 1;
  Result<GltfModel> r = io::load_gltf(path, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::Limit);
  o = {};
  o.limits.max_json_depth = 3;
  r = io::load_gltf(path, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::Limit);
  o = {};
  o.skin = 1;
  r = io::load_gltf(path, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
  const Result<GltfModel> missing = io::load_gltf(path + ".missing");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::Io);
}

}  // namespace
}  // namespace keyrig
