#include <gtest/gtest.h>

#include "keyrig/io/bvh.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/pipeline/bvh_rest.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "support/data_dir.hpp"

using namespace keyrig;

namespace {

io::BvhClip read_raw(const std::string& rel) {
  io::BvhReadOptions o;
  o.metres_per_unit = 1.0;
  auto b = io::read_bvh(test::require_data_file(rel), o);
  EXPECT_TRUE(b) << b.error().to_string();
  return b ? std::move(*b) : io::BvhClip{};
}

}  // namespace

TEST(BvhUp, ReadFromTheSpineAtRestOrInFrameZero) {
  const auto cmu = pipeline::guess_bvh_up(read_raw("bvh/cmu/02_01.bvh"));
  EXPECT_EQ(cmu.up, "+y") << cmu.reason;
  EXPECT_NE(cmu.reason.find("at rest"), std::string::npos) << cmu.reason;
  const auto cxk = pipeline::guess_bvh_up(read_raw("keypoints/video2bvh_cxk/cxk.bvh"));  // SOURCES.md: z up
  EXPECT_EQ(cxk.up, "+z") << cxk.reason;
  // Bandai Namco's rest spine lies along X; frame 0 stands along +Y.
  const auto bandai = pipeline::guess_bvh_up(read_raw("bvh/bandai_namco/dataset-1_walk_normal_001.bvh"));
  EXPECT_EQ(bandai.up, "+y") << bandai.reason;
  EXPECT_NE(bandai.reason.find("frame 0"), std::string::npos) << bandai.reason;
}

TEST(BvhRigSkeleton, AFlatRestPoseIsReplacedByAStandingFrame) {
  io::BvhReadOptions cm;
  auto bandai = io::read_bvh(test::require_data_file("bvh/bandai_namco/dataset-1_walk_normal_001.bvh"), cm);
  ASSERT_TRUE(bandai) << bandai.error().to_string();
  ASSERT_FALSE(keypoints::match_humanoid(bandai->skeleton).upright);
  std::string note;
  auto rig = pipeline::bvh_rig_skeleton(*bandai, &note);
  ASSERT_TRUE(rig) << rig.error().to_string();
  const auto at = note.find("takes frame ");
  ASSERT_NE(at, std::string::npos) << note;
  const int frame = std::stoi(note.substr(at + 12));
  const auto match = keypoints::match_humanoid(*rig);
  EXPECT_TRUE(match.is_humanoid());
  // The walk starts mid-stride (frame 0's left knee is bent 60°); the chosen frame's legs are
  // nearly straight.
  for (bool left : {true, false}) {
    using keypoints::HumanBone;
    auto pos = [&](HumanBone b) { return math::translation_of(rig->rest_world()[static_cast<size_t>(match[b])]); };
    const math::Vec3 u = pos(left ? HumanBone::LeftUpperLeg : HumanBone::RightUpperLeg);
    const math::Vec3 k = pos(left ? HumanBone::LeftLowerLeg : HumanBone::RightLowerLeg);
    const math::Vec3 f = pos(left ? HumanBone::LeftFoot : HumanBone::RightFoot);
    EXPECT_GT((f - u).norm() / ((k - u).norm() + (f - k).norm()), 0.98) << note;
  }
  // The same joints on the same offsets (not moved with the frame: its hips are metres from the
  // origin there), turned as in that frame up to one turn about +Y that makes the rig face +Z; the
  // animation's frames keep their meaning (the same FK).
  ASSERT_EQ(rig->names(), bandai->skeleton.names());
  ASSERT_EQ(rig->parents(), bandai->skeleton.parents());
  const auto chosen = io::bvh_frame_poses(*bandai)[static_cast<size_t>(frame)];
  const auto world_at = skeleton::compute_world(bandai->skeleton, chosen);
  const auto on_rig = skeleton::compute_world(*rig, chosen);
  const math::Quat yaw = math::rotation_of(rig->rest_world()[0]) * math::rotation_of(world_at[0]).conjugate();
  EXPECT_LT((yaw * math::Vec3::UnitY() - math::Vec3::UnitY()).norm(), 1e-9);  // a turn about +Y
  for (int j = 0; j < rig->joint_count(); ++j) {
    const auto uj = static_cast<size_t>(j);
    const math::Vec3 offset = bandai->skeleton.rest_local(j).translation;  // a root's turns with it
    EXPECT_LT((rig->rest_local(j).translation - (j == 0 ? math::Vec3(yaw * offset) : offset)).norm(), 1e-12);
    EXPECT_LT(math::rotation_of(rig->rest_world()[uj]).angularDistance(yaw * math::rotation_of(world_at[uj])), 1e-9)
        << rig->name(j);
    EXPECT_TRUE(on_rig[uj].isApprox(world_at[uj], 1e-12)) << rig->name(j);
  }
  const auto axes = keypoints::humanoid_body_axes(*rig, match);
  ASSERT_TRUE(axes);
  EXPECT_GT(axes->col(2).z(), 0.99);  // forward
  const double hips_z = math::translation_of(rig->rest_world()[static_cast<size_t>(rig->find("Hips"))]).z();
  EXPECT_LT(std::abs(hips_z), 0.1);

  // A rest pose that stands is kept as it is (CMU's T-pose).
  auto cmu = io::read_bvh(test::require_data_file("bvh/cmu/02_01.bvh"), cm);
  ASSERT_TRUE(cmu);
  note.clear();
  auto same = pipeline::bvh_rig_skeleton(*cmu, &note);
  ASSERT_TRUE(same);
  EXPECT_TRUE(note.empty()) << note;
  for (int j = 0; j < same->joint_count(); ++j)
    EXPECT_TRUE(same->rest_world()[static_cast<size_t>(j)].isApprox(cmu->skeleton.rest_world()[static_cast<size_t>(j)]));
}

namespace {

// A minimal humanoid-named BVH: the spine (Hips → Spine → Neck) along `spine`, each leg along
// `leg`, arms sideways along X; one frame of zero rotations.
io::BvhClip tiny(const math::Vec3& spine, const math::Vec3& leg) {
  auto v = [](const math::Vec3& d) {
    return std::to_string(d.x()) + " " + std::to_string(d.y()) + " " + std::to_string(d.z());
  };
  std::string s = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  s += "JOINT Spine\n{\nOFFSET " + v(spine * 20) + "\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  s += "JOINT Neck\n{\nOFFSET " + v(spine * 25) + "\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  s += "JOINT Head\n{\nOFFSET " + v(spine * 10) + "\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET " +
       v(spine * 10) + "\n}\n}\n";
  for (const char* side : {"Left", "Right"}) {
    const double x = side[0] == 'L' ? 1.0 : -1.0;
    s += std::string("JOINT ") + side + "Arm\n{\nOFFSET " + v(math::Vec3(15 * x, 0, 0)) +
         "\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT " + side + "ForeArm\n{\nOFFSET " + v(math::Vec3(25 * x, 0, 0)) +
         "\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET " + v(math::Vec3(20 * x, 0, 0)) + "\n}\n}\n}\n";
  }
  s += "}\n}\n";  // Neck, Spine
  for (const char* side : {"Left", "Right"}) {
    const double x = side[0] == 'L' ? 1.0 : -1.0;
    s += std::string("JOINT ") + side + "UpLeg\n{\nOFFSET " + v(math::Vec3(10 * x, 0, 0)) +
         "\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT " + side + "Leg\n{\nOFFSET " + v(leg * 40) +
         "\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT " + side + "Foot\n{\nOFFSET " + v(leg * 40) +
         "\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 0 10\n}\n}\n}\n}\n";
  }
  s += "}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n";
  for (int c = 0; c < 6 + 3 * 3 + 3 * 4 + 3 * 6; ++c) s += "0 ";
  s += "\n";
  const auto* b = reinterpret_cast<const std::byte*>(s.data());
  io::BvhReadOptions o;
  o.metres_per_unit = 1.0;
  auto clip = io::read_bvh_from_memory(std::span<const std::byte>(b, s.size()), "tiny.bvh", o);
  EXPECT_TRUE(clip) << clip.error().to_string();
  return clip ? std::move(*clip) : io::BvhClip{};
}

}  // namespace

TEST(BvhUp, TheLegsMustHangAgainstTheSpine) {
  const math::Vec3 Y = math::Vec3::UnitY(), Z = math::Vec3::UnitZ();
  EXPECT_EQ(pipeline::guess_bvh_up(tiny(Y, -Y)).up, "+y");
  const auto zup = pipeline::guess_bvh_up(tiny(Z, -Z));
  EXPECT_EQ(zup.up, "+z") << zup.reason;
  EXPECT_TRUE(zup.from_rest);
  // A Y-up quadruped facing +Z: its spine runs along +Z but its legs hang down -Y: not Z-up.
  const auto quad = pipeline::guess_bvh_up(tiny(Z, -Y));
  EXPECT_EQ(quad.up, "+y") << quad.reason;
  EXPECT_FALSE(quad.from_rest) << quad.reason;
}
