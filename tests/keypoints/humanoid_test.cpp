#include <gtest/gtest.h>

#include "keyrig/keypoints/humanoid.hpp"

#include "keyrig/io/bvh.hpp"
#include "support/data_dir.hpp"

using namespace keyrig;
using namespace keyrig::keypoints;

namespace {

// Builds a humanoid-shaped skeleton from (name, parent name, offset) rows.
skeleton::Skeleton build(const std::vector<std::tuple<std::string, std::string, math::Vec3>>& rows) {
  skeleton::SkeletonDesc d;
  for (const auto& [name, parent, offset] : rows) {
    skeleton::JointDesc j;
    j.name = name;
    for (size_t i = 0; i < d.joints.size(); ++i)
      if (d.joints[i].name == parent) j.parent = static_cast<int>(i);
    j.rest_local.translation = offset;
    d.joints.push_back(j);
  }
  auto s = skeleton::build_skeleton(d);
  EXPECT_TRUE(s) << s.error().to_string();
  return *s;
}

using V = math::Vec3;

std::vector<std::tuple<std::string, std::string, V>> family(const std::string& hips, const std::string& spine,
                                                           const std::string& chest, const std::string& neck,
                                                           const std::string& head,
                                                           const std::array<std::string, 8>& left,
                                                           const std::array<std::string, 8>& right) {
  // left/right: shoulder, upperarm, lowerarm, hand, upperleg, lowerleg, foot, toes
  std::vector<std::tuple<std::string, std::string, V>> r = {
      {hips, "", V(0, 1, 0)}, {spine, hips, V(0, 0.1, 0)}, {chest, spine, V(0, 0.2, 0)},
      {neck, chest, V(0, 0.2, 0)}, {head, neck, V(0, 0.1, 0)}};
  for (int s = 0; s < 2; ++s) {
    const auto& n = s == 0 ? left : right;
    const double x = s == 0 ? 1.0 : -1.0;
    r.push_back({n[0], chest, V(0.05 * x, 0.15, 0)});
    r.push_back({n[1], n[0], V(0.1 * x, 0, 0)});
    r.push_back({n[2], n[1], V(0.25 * x, 0, 0)});
    r.push_back({n[3], n[2], V(0.25 * x, 0, 0)});
    r.push_back({n[4], hips, V(0.1 * x, -0.05, 0)});
    r.push_back({n[5], n[4], V(0, -0.4, 0)});
    r.push_back({n[6], n[5], V(0, -0.4, 0)});
    r.push_back({n[7], n[6], V(0, -0.05, 0.1)});
  }
  return r;
}

void expect_full_match(const skeleton::Skeleton& s, const std::string& upper_arm_l, const std::string& toes_r) {
  const HumanoidMatch m = match_humanoid(s);
  EXPECT_TRUE(m.is_humanoid());
  EXPECT_EQ(m.found_count(), kHumanBoneCount);
  ASSERT_GE(m[HumanBone::LeftUpperArm], 0);
  EXPECT_EQ(s.name(m[HumanBone::LeftUpperArm]), upper_arm_l);
  ASSERT_GE(m[HumanBone::RightToes], 0);
  EXPECT_EQ(s.name(m[HumanBone::RightToes]), toes_r);
}

}  // namespace

TEST(Humanoid, MatchesMixamoNames) {
  const auto s = build(family("mixamorig:Hips", "mixamorig:Spine", "mixamorig:Spine2", "mixamorig:Neck",
                              "mixamorig:Head",
                              {"mixamorig:LeftShoulder", "mixamorig:LeftArm", "mixamorig:LeftForeArm",
                               "mixamorig:LeftHand", "mixamorig:LeftUpLeg", "mixamorig:LeftLeg",
                               "mixamorig:LeftFoot", "mixamorig:LeftToeBase"},
                              {"mixamorig:RightShoulder", "mixamorig:RightArm", "mixamorig:RightForeArm",
                               "mixamorig:RightHand", "mixamorig:RightUpLeg", "mixamorig:RightLeg",
                               "mixamorig:RightFoot", "mixamorig:RightToeBase"}));
  expect_full_match(s, "mixamorig:LeftArm", "mixamorig:RightToeBase");
}

TEST(Humanoid, MatchesBlenderDotLNames) {
  const auto s = build(family("pelvis", "spine", "chest", "neck", "head",
                              {"shoulder.L", "upper_arm.L", "forearm.L", "hand.L", "thigh.L", "shin.L", "foot.L", "toe.L"},
                              {"shoulder.R", "upper_arm.R", "forearm.R", "hand.R", "thigh.R", "shin.R", "foot.R", "toe.R"}));
  expect_full_match(s, "upper_arm.L", "toe.R");
}

TEST(Humanoid, MatchesBandaiAndVrmNames) {
  const auto b = build(family("Hips", "Spine", "Chest", "Neck", "Head",
                              {"Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L", "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L"},
                              {"Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R", "UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R"}));
  expect_full_match(b, "UpperArm_L", "Toes_R");
  const auto v = build(family("J_Bip_C_Hips", "J_Bip_C_Spine", "J_Bip_C_Chest", "J_Bip_C_Neck", "J_Bip_C_Head",
                              {"J_Bip_L_Shoulder", "J_Bip_L_UpperArm", "J_Bip_L_LowerArm", "J_Bip_L_Hand",
                               "J_Bip_L_UpperLeg", "J_Bip_L_LowerLeg", "J_Bip_L_Foot", "J_Bip_L_ToeBase"},
                              {"J_Bip_R_Shoulder", "J_Bip_R_UpperArm", "J_Bip_R_LowerArm", "J_Bip_R_Hand",
                               "J_Bip_R_UpperLeg", "J_Bip_R_LowerLeg", "J_Bip_R_Foot", "J_Bip_R_ToeBase"}));
  expect_full_match(v, "J_Bip_L_UpperArm", "J_Bip_R_ToeBase");
}

// Bandai Namco's BVH rest pose lays every bone along its parent's X axis: the thigh lies sideways
// at rest, like a pelvis-to-hip bone (CMU's LHipJoint), but as long as the shin. It is the upper
// leg; dropping it shifted the leg by one joint (hip keypoint at the knee, knees bending back).
TEST(Humanoid, ASidewaysRestThighAsLongAsTheShinIsTheUpperLeg) {
  auto bvh = io::read_bvh(test::require_data_file("bvh/bandai_namco/dataset-1_walk_normal_001.bvh"), {});
  ASSERT_TRUE(bvh) << bvh.error().to_string();
  const HumanoidMatch m = match_humanoid(bvh->skeleton);
  for (const auto& [bone, name] : {std::pair{HumanBone::LeftUpperLeg, "UpperLeg_L"}, std::pair{HumanBone::LeftLowerLeg, "LowerLeg_L"},
                                   std::pair{HumanBone::LeftFoot, "Foot_L"}, std::pair{HumanBone::RightUpperLeg, "UpperLeg_R"},
                                   std::pair{HumanBone::RightToes, "Toes_R"}}) {
    ASSERT_GE(m[bone], 0) << name;
    EXPECT_EQ(bvh->skeleton.name(m[bone]), name);
  }
  // CMU's short sideways LHipJoint is still skipped.
  auto cmu = io::read_bvh(test::require_data_file("bvh/cmu/02_01.bvh"), {});
  ASSERT_TRUE(cmu) << cmu.error().to_string();
  const HumanoidMatch c = match_humanoid(cmu->skeleton);
  ASSERT_GE(c[HumanBone::LeftUpperLeg], 0);
  EXPECT_EQ(cmu->skeleton.name(c[HumanBone::LeftUpperLeg]), "LeftUpLeg");
}

TEST(Humanoid, LeftAndRightAreNotSwapped) {
  const auto s = build(family("Hips", "Spine", "Chest", "Neck", "Head",
                              {"LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToe"},
                              {"RightShoulder", "RightArm", "RightForeArm", "RightHand", "RightUpLeg", "RightLeg", "RightFoot", "RightToe"}));
  const auto m = match_humanoid(s);
  EXPECT_EQ(s.name(m[HumanBone::LeftHand]), "LeftHand");
  EXPECT_EQ(s.name(m[HumanBone::RightHand]), "RightHand");
  EXPECT_EQ(s.name(m[HumanBone::LeftLowerLeg]), "LeftLeg");
  EXPECT_EQ(s.name(m[HumanBone::Spine]), "Spine");
  EXPECT_EQ(s.name(m[HumanBone::Chest]), "Chest");
  // The body frame: left is +X here, up +Y, forward = left × up = +Z.
  const auto axes = humanoid_body_axes(s, m);
  ASSERT_TRUE(axes);
  EXPECT_GT((*axes)(0, 0), 0.99);
  EXPECT_GT((*axes)(1, 1), 0.99);
  EXPECT_GT((*axes)(2, 2), 0.99);
}

TEST(Humanoid, NonHumanoidIsReportedAsSuch) {
  const auto s = build({{"root", "", V(0, 0, 0)}, {"tail1", "root", V(0, 0, -1)}, {"tail2", "tail1", V(0, 0, -1)}});
  EXPECT_FALSE(match_humanoid(s).is_humanoid());
}
