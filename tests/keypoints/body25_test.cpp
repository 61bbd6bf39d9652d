// OpenPose BODY_25: the layout and its built-in humanoid map, checked by solving points
// synthesized from a posed humanoid back onto the same rig.
#include <gtest/gtest.h>

#include <cmath>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/keypoints/layouts.hpp"
#include "keyrig/math/rotation.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/solve/solve.hpp"

namespace keyrig {
namespace {

using keypoints::HumanBone;
using math::Vec3;

TEST(Body25, LayoutNamesAndSides) {
  const auto names = keypoints::layout_name_strings(keypoints::Layout::Body25);
  ASSERT_EQ(names.size(), 25u);
  EXPECT_EQ(keypoints::layout_id(keypoints::Layout::Body25), "body25");
  EXPECT_EQ(keypoints::layout_from_id("body25"), keypoints::Layout::Body25);
  // OpenPose indices: 1 Neck, 2 RShoulder, 5 LShoulder, 8 MidHip, 12 LHip, 19 LBigToe, 24 RHeel.
  EXPECT_EQ(names[1], "neck");
  EXPECT_EQ(names[2], "right_shoulder");
  EXPECT_EQ(names[5], "left_shoulder");
  EXPECT_EQ(names[8], "mid_hip");
  EXPECT_EQ(names[12], "left_hip");
  EXPECT_EQ(names[19], "left_big_toe");
  EXPECT_EQ(names[24], "right_heel");
  // Every left_ point has its right_ twin.
  int left = 0;
  for (const auto& n : names)
    if (n.rfind("left_", 0) == 0) {
      ++left;
      EXPECT_NE(std::find(names.begin(), names.end(), "right_" + n.substr(5)), names.end()) << n;
    }
  EXPECT_EQ(left, 11);
}

// The 25 points of a posed humanoid: joints where OpenPose has them, the neck between the
// shoulders, face points fixed in the head's frame, toes beside the toe joint, heels behind the
// ankle. World frame of the rig (metres, +Y up, facing +Z at rest, left at +X).
keypoints::KeypointClip body25_points(const skeleton::Skeleton& skel, const keypoints::HumanoidMatch& m,
                                      const std::vector<skeleton::Pose>& poses) {
  keypoints::KeypointClip clip;
  clip.layout = "body25";
  clip.names = keypoints::layout_name_strings(keypoints::Layout::Body25);
  clip.fps = 30;
  for (size_t f = 0; f < poses.size(); ++f) {
    const auto world = skeleton::compute_world(skel, poses[f]);
    auto at = [&](HumanBone b) { return math::translation_of(world[static_cast<size_t>(m[b])]); };
    auto in = [&](HumanBone b, const Vec3& local) { return math::transform_point(world[static_cast<size_t>(m[b])], local); };
    clip.times_s.push_back(static_cast<double>(f) / 30.0);
    for (const auto& n : clip.names) {
      const bool l = n.rfind("left_", 0) == 0;
      const double side = l ? 1.0 : -1.0;
      auto S = [&](HumanBone lb, HumanBone rb) { return l ? lb : rb; };
      Vec3 p = Vec3::Zero();
      const std::string part = n.rfind("left_", 0) == 0 ? n.substr(5) : n.rfind("right_", 0) == 0 ? n.substr(6) : n;
      if (n == "nose") p = in(HumanBone::Head, Vec3(0, 0.07, 0.11));
      else if (n == "neck") p = 0.5 * (at(HumanBone::LeftUpperArm) + at(HumanBone::RightUpperArm));
      else if (n == "mid_hip") p = 0.5 * (at(HumanBone::LeftUpperLeg) + at(HumanBone::RightUpperLeg));
      else if (part == "eye") p = in(HumanBone::Head, Vec3(0.03 * side, 0.09, 0.09));
      else if (part == "ear") p = in(HumanBone::Head, Vec3(0.075 * side, 0.07, 0.0));
      else if (part == "shoulder") p = at(S(HumanBone::LeftUpperArm, HumanBone::RightUpperArm));
      else if (part == "elbow") p = at(S(HumanBone::LeftLowerArm, HumanBone::RightLowerArm));
      else if (part == "wrist") p = at(S(HumanBone::LeftHand, HumanBone::RightHand));
      else if (part == "hip") p = at(S(HumanBone::LeftUpperLeg, HumanBone::RightUpperLeg));
      else if (part == "knee") p = at(S(HumanBone::LeftLowerLeg, HumanBone::RightLowerLeg));
      else if (part == "ankle") p = at(S(HumanBone::LeftFoot, HumanBone::RightFoot));
      // Big and small toe either side of the toe joint (their mean is the joint), in the toe's frame.
      else if (part == "big_toe") p = in(S(HumanBone::LeftToes, HumanBone::RightToes), Vec3(-0.02 * side, 0, 0.01));
      else if (part == "small_toe") p = in(S(HumanBone::LeftToes, HumanBone::RightToes), Vec3(0.02 * side, 0, -0.01));
      else if (part == "heel") p = in(S(HumanBone::LeftFoot, HumanBone::RightFoot), Vec3(0, -0.06, -0.03));
      else ADD_FAILURE() << "unhandled point " << n;
      clip.positions.push_back(p);
      clip.confidence.push_back(1.0f);
    }
  }
  return clip;
}

Vec3 bone_dir(const std::vector<math::Mat4>& w, int a, int b) {
  return (math::translation_of(w[static_cast<size_t>(b)]) - math::translation_of(w[static_cast<size_t>(a)])).normalized();
}

TEST(Body25, BuiltInMapReproducesBoneDirectionsOfAPosedHumanoid) {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(skel) << skel.error().to_string();
  const auto match = keypoints::match_humanoid(*skel);
  ASSERT_TRUE(match.is_humanoid());
  // A pose with non-symmetric rotations on both arms, both legs, the spine and the head.
  skeleton::Pose posed = skeleton::rest_pose(*skel);
  auto rot = [&](HumanBone b, double deg, Vec3 axis) {
    auto& t = posed.local[static_cast<size_t>(match[b])];
    t.rotation = (math::Quat(Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized())) * t.rotation).normalized();
  };
  rot(HumanBone::Hips, 25, Vec3(0.2, 1, 0.1));
  rot(HumanBone::Chest, 15, Vec3(0.3, 1, -0.2));
  rot(HumanBone::Head, 20, Vec3(1, 0.5, 0));
  rot(HumanBone::LeftUpperArm, 50, Vec3(0.3, 0.2, 1));
  // Hinges bend the anatomical way (the maps' bend references say which): elbows about the arm's
  // local +X (forward flexion), knees about the leg's local −X (the shin swings back).
  rot(HumanBone::LeftLowerArm, 40, Vec3(1, 0, 0));
  rot(HumanBone::RightUpperArm, -35, Vec3(1, 0.4, 0.2));
  rot(HumanBone::RightLowerArm, 60, Vec3(1, 0, 0));
  rot(HumanBone::LeftUpperLeg, 30, Vec3(1, 0.1, 0.3));
  rot(HumanBone::LeftLowerLeg, 45, Vec3(-1, 0, 0));
  rot(HumanBone::RightUpperLeg, -20, Vec3(1, -0.2, 0.1));
  rot(HumanBone::RightLowerLeg, 25, Vec3(-1, 0, 0));
  rot(HumanBone::LeftFoot, 15, Vec3(1, 0, 0.2));
  const std::vector<skeleton::Pose> poses = {skeleton::rest_pose(*skel), posed};
  const auto clip = body25_points(*skel, match, poses);

  const auto map = keypoints::humanoid_map(*skel, match, keypoints::Layout::Body25);
  const auto axes = keypoints::humanoid_body_axes(*skel, match);
  ASSERT_TRUE(axes);
  auto plan = solve::compile_plan(*skel, map, clip.names, &*axes);
  ASSERT_TRUE(plan) << plan.error().to_string();
  auto solved = solve::solve_clip(*skel, *plan, clip, {});
  ASSERT_TRUE(solved) << solved.error().to_string();
  skeleton::Pose out(skeleton::rest_pose(*skel));
  solve::pose_at(*skel, *solved, 1, out);
  const auto want = skeleton::compute_world(*skel, posed);
  const auto got = skeleton::compute_world(*skel, out);
  const std::pair<HumanBone, HumanBone> bones[] = {
      {HumanBone::LeftUpperArm, HumanBone::LeftLowerArm},   {HumanBone::LeftLowerArm, HumanBone::LeftHand},
      {HumanBone::RightUpperArm, HumanBone::RightLowerArm}, {HumanBone::RightLowerArm, HumanBone::RightHand},
      {HumanBone::LeftUpperLeg, HumanBone::LeftLowerLeg},   {HumanBone::LeftLowerLeg, HumanBone::LeftFoot},
      {HumanBone::RightUpperLeg, HumanBone::RightLowerLeg}, {HumanBone::RightLowerLeg, HumanBone::RightFoot},
      {HumanBone::LeftFoot, HumanBone::LeftToes},           {HumanBone::RightFoot, HumanBone::RightToes},
  };
  for (const auto& [a, b] : bones) {
    const Vec3 dw = bone_dir(want, match[a], match[b]);
    const Vec3 dg = bone_dir(got, match[a], match[b]);
    EXPECT_LT(std::acos(std::clamp(dw.dot(dg), -1.0, 1.0)), 1e-6)
        << skel->name(match[a]) << " -> " << skel->name(match[b]);
  }
  // Full orientation where the map fixes it exactly: the head (facing + ear line), the thighs
  // and upper arms (bone + bend plane). (The pelvis is a compromise between the hip line and the
  // hips-to-shoulders direction, which the chest's own rotation bends.)
  for (HumanBone b : {HumanBone::Head, HumanBone::LeftUpperLeg, HumanBone::RightUpperLeg, HumanBone::LeftUpperArm,
                      HumanBone::RightUpperArm}) {
    const math::Quat qw = math::rotation_of(want[static_cast<size_t>(match[b])]);
    const math::Quat qg = math::rotation_of(got[static_cast<size_t>(match[b])]);
    EXPECT_LT(math::angle_of(qw.conjugate() * qg), 1e-6) << skel->name(match[b]);
  }
}

}  // namespace
}  // namespace keyrig
