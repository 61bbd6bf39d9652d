#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "keyrig/io/joint_map_io.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/keypoints/layouts.hpp"
#include "keyrig/solve/solve.hpp"
#include "support/data_dir.hpp"

using namespace keyrig;

TEST(JointMapIo, ReadsAllReferenceKinds) {
  auto m = io::read_joint_map(test::fixture("good/map/fox_partial.map.json"));
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_EQ(m->root, "b_Hip_01");
  ASSERT_EQ(m->joints.size(), 6u);
  EXPECT_EQ(m->named_points.at("front").mean_of.size(), 2u);
  EXPECT_EQ(m->joints[1].refs[0].weight, 2.0);
  EXPECT_TRUE(m->joints[5].refs[0].rig.to_tail);
  EXPECT_EQ(m->joints[5].refs[0].rig.to, "b_Head_05");
}

TEST(JointMapIo, WriteReadRoundTripOfTheBuiltInHumanoidMap) {
  auto model = io::load_gltf(test::require_data_file("models/gltf/CesiumMan.glb"));
  ASSERT_TRUE(model);
  const auto match = keypoints::match_humanoid(model->skeleton);
  const auto map = keypoints::humanoid_map(model->skeleton, match, keypoints::Layout::MediaPipe33);
  const std::string text = io::joint_map_to_json(map);
  auto back = io::read_joint_map_from_memory(std::as_bytes(std::span(text.data(), text.size())), "x.json");
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(io::joint_map_to_json(*back), text);
  // Rich enough to contain every reference kind.
  bool bend = false, axis = false, tail = false;
  for (const auto& j : back->joints)
    for (const auto& r : j.refs) {
      bend = bend || r.rig.kind == keypoints::RigVector::Kind::Bend;
      axis = axis || r.rig.kind == keypoints::RigVector::Kind::BodyAxis;
      tail = tail || r.rig.to_tail;
    }
  EXPECT_TRUE(bend && axis && tail);
}

TEST(JointMapIo, BadFilesGiveOneClearError) {
  struct Case {
    const char* file;
    ErrorCode code;
    const char* where_has;
  };
  const Case cases[] = {
      {"bad/map/truncated.map.json", ErrorCode::Parse, "truncated.map.json"},
      {"bad/map/wrong_format.map.json", ErrorCode::Format, "/format"},
      {"bad/map/bad_axis.map.json", ErrorCode::Format, "/joints/0/refs/0/rig/axis"},
      {"bad/map/no_point_no_refs.map.json", ErrorCode::Format, "/joints/0"},
  };
  for (const auto& c : cases) {
    auto m = io::read_joint_map(test::fixture(c.file));
    ASSERT_FALSE(m) << c.file;
    EXPECT_EQ(m.error().code, c.code) << c.file << ": " << m.error().to_string();
    EXPECT_NE(m.error().where.find(c.where_has), std::string::npos) << m.error().to_string();
  }
}

TEST(JointMapIo, UnknownJointOrPointIsReportedWhenCompiledAgainstTheRig) {
  auto fox = io::load_gltf(test::require_data_file("models/gltf/Fox.glb"));
  ASSERT_TRUE(fox);
  for (const char* f : {"bad/map/unknown_joint.map.json", "bad/map/unknown_point.map.json"}) {
    auto m = io::read_joint_map(test::fixture(f));
    ASSERT_TRUE(m) << m.error().to_string();
    auto plan = solve::compile_plan(fox->skeleton, *m, fox->skeleton.names());
    ASSERT_FALSE(plan) << f;
    EXPECT_EQ(plan.error().code, ErrorCode::NotFound);
    EXPECT_NE(plan.error().where.find(".map.json"), std::string::npos);
  }
}

namespace {
Result<keypoints::JointMap> map_from(const std::string& text) {
  return io::read_joint_map_from_memory(std::as_bytes(std::span(text.data(), text.size())), "m.json");
}
}  // namespace

TEST(JointMapIo, ClustersCalibrationFrameAndDirectionsRoundTrip) {
  auto m = io::read_joint_map(test::fixture("good/map/vicon_daphnee_cesiumman.map.json"));
  ASSERT_TRUE(m) << m.error().to_string();
  ASSERT_EQ(m->joints.size(), 5u);
  EXPECT_EQ(m->joints[2].cluster.size(), 5u);
  EXPECT_EQ(m->joints[2].cluster[1], "Daphnee:ARMl");
  EXPECT_FALSE(m->joints[2].point);
  keypoints::JointMap x = *m;
  x.calibration_frame = 12;
  keypoints::Reference r;
  r.rig.kind = keypoints::RigVector::Kind::Direction;
  r.rig.direction = math::Vec3(0.25, -1.5, 0.125);
  r.points.from.mean_of = {"a"};
  r.points.to.mean_of = {"b"};
  x.joints[1].refs.push_back(r);
  const std::string text = io::joint_map_to_json(x);
  auto back = map_from(text);
  ASSERT_TRUE(back) << back.error().to_string() << "\n" << text;
  EXPECT_EQ(back->calibration_frame, 12);
  EXPECT_EQ(back->joints[2].cluster, x.joints[2].cluster);
  ASSERT_EQ(back->joints[1].refs.size(), 1u);
  EXPECT_EQ(back->joints[1].refs[0].rig.kind, keypoints::RigVector::Kind::Direction);
  EXPECT_EQ(back->joints[1].refs[0].rig.direction, math::Vec3(0.25, -1.5, 0.125));
}

TEST(JointMapIo, BadClustersAndCalibrationFrames) {
  const std::string head = R"({"format": "keyrig.map", "version": 1, )";
  struct Case {
    std::string body, where;
  };
  const Case cases[] = {
      {R"("joints": [{"joint": "A", "cluster": ["m1", "m2"]}]})", "m.json: /joints/0/cluster"},
      {R"("joints": [{"joint": "A", "cluster": "m1"}]})", "m.json: /joints/0/cluster"},
      {R"("joints": [{"joint": "A", "cluster": ["m1", "m2", 3]}]})", "m.json: /joints/0/cluster/2"},
      {R"("joints": [{"joint": "A", "cluster": ["m1", "m2", "m1"]}]})", "m.json: /joints/0/cluster/2"},
      {R"("calibration_frame": -1, "joints": [{"joint": "A", "point": "p"}]})", "m.json: /calibration_frame"},
      {R"("calibration_frame": 1.5, "joints": [{"joint": "A", "point": "p"}]})", "m.json: /calibration_frame"},
      {R"("joints": [{"joint": "A", "refs": [{"rig": {"direction": [0, 0, 0]}, "points": ["a", "b"]}]}]})",
       "m.json: /joints/0/refs/0/rig/direction"},
      {R"("joints": [{"joint": "A", "refs": [{"rig": {"direction": [1, 0]}, "points": ["a", "b"]}]}]})",
       "m.json: /joints/0/refs/0/rig/direction"},
  };
  for (const Case& c : cases) {
    auto m = map_from(head + c.body);
    ASSERT_FALSE(m) << c.body;
    EXPECT_EQ(m.error().code, ErrorCode::Format) << c.body;
    EXPECT_EQ(m.error().where, c.where) << c.body << ": " << m.error().to_string();
  }
  // A joint with only a cluster is a valid entry.
  auto ok = map_from(head + R"("joints": [{"joint": "A", "cluster": ["m1", "m2", "m3"]}]})");
  EXPECT_TRUE(ok) << ok.error().to_string();
}

// A bend's free_twist_from_deg: the built-in maps give elbows 20 and knees the default 180 (not
// written); a map file can set it, within [0, 180].
TEST(JointMapIo, BendFreeTwistIsReadWrittenAndChecked) {
  auto model = io::load_gltf(test::require_data_file("models/gltf/CesiumMan.glb"));
  ASSERT_TRUE(model);
  const auto match = keypoints::match_humanoid(model->skeleton);
  const auto map = keypoints::humanoid_map(model->skeleton, match, keypoints::Layout::MediaPipe33);
  std::vector<double> bends;
  for (const auto& j : map.joints)
    for (const auto& r : j.refs)
      if (r.rig.kind == keypoints::RigVector::Kind::Bend) bends.push_back(r.rig.free_twist_from_deg);
  std::sort(bends.begin(), bends.end());
  EXPECT_EQ(bends, (std::vector<double>{20.0, 20.0, 180.0, 180.0}));  // two elbows, two knees
  const std::string text = io::joint_map_to_json(map);
  size_t written = 0;
  for (size_t at = text.find("\"free_twist_from_deg\""); at != std::string::npos;
       at = text.find("\"free_twist_from_deg\"", at + 1))
    ++written;
  EXPECT_EQ(written, 2u);  // the elbows only: 180 is the default
  // A map built in code is checked when compiled.
  const auto axes = keypoints::humanoid_body_axes(model->skeleton, match);
  ASSERT_TRUE(axes);
  ASSERT_TRUE(solve::compile_plan(model->skeleton, map, keypoints::layout_name_strings(keypoints::Layout::MediaPipe33), &*axes));
  for (double bad : {-1.0, 181.0, std::nan("")}) {
    keypoints::JointMap m = map;
    for (auto& j : m.joints)
      for (auto& r : j.refs)
        if (r.rig.kind == keypoints::RigVector::Kind::Bend) r.rig.free_twist_from_deg = bad;
    auto plan = solve::compile_plan(model->skeleton, m, keypoints::layout_name_strings(keypoints::Layout::MediaPipe33), &*axes);
    ASSERT_FALSE(plan) << bad;
    EXPECT_EQ(plan.error().code, ErrorCode::Format);
    EXPECT_NE(plan.error().message.find("free_twist_from_deg"), std::string::npos) << plan.error().to_string();
  }

  const std::string head = R"({"format": "keyrig.map", "version": 1, "joints": [{"joint": "A", "refs": [{"rig": {"bend": ["A", "B"], "toward": "forward", )";
  const std::string tail = R"(}, "points": {"bend": ["a", "b", "c"]}}]}]})";
  auto ok = map_from(head + R"("free_twist_from_deg": 35.5)" + tail);
  ASSERT_TRUE(ok) << ok.error().to_string();
  EXPECT_EQ(ok->joints[0].refs[0].rig.free_twist_from_deg, 35.5);
  for (const char* bad : {R"("free_twist_from_deg": -1)", R"("free_twist_from_deg": 181)", R"("free_twist_from_deg": "20")"}) {
    auto m = map_from(head + bad + tail);
    ASSERT_FALSE(m) << bad;
    EXPECT_EQ(m.error().code, ErrorCode::Format) << bad;
    EXPECT_EQ(m.error().where, "m.json: /joints/0/refs/0/rig/free_twist_from_deg") << m.error().to_string();
  }
}
