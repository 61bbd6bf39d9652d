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
  // The same joints on the same offsets, turned as in that frame (not moved with it: its hips are
  // metres from the origin there); the animation's frames keep their meaning (the same FK).
  ASSERT_EQ(rig->names(), bandai->skeleton.names());
  ASSERT_EQ(rig->parents(), bandai->skeleton.parents());
  const auto frame0 = io::bvh_frame_poses(*bandai)[static_cast<size_t>(frame)];
  const auto world0 = skeleton::compute_world(bandai->skeleton, frame0);
  const auto on_rig = skeleton::compute_world(*rig, frame0);
  for (int j = 0; j < rig->joint_count(); ++j) {
    const auto uj = static_cast<size_t>(j);
    EXPECT_LT((rig->rest_local(j).translation - bandai->skeleton.rest_local(j).translation).norm(), 1e-12);
    EXPECT_LT(math::rotation_of(rig->rest_world()[uj]).angularDistance(math::rotation_of(world0[uj])), 1e-9)
        << rig->name(j);
    EXPECT_TRUE(on_rig[uj].isApprox(world0[uj], 1e-12)) << rig->name(j);
  }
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
