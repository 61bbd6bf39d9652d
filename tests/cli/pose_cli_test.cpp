// End-to-end: `keyrig pose` on real models, checked by reloading what it wrote.
#include <gtest/gtest.h>

#include <filesystem>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/io/keypoints_io.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/math/rotation.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "support/data_dir.hpp"
#include "support/gltf_validator.hpp"
#include "support/run_cli.hpp"

using namespace keyrig;
using math::Mat3;
using math::Vec3;

namespace {

// World joint positions of `model`'s last animation at each of `times`.
std::vector<std::vector<Vec3>> last_animation_positions(const io::GltfModel& model, const std::vector<double>& times) {
  std::vector<std::vector<Vec3>> out;
  skeleton::Pose pose;
  for (double t : times) {
    skeleton::sample_animation(model.skeleton, model.animations.back(), t, skeleton::rest_pose(model.skeleton), pose);
    out.push_back(skeleton::joint_positions(model.skeleton, pose));
  }
  return out;
}

void expect_valid_gltf(const std::string& path) {
  const test::ValidatorReport r = test::run_gltf_validator(path);
  ASSERT_TRUE(r.ran) << r.messages;
  EXPECT_EQ(r.errors, 0) << path << "\n" << r.messages;
}

}  // namespace

// The Fox's Walk, computed with our own FK, written as keypoints named after the joints, solved
// back onto the Fox by the CLI: every joint within 1 mm on every frame.
TEST(CliPose, FoxSelfRetargetWithinOneMillimetre) {
  const std::string fox_path = test::require_data_file("models/gltf/Fox.glb");
  auto fox = io::load_gltf(fox_path);
  ASSERT_TRUE(fox) << fox.error().to_string();
  int walk = -1;
  for (size_t i = 0; i < fox->animation_names.size(); ++i)
    if (fox->animation_names[i] == "Walk") walk = static_cast<int>(i);
  ASSERT_GE(walk, 0);
  const skeleton::Animation& anim = fox->animations[static_cast<size_t>(walk)];
  const std::vector<double> times = anim.key_times();
  ASSERT_GT(times.size(), 10u);

  keypoints::KeypointClip clip;
  clip.names = fox->skeleton.names();
  clip.fps = 30.0;
  skeleton::Pose pose;
  for (double t : times) {
    skeleton::sample_animation(fox->skeleton, anim, t, skeleton::rest_pose(fox->skeleton), pose);
    clip.times_s.push_back(t);
    for (const Vec3& p : skeleton::joint_positions(fox->skeleton, pose)) {
      clip.positions.push_back(p);
      clip.confidence.push_back(1.0f);
    }
  }
  const std::string dir = test::scratch_dir("fox");
  const std::string kp = dir + "/fox_walk.json";
  const std::string out = dir + "/fox_walk_posed.glb";
  ASSERT_TRUE(io::write_keypoints_json(clip, kp));
  std::filesystem::remove(out);
  const test::CliResult r = test::run_cli({"pose", fox_path, kp, "--filter", "none", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("identity map"), std::string::npos) << r.output;

  auto posed = io::load_gltf(out);
  ASSERT_TRUE(posed) << posed.error().to_string();
  ASSERT_EQ(posed->animations.size(), fox->animations.size() + 1);
  EXPECT_EQ(posed->animation_names.back(), "fox_walk");
  // The exported times start at 0: shift back.
  const double t0 = times.front();
  std::vector<double> shifted;
  for (double t : times) shifted.push_back(t - t0);
  const auto got_shifted = last_animation_positions(*posed, shifted);
  double worst = 0.0;
  for (size_t f = 0; f < times.size(); ++f)
    for (int j = 0; j < clip.point_count(); ++j)
      worst = std::max(worst, (got_shifted[f][static_cast<size_t>(j)] - clip.position(static_cast<int>(f), j)).norm());
  EXPECT_LT(worst, 1e-3) << "worst joint error " << worst << " m over " << times.size() << " frames";
  expect_valid_gltf(out);
}

// A synthesized MediaPipe clip raising the LEFT arm must raise each rig's left arm: no
// left/right or up/down flips.
class CliPoseHumanoid : public ::testing::TestWithParam<std::string> {};

TEST_P(CliPoseHumanoid, RaisingTheLeftArmRaisesTheRigsLeftArm) {
  std::string model_path;
  const std::string dir = test::scratch_dir("humanoid_" + GetParam());
  if (GetParam() == "demo") {
    model_path = dir + "/demo_character.glb";
    ASSERT_TRUE(io::write_file_atomic(model_path, demo::build_humanoid_glb()));
  } else {
    model_path = test::require_data_file("models/gltf/" + GetParam());
  }
  auto model = io::load_gltf(model_path);
  ASSERT_TRUE(model) << model.error().to_string();
  const auto match = keypoints::match_humanoid(model->skeleton);
  ASSERT_TRUE(match.is_humanoid()) << GetParam();

  demo::SyntheticMotion motion;
  motion.kind = demo::SyntheticMotion::Kind::RaiseLeftArm;
  motion.duration_s = 2.0;
  const auto clip = demo::synthesize_mediapipe_clip(motion);
  const std::string kp = dir + "/raise_left.json";
  ASSERT_TRUE(io::write_file_atomic(kp, demo::to_mediapipe_world_json(clip)));
  const std::string out = dir + "/raised.glb";
  const test::CliResult r = test::run_cli({"pose", model_path, kp, "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("mediapipe33 humanoid map"), std::string::npos) << r.output;

  auto posed = io::load_gltf(out);
  ASSERT_TRUE(posed) << posed.error().to_string();
  const double last = posed->animations.back().duration_s();
  const auto frames = last_animation_positions(*posed, {0.0, last});
  const auto& skel = posed->skeleton;
  auto at = [&](size_t f, keypoints::HumanBone b) { return frames[f][static_cast<size_t>(match[b])]; };
  auto arm_tip = [&](size_t f, bool left) {
    using HB = keypoints::HumanBone;
    const HB hand = left ? HB::LeftHand : HB::RightHand;
    if (match[hand] >= 0) return at(f, hand);
    const HB lower = left ? HB::LeftLowerArm : HB::RightLowerArm;
    const HB upper = left ? HB::LeftUpperArm : HB::RightUpperArm;
    const int j = match[lower] >= 0 ? match[lower] : match[upper];
    skeleton::Pose pose;
    skeleton::sample_animation(skel, posed->animations.back(), f == 0 ? 0.0 : last, skeleton::rest_pose(skel), pose);
    const auto world = skeleton::compute_world(skel, pose);
    return math::transform_point(world[static_cast<size_t>(j)], skel.tail_local(j));
  };
  using HB = keypoints::HumanBone;
  const Mat3 axes = *keypoints::humanoid_body_axes(model->skeleton, match);
  const Vec3 up = axes.col(1);
  // Proportions differ wildly (greenman's arms are a third of a human's): measure in arm lengths.
  const double arm_l = (arm_tip(0, true) - at(0, HB::LeftUpperArm)).norm();
  const double arm_r = (arm_tip(0, false) - at(0, HB::RightUpperArm)).norm();
  ASSERT_GT(arm_l, 0.0);
  // Frame 0: both arms hang.
  EXPECT_LT((arm_tip(0, true) - at(0, HB::LeftUpperArm)).dot(up), -0.5 * arm_l) << GetParam();
  EXPECT_LT((arm_tip(0, false) - at(0, HB::RightUpperArm)).dot(up), -0.5 * arm_r) << GetParam();
  // Last frame: the left arm points up, on the rig's left side; the right one still hangs. The
  // side is checked against glTF's fixed convention (a character facing +Z has its left at +X),
  // not against the matcher's own idea of left.
  const Vec3 hip_mid1 = 0.5 * (at(1, HB::LeftUpperLeg) + at(1, HB::RightUpperLeg));
  EXPECT_GT((arm_tip(1, true) - at(1, HB::LeftUpperArm)).dot(up), 0.7 * arm_l) << GetParam();
  EXPECT_GT(arm_tip(1, true).x() - hip_mid1.x(), 0.0) << GetParam();
  EXPECT_LT((arm_tip(1, false) - at(1, HB::RightUpperArm)).dot(up), -0.5 * arm_r) << GetParam();
  EXPECT_LT(arm_tip(1, false).x() - hip_mid1.x(), 0.0) << GetParam();
  // The subject stands still: the rig's hips stay at their rest height (root placement and
  // subject-to-rig scale), and its hip midpoint over the subject's (x, z) origin.
  const auto rest = skeleton::joint_positions(model->skeleton, skeleton::rest_pose(model->skeleton));
  auto rest_at = [&](HB b) { return rest[static_cast<size_t>(match[b])]; };
  const Vec3 rest_mid = 0.5 * (rest_at(HB::LeftUpperLeg) + rest_at(HB::RightUpperLeg));
  const Vec3 hip_mid0 = 0.5 * (at(0, HB::LeftUpperLeg) + at(0, HB::RightUpperLeg));
  const double leg = (rest_at(HB::LeftUpperLeg) - rest_at(HB::LeftLowerLeg)).norm() * 2.0;
  EXPECT_NEAR(hip_mid0.y(), rest_mid.y(), 0.15 * leg) << GetParam();
  EXPECT_NEAR(hip_mid0.x(), 0.0, 0.05 * leg) << GetParam();
  // A full-size humanoid's raised hand is above its head.
  if (GetParam() != "greenman.glb") {
    EXPECT_GT((arm_tip(1, true) - at(1, HB::Head)).dot(up), 0.0) << GetParam();
  }
  expect_valid_gltf(out);
}

INSTANTIATE_TEST_SUITE_P(Models, CliPoseHumanoid,
                         ::testing::Values("demo", "CesiumMan.glb", "RiggedFigure.glb", "robot_quaternius.glb",
                                           "girl.glb", "greenman.glb"),
                         [](const auto& param_info) {
                           std::string n = param_info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

// Real tracker output: video2bvh's Human3.6M-17 lifter keypoints of a dance (millimetres, z up)
// pose a humanoid through the built-in h36m17 map; the result validates and stays upright.
TEST(CliPose, RealH36MNpyKeypointsPoseAHumanoid) {
  const std::string npy = test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy");
  const std::string model = test::require_data_file("models/gltf/CesiumMan.glb");
  const std::string out = test::scratch_dir("cxk") + "/cxk_cesium.glb";
  const test::CliResult r = test::run_cli(
      {"pose", model, npy, "--layout", "h36m17", "--units", "mm", "--up", "+z", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("posed 900 frames"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("h36m17 humanoid map"), std::string::npos) << r.output;
  auto posed = io::load_gltf(out);
  ASSERT_TRUE(posed) << posed.error().to_string();
  const auto match = keypoints::match_humanoid(posed->skeleton);
  std::vector<double> times;
  for (int f = 0; f < 900; f += 60) times.push_back(f / 30.0);
  const auto frames = last_animation_positions(*posed, times);
  for (size_t f = 0; f < frames.size(); ++f) {
    const Vec3 head = frames[f][static_cast<size_t>(match[keypoints::HumanBone::Head])];
    const Vec3 hips = frames[f][static_cast<size_t>(match[keypoints::HumanBone::Hips])];
    const Vec3 lfoot = frames[f][static_cast<size_t>(match[keypoints::HumanBone::LeftFoot])];
    EXPECT_GT(head.y(), hips.y()) << "frame " << f * 60;
    EXPECT_GT(hips.y(), lfoot.y()) << "frame " << f * 60;
    ASSERT_TRUE(head.allFinite());
  }
  expect_valid_gltf(out);
  // A 2D array is refused clearly.
  const test::CliResult r2 = test::run_cli(
      {"pose", model, test::require_data_file("keypoints/video2bvh_cxk/2d_pose.npy"), "-o", out + ".2d.glb"});
  EXPECT_EQ(r2.exit_code, 69) << r2.output;
  EXPECT_NE(r2.output.find("2D points"), std::string::npos) << r2.output;
}

// BVH as model and as keypoints: a CMU clip solved back onto its own skeleton and written as
// BVH reproduces its joint positions within 0.1 mm on every frame.
TEST(CliPose, BvhToKeyrigToBvhKeepsJointPositions) {
  const std::string src = test::require_data_file("bvh/cmu/02_01.bvh");
  const std::string out = test::scratch_dir("bvh_self") + "/02_01_solved.bvh";
  const test::CliResult r = test::run_cli({"pose", src, src, "--units", "0.056444", "--filter", "none", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  io::BvhReadOptions in_opts;
  in_opts.metres_per_unit = 0.056444;
  auto a = io::read_bvh(src, in_opts);
  auto b = io::read_bvh(out);  // written in centimetres, the writer's default
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->frame_count, b->frame_count);
  const auto pa = io::bvh_frame_poses(*a);
  const auto pb = io::bvh_frame_poses(*b);
  double worst = 0.0;
  for (size_t f = 0; f < pa.size(); ++f) {
    const auto xa = skeleton::joint_positions(a->skeleton, pa[f]);
    const auto xb = skeleton::joint_positions(b->skeleton, pb[f]);
    for (int j = 0; j < a->skeleton.joint_count(); ++j) {
      const int k = b->skeleton.find(a->skeleton.name(j));
      ASSERT_GE(k, 0) << a->skeleton.name(j);
      worst = std::max(worst, (xa[static_cast<size_t>(j)] - xb[static_cast<size_t>(k)]).norm());
    }
  }
  EXPECT_LT(worst, 1e-4) << "worst joint error " << worst << " m";
}

// A Bandai Namco mocap clip (its rest pose lies flat) retargeted onto a glTF humanoid.
TEST(CliPose, BvhClipRetargetsOntoAGltfHumanoid) {
  const std::string src = test::require_data_file("bvh/bandai_namco/dataset-1_walk_normal_001.bvh");
  const std::string model = test::require_data_file("models/gltf/CesiumMan.glb");
  const std::string out = test::scratch_dir("bvh_gltf") + "/walk.glb";
  const test::CliResult r = test::run_cli({"pose", model, src, "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("h36m17 humanoid map"), std::string::npos) << r.output;
  auto posed = io::load_gltf(out);
  ASSERT_TRUE(posed);
  const auto match = keypoints::match_humanoid(posed->skeleton);
  const auto frames = last_animation_positions(*posed, {0.0, 2.0, 4.0});
  for (const auto& p : frames) {
    EXPECT_GT(p[static_cast<size_t>(match[keypoints::HumanBone::Head])].y(),
              p[static_cast<size_t>(match[keypoints::HumanBone::Hips])].y());
    EXPECT_GT(p[static_cast<size_t>(match[keypoints::HumanBone::Hips])].y(),
              p[static_cast<size_t>(match[keypoints::HumanBone::LeftFoot])].y());
  }
  expect_valid_gltf(out);
}

// --filter: the default (offline), stream and none each print what the cleaning did; a bad mode
// is a usage error.
TEST(CliPose, FilterModesReportTheirCleaning) {
  const std::string src = test::require_data_file("bvh/cmu/02_01.bvh");
  const std::string dir = test::scratch_dir("filter_modes");
  const test::CliResult def = test::run_cli({"pose", src, src, "--units", "0.056444", "-o", dir + "/offline.bvh"});
  ASSERT_EQ(def.exit_code, 0) << def.output;
  EXPECT_NE(def.output.find("offline cleaning: "), std::string::npos) << def.output;
  EXPECT_NE(def.output.find("zero-phase smoothing at 120 fps"), std::string::npos) << def.output;
  const test::CliResult st =
      test::run_cli({"pose", src, src, "--units", "0.056444", "--filter", "stream", "-o", dir + "/stream.bvh"});
  ASSERT_EQ(st.exit_code, 0) << st.output;
  EXPECT_NE(st.output.find("stream cleaning: "), std::string::npos) << st.output;
  const test::CliResult none =
      test::run_cli({"pose", src, src, "--units", "0.056444", "--filter", "none", "-o", dir + "/none.bvh"});
  ASSERT_EQ(none.exit_code, 0) << none.output;
  EXPECT_NE(none.output.find("no cleaning"), std::string::npos) << none.output;
  const test::CliResult bad = test::run_cli({"pose", src, src, "--filter", "fast", "-o", dir + "/bad.bvh"});
  EXPECT_EQ(bad.exit_code, 64) << bad.output;
}

// Mocap markers have no built-in map: without --map the error says to write one.
TEST(CliPose, MarkerFilesWithoutAMapSayToWriteOne) {
  const std::string model = test::require_data_file("models/gltf/CesiumMan.glb");
  for (const std::string& markers :
       {test::require_data_file("c3d/Vicon.c3d"), test::fixture("good/trc/walk_opensim.trc")}) {
    const std::string out = test::scratch_dir("markers_nomap") + "/out.glb";
    const test::CliResult r = test::run_cli({"pose", model, markers, "-o", out});
    EXPECT_EQ(r.exit_code, 65) << r.output;
    EXPECT_NE(r.output.find("write a map"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(markers), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

// A real Vicon capture through marker clusters (tests/data/good/map/vicon_daphnee_cesiumman.map.json:
// pelvis, thorax, right upper arm, forearm and hand clusters): the output validates, the rig is in
// its rest pose at the calibration frame, and each cluster bone then turns by its markers'
// best-fit rotation, checked against an independent Kabsch fit (Eigen SVD) of the same markers.
TEST(CliPose, ViconC3dThroughMarkerClustersPosesCesiumMan) {
  const std::string c3d = test::require_data_file("c3d/Vicon.c3d");
  const std::string model = test::require_data_file("models/gltf/CesiumMan.glb");
  const std::string map = test::fixture("good/map/vicon_daphnee_cesiumman.map.json");
  const std::string out = test::scratch_dir("vicon") + "/vicon_cesium.glb";
  const test::CliResult r = test::run_cli({"pose", model, c3d, "--map", map, "--filter", "none", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("posed 580 frames"), std::string::npos) << r.output;
  expect_valid_gltf(out);
  auto posed = io::load_gltf(out);
  ASSERT_TRUE(posed) << posed.error().to_string();
  auto clip = io::read_keypoints(c3d);
  ASSERT_TRUE(clip);
  const skeleton::Skeleton& skel = posed->skeleton;
  const std::pair<const char*, std::vector<const char*>> bones[] = {
      {"torso_joint_3", {"Daphnee:STER", "Daphnee:XIPH", "Daphnee:T1", "Daphnee:T10", "Daphnee:STERr", "Daphnee:STERl"}},
      {"Skeleton_arm_joint_R", {"Daphnee:DELT", "Daphnee:ARMl", "Daphnee:ARMm", "Daphnee:ARMp_up", "Daphnee:ARMp_do"}},
      {"Skeleton_arm_joint_R__3_", {"Daphnee:WRIST", "Daphnee:INDEX", "Daphnee:LASTC", "Daphnee:MEDH", "Daphnee:LATH"}},
  };
  const std::vector<int> frames = {0, 150, 300, 579};
  skeleton::Pose pose;
  int checked = 0;
  for (int f : frames) {
    skeleton::sample_animation(skel, posed->animations.back(), f / 100.0, skeleton::rest_pose(skel), pose);
    const auto world = skeleton::compute_world(skel, pose);
    for (const auto& [joint, markers] : bones) {
      const int j = skel.find(joint);
      ASSERT_GE(j, 0) << joint;
      // Kabsch from frame 0 to frame f, skipping frames where a marker is unseen.
      bool seen = true;
      std::vector<Vec3> a, b;
      for (const char* m : markers) {
        const int p = clip->find(m);
        ASSERT_GE(p, 0) << m;
        seen = seen && clip->conf(0, p) > 0 && clip->conf(f, p) > 0;
        a.push_back(clip->position(0, p));
        b.push_back(clip->position(f, p));
      }
      if (!seen) continue;
      Vec3 ca = Vec3::Zero(), cb = Vec3::Zero();
      for (size_t i = 0; i < a.size(); ++i) ca += a[i], cb += b[i];
      ca /= double(a.size());
      cb /= double(b.size());
      Mat3 h = Mat3::Zero();
      for (size_t i = 0; i < a.size(); ++i) h += (b[i] - cb) * (a[i] - ca).transpose();
      Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Mat3 d = Mat3::Identity();
      d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
      const Mat3 kabsch = svd.matrixU() * d * svd.matrixV().transpose();
      const Mat3 rest = skel.rest_world()[static_cast<size_t>(j)].topLeftCorner<3, 3>();
      const Mat3 want = kabsch * rest;
      const Mat3 got = world[static_cast<size_t>(j)].topLeftCorner<3, 3>();
      const double angle = Eigen::AngleAxisd(Mat3(want.transpose() * got)).angle();
      // Measured: within 0.006 rad of Kabsch. Pair weights |d|² make the solver's fit close to,
      // not identical with, Kabsch on real (non-rigid: skin motion) clusters; float32 storage
      // adds ~1e-7.
      EXPECT_LT(angle, f == 0 ? 1e-5 : 0.015) << joint << " frame " << f;
      ++checked;
    }
  }
  EXPECT_GE(checked, 9);
}

// The TRC fixture's pelvis translates without turning (X forward 12.5 mm per frame, Y up and down
// 2 mm): through a pelvis cluster the hips keep their rest orientation and the root follows.
TEST(CliPose, TrcPelvisClusterTranslatesTheRoot) {
  const std::string model = test::require_data_file("models/gltf/CesiumMan.glb");
  const std::string dir = test::scratch_dir("trc_pose");
  const std::string map = dir + "/pelvis.map.json";
  ASSERT_TRUE(io::write_file_atomic(map, R"({"format": "keyrig.map", "version": 1, "root": "Skeleton_torso_joint_1",
    "joints": [{"joint": "Skeleton_torso_joint_1", "point": ["RASI", "LASI", "RPSI", "LPSI"],
                "cluster": ["RASI", "LASI", "RPSI", "LPSI"]}]})"));
  const std::string out = dir + "/walk.glb";
  const test::CliResult r =
      test::run_cli({"pose", model, test::fixture("good/trc/walk_opensim.trc"), "--map", map, "--filter", "none", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_valid_gltf(out);
  auto posed = io::load_gltf(out);
  ASSERT_TRUE(posed);
  const int hips = posed->skeleton.find("Skeleton_torso_joint_1");
  const auto& times = posed->animations.back().key_times();
  ASSERT_EQ(times.size(), 5u);
  std::vector<Vec3> root;
  skeleton::Pose pose;
  for (double t : times) {
    skeleton::sample_animation(posed->skeleton, posed->animations.back(), t, skeleton::rest_pose(posed->skeleton), pose);
    const auto world = skeleton::compute_world(posed->skeleton, pose);
    const math::Quat q = math::rotation_of(world[static_cast<size_t>(hips)]);
    const math::Quat q0 = math::rotation_of(posed->skeleton.rest_world()[static_cast<size_t>(hips)]);
    EXPECT_LT(math::angle_of(q0.conjugate() * q), 1e-5);
    root.push_back(math::translation_of(world[static_cast<size_t>(hips)]));
  }
  // Frame 3 has LHEE missing (not in the cluster): the root still moves 12.5 mm per frame in x.
  for (size_t f = 1; f < root.size(); ++f) {
    EXPECT_NEAR(root[f].x() - root[f - 1].x(), 0.0125, 1e-5) << f;
    EXPECT_NEAR(std::abs(root[f].y() - root[f - 1].y()), 0.002, 1e-5) << f;
    EXPECT_NEAR(root[f].z() - root[f - 1].z(), 0.0, 1e-5) << f;
  }
}

// README: `keyrig pose CLIP.bvh KEYPOINTS -o OUT.bvh`, with no flag, on real BVH files: CMU (its
// hands and head end in zero-length bones), Bandai Namco (its rest pose lies flat) and video2bvh
// (Z-up, mm). The result stands on the floor, head up, left hand on the subject's left.
TEST(CliPose, RealBvhSkeletonsAreRigsWithNoFlag) {
  const std::string dir = test::scratch_dir("bvh_rigs");
  const std::string kp = dir + "/wave.json";
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip();
  ASSERT_TRUE(io::write_file_atomic(kp, demo::to_mediapipe_world_json(clip)));
  for (const char* rel : {"bvh/cmu/02_01.bvh", "bvh/bandai_namco/dataset-1_walk_normal_001.bvh",
                          "keypoints/video2bvh_cxk/cxk.bvh"}) {
    SCOPED_TRACE(rel);
    const std::string out = dir + "/" + std::filesystem::path(rel).stem().string() + ".bvh";
    const test::CliResult r = test::run_cli({"pose", test::require_data_file(rel), kp, "-o", out});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    auto b = io::read_bvh(out);  // centimetres, +Y up: the writer's
    ASSERT_TRUE(b) << b.error().to_string();
    ASSERT_EQ(b->frame_count, clip.frame_count());
    const auto match = keypoints::match_humanoid(b->skeleton);
    ASSERT_TRUE(match.is_humanoid());
    using keypoints::HumanBone;
    const auto poses = io::bvh_frame_poses(*b);
    for (size_t f = 0; f < poses.size(); f += 10) {
      const auto x = skeleton::joint_positions(b->skeleton, poses[f]);
      auto at = [&](HumanBone h) { return x[static_cast<size_t>(match[h])]; };
      double lowest = 1e9;
      for (const auto& p : x) lowest = std::min(lowest, p.y());
      // Toes on the floor; video2bvh's skeleton has none: its ankles stand 8% of the leg above it.
      const bool toes = match[HumanBone::LeftToes] >= 0;
      EXPECT_NEAR(lowest, toes ? 0.0 : 0.07, 0.03) << "frame " << f;
      EXPECT_GT(at(HumanBone::Head).y() - at(HumanBone::Hips).y(), 0.35) << "frame " << f;
      // The subject faces +Z with its left at +X (demo/synthetic_clip.hpp).
      EXPECT_GT(at(HumanBone::LeftHand).x(), at(HumanBone::RightHand).x()) << "frame " << f;
      EXPECT_GT(at(HumanBone::LeftUpperLeg).x(), at(HumanBone::RightUpperLeg).x()) << "frame " << f;
    }
  }
}
