// Tests for io/bvh.hpp: the third-party CMU and Bandai Namco files (counts from
// ../shared/data/SOURCES.md), the Euler convention against a hand computation, read → write →
// read and glTF → BVH round trips on joint world positions, and malformed fixtures
// (tests/data/bad/bvh, one defect per file, see its README.md).
#include "keyrig/io/bvh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "keyrig/io/gltf.hpp"
#include "keyrig/math/conventions.hpp"
#include "keyrig/skeleton/animation.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/skeleton/pose.hpp"
#include "support/data_dir.hpp"

namespace keyrig {
namespace {

using io::BvhClip;
using io::BvhReadOptions;
using math::Mat3;
using math::Vec3;

// CMU length unit: 1/0.45 inch (SOURCES.md).
constexpr double kCmuMetresPerUnit = 0.0254 / 0.45;

std::span<const std::byte> as_bytes(const std::string& s) {
  return std::as_bytes(std::span<const char>(s.data(), s.size()));
}

Result<BvhClip> read_text(const std::string& text, const BvhReadOptions& options = {}) {
  return io::read_bvh_from_memory(as_bytes(text), "mem.bvh", options);
}

// World positions of every joint in every frame, frame-major.
std::vector<Vec3> world_positions(const BvhClip& clip) {
  return io::bvh_to_keypoints(clip).positions;
}

const std::vector<std::string> kCmuFiles = {"02_01", "05_06", "131_01", "131_02"};
const std::vector<std::pair<std::string, int>> kCmuFrames = {
    {"02_01", 343}, {"05_06", 885}, {"131_01", 994}, {"131_02", 1247}};
const std::vector<std::pair<std::string, int>> kBandaiFrames = {{"dataset-1_walk_normal_001", 195},
                                                                {"dataset-1_run_normal_001", 24},
                                                                {"dataset-1_punch_normal_001", 224},
                                                                {"dataset-1_bow_normal_001", 138}};

TEST(Bvh, ReadsEveryCmuFileWithSourcesCounts) {
  int checked = 0;
  for (const auto& [stem, frames] : kCmuFrames) {
    const std::string path = test::require_data_file("bvh/cmu/" + stem + ".bvh");
    Result<BvhClip> clip = io::read_bvh(path, {.metres_per_unit = kCmuMetresPerUnit});
    ASSERT_TRUE(clip) << clip.error().to_string();
    EXPECT_EQ(clip->skeleton.joint_count(), 31) << stem;
    EXPECT_EQ(clip->frame_count, frames) << stem;
    EXPECT_NEAR(clip->fps(), 120.0, 0.01) << stem;
    std::size_t channels = 0;
    for (const auto& c : clip->channels) channels += c.size();
    EXPECT_EQ(channels, 96u) << stem;
    EXPECT_EQ(clip->skeleton.name(0), "Hips") << stem;
    // Thigh ≈ 7.2 CMU units ≈ 0.41 m.
    const int knee = clip->skeleton.find(stem.rfind("131", 0) == 0 ? "LeftKnee" : "LeftLeg");
    ASSERT_GE(knee, 0) << stem;
    EXPECT_NEAR(clip->skeleton.rest_local(knee).translation.norm(), 7.2 * kCmuMetresPerUnit, 0.03)
        << stem;
    for (const Vec3& p : world_positions(*clip)) ASSERT_TRUE(p.allFinite()) << stem;
    ++checked;
  }
  EXPECT_EQ(checked, 4);
  // 02_01 specifically: 343 frames at 120 fps.
  Result<BvhClip> walk = io::read_bvh(test::require_data_file("bvh/cmu/02_01.bvh"));
  ASSERT_TRUE(walk);
  EXPECT_EQ(walk->frame_count, 343);
  EXPECT_NEAR(walk->frame_time_s, 1.0 / 120.0, 1e-6);
}

TEST(Bvh, ReadsEveryBandaiFileWithSixChannelsPerJoint) {
  int checked = 0;
  for (const auto& [stem, frames] : kBandaiFrames) {
    const std::string path = test::require_data_file("bvh/bandai_namco/" + stem + ".bvh");
    Result<BvhClip> clip = io::read_bvh(path);
    ASSERT_TRUE(clip) << clip.error().to_string();
    EXPECT_EQ(clip->skeleton.joint_count(), 22) << stem;
    EXPECT_EQ(clip->frame_count, frames) << stem;
    EXPECT_NEAR(clip->fps(), 30.0, 0.01) << stem;
    for (const auto& c : clip->channels) EXPECT_EQ(c.size(), 6u) << stem;
    // Every joint has position channels, so every joint has a translation channel.
    EXPECT_EQ(clip->animation.channels.size(), 44u) << stem;
    // Hip height ≈ 94 cm at rest.
    const int hips = clip->skeleton.find("Hips");
    ASSERT_GE(hips, 0);
    EXPECT_NEAR(clip->skeleton.rest_world()[static_cast<std::size_t>(hips)](1, 3), 0.94, 0.02);
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

TEST(Bvh, EndSitesBecomeLeafTailsNotJoints) {
  const std::string text =
      "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
      " End Site\n {\n  OFFSET 1 2 3\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\n0 0 0\n";
  Result<BvhClip> clip = read_text(text);
  ASSERT_TRUE(clip) << clip.error().to_string();
  EXPECT_EQ(clip->skeleton.joint_count(), 1);
  EXPECT_TRUE(clip->skeleton.tail_local(0).isApprox(Vec3(0.01, 0.02, 0.03)));
  EXPECT_DOUBLE_EQ(clip->fps(), 2.0);
}

// Hand-made rotations, written out element by element (independent of Eigen's AngleAxis).
Mat3 rx(double d) {
  const double c = std::cos(math::rad_from_deg(d)), s = std::sin(math::rad_from_deg(d));
  return math::mat3_from_rows(Vec3(1, 0, 0), Vec3(0, c, -s), Vec3(0, s, c));
}
Mat3 ry(double d) {
  const double c = std::cos(math::rad_from_deg(d)), s = std::sin(math::rad_from_deg(d));
  return math::mat3_from_rows(Vec3(c, 0, s), Vec3(0, 1, 0), Vec3(-s, 0, c));
}
Mat3 rz(double d) {
  const double c = std::cos(math::rad_from_deg(d)), s = std::sin(math::rad_from_deg(d));
  return math::mat3_from_rows(Vec3(c, -s, 0), Vec3(s, c, 0), Vec3(0, 0, 1));
}

TEST(Bvh, EulerChannelOrderIsAnIntrinsicSequence) {
  // Root at (10, 20, 30) cm, rotated by Zrotation 30, Xrotation 45, Yrotation 60 (ZXY), child
  // at OFFSET (1, 2, 3) cm: child world = T + Rz(30)·Rx(45)·Ry(60)·(1, 2, 3).
  const std::string text =
      "HIERARCHY\nROOT root\n{\n\tOFFSET 0 0 0\n"
      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "\tJOINT child\n\t{\n\t\tOFFSET 1 2 3\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
      "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1 0\n\t\t}\n\t}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n10 20 30 30 45 60 0 0 0\n";
  Result<BvhClip> clip = read_text(text);
  ASSERT_TRUE(clip) << clip.error().to_string();
  const std::vector<Vec3> p = world_positions(*clip);
  ASSERT_EQ(p.size(), 2u);
  const Mat3 r = rz(30) * rx(45) * ry(60);
  const Vec3 expected = Vec3(0.10, 0.20, 0.30) + r * Vec3(0.01, 0.02, 0.03);
  EXPECT_LT((p[0] - Vec3(0.10, 0.20, 0.30)).norm(), 1e-12);
  EXPECT_LT((p[1] - expected).norm(), 1e-12) << p[1].transpose() << " vs " << expected.transpose();
  // The opposite composition order must give a different point (the test can tell them apart).
  const Vec3 wrong = Vec3(0.10, 0.20, 0.30) + ry(60) * rx(45) * rz(30) * Vec3(0.01, 0.02, 0.03);
  EXPECT_GT((p[1] - wrong).norm(), 1e-3);

  // Same angles with the channels listed as "Yrotation Xrotation Zrotation": R = Ry·Rx·Rz.
  std::string yxz = text;
  yxz.replace(yxz.find("Zrotation Xrotation Yrotation"), 29, "Yrotation Xrotation Zrotation");
  Result<BvhClip> clip2 = read_text(yxz);
  ASSERT_TRUE(clip2) << clip2.error().to_string();
  const Vec3 expected2 = Vec3(0.10, 0.20, 0.30) + ry(30) * rx(45) * rz(60) * Vec3(0.01, 0.02, 0.03);
  EXPECT_LT((world_positions(*clip2)[1] - expected2).norm(), 1e-12);
}

TEST(Bvh, AcceptsCrlfTabsAnyChannelOrderAndPositionsOnAnyJoint) {
  // Non-root joint with 6 channels in a scrambled order; positions replace its OFFSET.
  const std::string text =
      "HIERARCHY\r\nROOT a\r\n{\r\n\tOFFSET 1 2 3\r\n\tCHANNELS 3 Xrotation Yrotation Zrotation\r\n"
      "\tJOINT b\r\n\t{\r\n\t\tOFFSET 0 -4 1\r\n"
      "\t\tCHANNELS 6 Zrotation Xposition Yrotation Yposition Zposition Xrotation\r\n"
      "\t\tEnd Site\r\n\t\t{\r\n\t\t\tOFFSET 0 -2 0\r\n\t\t}\r\n\t}\r\n}\r\n"
      "MOTION\r\nFrames: 1\r\nFrame Time: 0.01\r\n0 0 90 0 5 0 6 7 0\r\n";
  Result<BvhClip> clip = read_text(text);
  ASSERT_TRUE(clip) << clip.error().to_string();
  const std::vector<Vec3> p = world_positions(*clip);
  // Root at its OFFSET (no position channels), rotated +90° about Z; child local (5, 6, 7) cm.
  EXPECT_LT((p[0] - Vec3(0.01, 0.02, 0.03)).norm(), 1e-12);
  EXPECT_LT((p[1] - (Vec3(0.01, 0.02, 0.03) + rz(90) * Vec3(0.05, 0.06, 0.07))).norm(), 1e-12);
}

TEST(Bvh, ZxyEulerExtractionIsExactIncludingGimbalLock) {
  // Write single-joint poses with the rotation near and at x = ±90° and read them back.
  skeleton::SkeletonDesc desc;
  desc.joints.push_back({.name = "r"});
  skeleton::JointDesc child;
  child.name = "c";
  child.parent = 0;
  child.rest_local.translation = Vec3(0.1, 0.2, -0.3);
  desc.joints.push_back(child);
  Result<skeleton::Skeleton> skel = skeleton::build_skeleton(desc);
  ASSERT_TRUE(skel);
  std::vector<skeleton::Pose> poses;
  for (const double x : {90.0, -90.0, 89.9999, -89.99999, 45.0, 180.0}) {
    skeleton::Pose pose = skeleton::rest_pose(*skel);
    pose.local[0].rotation = math::Quat(rz(37) * rx(x) * ry(-123));
    pose.local[1].rotation = math::Quat(rz(-80) * rx(-x) * ry(12));
    poses.push_back(pose);
  }
  Result<std::string> text = io::format_bvh(*skel, 0.1, poses);
  ASSERT_TRUE(text) << text.error().to_string();
  Result<BvhClip> back = read_text(*text);
  ASSERT_TRUE(back) << back.error().to_string();
  const std::vector<skeleton::Pose> got = io::bvh_frame_poses(*back);
  ASSERT_EQ(got.size(), poses.size());
  for (std::size_t f = 0; f < poses.size(); ++f) {
    EXPECT_LT(got[f].local[0].rotation.angularDistance(poses[f].local[0].rotation), 1e-7) << f;
    const std::vector<Vec3> a = skeleton::joint_positions(*skel, poses[f]);
    const std::vector<Vec3> b = skeleton::joint_positions(back->skeleton, got[f]);
    EXPECT_LT((a[1] - b[1]).norm(), 1e-8) << f;
  }
}

double max_position_error(const BvhClip& a, const BvhClip& b) {
  EXPECT_EQ(a.frame_count, b.frame_count);
  EXPECT_EQ(a.skeleton.joint_count(), b.skeleton.joint_count());
  const std::vector<Vec3> pa = world_positions(a);
  const std::vector<Vec3> pb = world_positions(b);
  const int n = a.skeleton.joint_count();
  std::vector<int> map(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    map[static_cast<std::size_t>(j)] = b.skeleton.find(a.skeleton.name(j));
    EXPECT_GE(map[static_cast<std::size_t>(j)], 0) << a.skeleton.name(j);
    if (map[static_cast<std::size_t>(j)] < 0) return 1e9;
  }
  double worst = 0.0;
  for (int f = 0; f < a.frame_count; ++f) {
    for (int j = 0; j < n; ++j) {
      const std::size_t ia = static_cast<std::size_t>(f * n + j);
      const std::size_t ib = static_cast<std::size_t>(f * n + map[static_cast<std::size_t>(j)]);
      worst = std::max(worst, (pa[ia] - pb[ib]).norm());
    }
  }
  return worst;
}

void expect_round_trip(const std::string& relative, double metres_per_unit) {
  const std::string path = test::require_data_file(relative);
  Result<BvhClip> original = io::read_bvh(path, {.metres_per_unit = metres_per_unit});
  ASSERT_TRUE(original) << original.error().to_string();
  const std::vector<skeleton::Pose> poses = io::bvh_frame_poses(*original);
  const std::string out =
      test::scratch_dir("bvh") + "/" + std::filesystem::path(path).filename().string();
  const Status written = io::write_bvh(out, original->skeleton, original->frame_time_s, poses);
  ASSERT_TRUE(written) << written.error().to_string();
  Result<BvhClip> back = io::read_bvh(out);  // written in centimetres (the default)
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_NEAR(back->frame_time_s, original->frame_time_s, 1e-9);
  const double err = max_position_error(*original, *back);
  std::printf("[ round trip ] %-32s max joint position error %.3g m over %d frames\n",
              relative.c_str(), err, original->frame_count);
  EXPECT_LT(err, 1e-4) << relative;
}

TEST(Bvh, RoundTripReproducesJointWorldPositionsCmu) {
  for (const std::string& stem : kCmuFiles)
    expect_round_trip("bvh/cmu/" + stem + ".bvh", kCmuMetresPerUnit);
}

TEST(Bvh, RoundTripReproducesJointWorldPositionsBandai) {
  for (const auto& [stem, frames] : kBandaiFrames) {
    expect_round_trip("bvh/bandai_namco/" + stem + ".bvh", 0.01);
  }
}

TEST(Bvh, GltfFoxWalkToBvhKeepsJointWorldPositions) {
  Result<io::GltfModel> fox = io::load_gltf(test::require_data_file("models/gltf/Fox.glb"));
  ASSERT_TRUE(fox) << fox.error().to_string();
  const skeleton::Skeleton& skel = fox->skeleton;
  const skeleton::Animation* walk = nullptr;
  for (const skeleton::Animation& a : fox->animations) {
    if (a.name == "Walk") walk = &a;
  }
  ASSERT_NE(walk, nullptr);
  const double dt = 1.0 / 30.0;
  const skeleton::Pose rest = skeleton::rest_pose(skel);
  std::vector<skeleton::Pose> poses;
  for (int f = 0; f * dt <= walk->duration_s() + 1e-9; ++f) {
    skeleton::Pose p;
    skeleton::sample_animation(skel, *walk, f * dt, rest, p);
    poses.push_back(p);
  }
  ASSERT_GT(poses.size(), 10u);
  for (const int decimals : {6, 10}) {
    Result<std::string> text = io::format_bvh(skel, dt, poses, {.decimals = decimals});
    ASSERT_TRUE(text) << text.error().to_string();
    Result<BvhClip> back = read_text(*text);
    ASSERT_TRUE(back) << back.error().to_string();
    ASSERT_EQ(back->skeleton.joint_count(), skel.joint_count());
    const std::vector<Vec3> got = world_positions(*back);
    const int n = skel.joint_count();
    double worst = 0.0;
    for (std::size_t f = 0; f < poses.size(); ++f) {
      const std::vector<Vec3> want = skeleton::joint_positions(skel, poses[f]);
      for (int j = 0; j < n; ++j) {
        const int k = back->skeleton.find(skel.name(j));
        ASSERT_GE(k, 0) << skel.name(j);
        worst = std::max(worst, (want[static_cast<std::size_t>(j)] -
                                 got[f * static_cast<std::size_t>(n) + static_cast<std::size_t>(k)])
                                    .norm());
      }
    }
    std::printf(
        "[ round trip ] Fox.glb Walk -> BVH (%d decimals): max joint position error %.3g m "
        "over %zu frames\n",
        decimals, worst, poses.size());
    EXPECT_LT(worst, decimals == 6 ? 1e-4 : 1e-8);
  }
}

TEST(Bvh, KeypointClipIsNamedAfterJoints) {
  Result<BvhClip> clip = io::read_bvh(test::require_data_file("bvh/cmu/02_01.bvh"),
                                      {.metres_per_unit = kCmuMetresPerUnit});
  ASSERT_TRUE(clip);
  const keypoints::KeypointClip kp = io::bvh_to_keypoints(*clip);
  EXPECT_EQ(kp.layout, "custom");
  EXPECT_EQ(kp.names, clip->skeleton.names());
  EXPECT_EQ(kp.frame_count(), 343);
  EXPECT_NEAR(kp.fps, 120.0, 0.01);
  EXPECT_EQ(kp.positions.size(), 343u * 31u);
  EXPECT_EQ(kp.conf(100, 5), 1.0f);
  EXPECT_DOUBLE_EQ(kp.times_s[2], 2.0 * clip->frame_time_s);
}

TEST(Bvh, MalformedFixturesGiveSpecificErrors) {
  struct Case {
    const char* file;
    ErrorCode code;
    const char* where;    // exact
    const char* message;  // substring
  };
  const Case cases[] = {
      {"truncated.bvh", ErrorCode::Parse, "truncated.bvh:15:1", "unexpected end of file"},
      {"two_roots.bvh", ErrorCode::Unsupported, "two_roots.bvh:16:1",
       "multiple roots are not supported"},
      {"unknown_channel.bvh", ErrorCode::Format, "unknown_channel.bvh:9:36",
       "unknown channel 'Wrotation'"},
      {"wrong_value_count.bvh", ErrorCode::Format, "wrong_value_count.bvh:20", "expected 9, got 8"},
      {"nan.bvh", ErrorCode::Format, "nan.bvh:19:17", "finite"},
      {"non_numeric.bvh", ErrorCode::Parse, "non_numeric.bvh:19:17", "expected a number"},
      {"frames_mismatch.bvh", ErrorCode::Format, "frames_mismatch.bvh:17:9",
       "Frames says 3 but found 2 data rows"},
      {"missing_motion.bvh", ErrorCode::Parse, "missing_motion.bvh:16:1", "'MOTION'"},
      {"missing_hierarchy.bvh", ErrorCode::Parse, "missing_hierarchy.bvh:1:1", "'HIERARCHY'"},
      {"zero_frame_time.bvh", ErrorCode::Format, "zero_frame_time.bvh:18:13", "Frame Time > 0"},
      {"unbalanced_braces.bvh", ErrorCode::Parse, "unbalanced_braces.bvh:16:1",
       "unbalanced braces"},
  };
  int checked = 0;
  for (const Case& c : cases) {
    const std::string path = test::fixture(std::string("bad/bvh/") + c.file);
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    Result<BvhClip> r = io::read_bvh(path);
    ASSERT_FALSE(r) << c.file;
    EXPECT_EQ(r.error().code, c.code) << c.file << ": " << r.error().to_string();
    const std::string& where = r.error().where;
    const std::string suffix = c.where;
    EXPECT_TRUE(where.size() >= suffix.size() &&
                where.compare(where.size() - suffix.size(), suffix.size(), suffix) == 0)
        << c.file << ": where = " << where;
    EXPECT_NE(r.error().message.find(c.message), std::string::npos)
        << c.file << ": " << r.error().message;
    ++checked;
  }
  EXPECT_EQ(checked, 11);
}

TEST(Bvh, EnforcesLimitsAndValidatesOptions) {
  const std::string text = *io::format_bvh(
      *skeleton::build_skeleton({.joints = {{.name = "a"}, {.name = "b", .parent = 0}}}), 0.1,
      std::vector<skeleton::Pose>(3, skeleton::Pose{std::vector<math::Transform>(2)}));
  ASSERT_TRUE(read_text(text));
  io::BvhReadOptions o;
  o.limits.max_joints = 1;
  EXPECT_EQ(read_text(text, o).error().code, ErrorCode::Limit);
  o = {};
  o.limits.max_frames = 2;
  EXPECT_EQ(read_text(text, o).error().code, ErrorCode::Limit);
  o = {};
  o.limits.max_file_bytes = 10;
  EXPECT_EQ(read_text(text, o).error().code, ErrorCode::Limit);
  o = {};
  o.metres_per_unit = 0.0;
  EXPECT_EQ(read_text(text, o).error().code, ErrorCode::InvalidArgument);
  o.metres_per_unit = std::nan("");
  EXPECT_EQ(read_text(text, o).error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(io::read_bvh("/nonexistent/x.bvh").error().code, ErrorCode::Io);

  // Writer argument checks.
  Result<skeleton::Skeleton> two_roots =
      skeleton::build_skeleton({.joints = {{.name = "a"}, {.name = "b"}}});
  ASSERT_TRUE(two_roots);
  const std::vector<skeleton::Pose> p2(1, skeleton::Pose{std::vector<math::Transform>(2)});
  EXPECT_EQ(io::format_bvh(*two_roots, 0.1, p2).error().code, ErrorCode::Unsupported);
  Result<skeleton::Skeleton> one = skeleton::build_skeleton({.joints = {{.name = "a"}}});
  ASSERT_TRUE(one);
  EXPECT_EQ(io::format_bvh(*one, 0.1, p2).error().code, ErrorCode::InvalidArgument);
  const std::vector<skeleton::Pose> p1(1, skeleton::Pose{std::vector<math::Transform>(1)});
  EXPECT_EQ(io::format_bvh(*one, 0.0, p1).error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(io::format_bvh(*one, 0.1, {}).error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(io::format_bvh(*one, 0.1, p1, {.decimals = 3}).error().code,
            ErrorCode::InvalidArgument);
  EXPECT_TRUE(io::format_bvh(*one, 0.1, p1));
}

TEST(Bvh, BraceOnTheNameLineAndNamesWithSpaces) {
  const std::string text =
      "HIERARCHY\nROOT My Hips {\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
      " JOINT left leg\n {\n  OFFSET 0 -1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n }\n}\n"
      "MOTION\nFrames : 1\nFrame Time : 0.1\n0 0 0 0 0 0\n";
  Result<BvhClip> clip = read_text(text);
  ASSERT_TRUE(clip) << clip.error().to_string();
  EXPECT_EQ(clip->skeleton.names(), (std::vector<std::string>{"My Hips", "left leg"}));
}

// Every prefix and a few thousand seeded byte edits of a valid file give a clip or an Error,
// never a crash (a cheap stand-in for the fuzzer in ordinary test runs).
TEST(Bvh, PrefixesAndByteEditsNeverCrash) {
  const std::string base =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT Chest\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    End Site\n    {\n      OFFSET 0 5 0\n    }\n  }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.033333\n0 90 0 0 0 0 10 20 30\n1 90 0 0 0 0 15 25 35\n";
  ASSERT_TRUE(read_text(base));
  int failures = 0;
  for (std::size_t n = 0; n < base.size(); ++n) {
    if (!read_text(base.substr(0, n))) ++failures;
  }
  EXPECT_GT(failures, 100);
  const char alphabet[] = " \t\n\r{}0123456789.-+eENa:#";
  std::uint32_t seed = 12345u;
  auto next = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return seed >> 8;
  };
  for (int i = 0; i < 3000; ++i) {
    std::string s = base;
    for (int k = 0; k < 3; ++k) {
      s[next() % s.size()] = alphabet[next() % (sizeof(alphabet) - 1)];
    }
    Result<BvhClip> r = read_text(s);
    if (r) {
      const std::vector<skeleton::Pose> poses = io::bvh_frame_poses(*r);
      EXPECT_TRUE(io::format_bvh(r->skeleton, r->frame_time_s, poses)) << "seed step " << i;
    }
  }
}

TEST(Bvh, FuzzCorpusSeedsParseOrFailCleanly) {
  int checked = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(KEYRIG_SOURCE_DIR) + "/fuzz/corpus/bvh")) {
    Result<BvhClip> r = io::read_bvh(e.path().string());
    if (e.path().filename() == "tiny.bvh" || e.path().filename() == "crlf_mixed.bvh") {
      EXPECT_TRUE(r) << r.error().to_string();
    }
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

}  // namespace
}  // namespace keyrig
