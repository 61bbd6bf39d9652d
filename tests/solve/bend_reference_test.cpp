// The bend-plane references of the humanoid maps orient the thigh's twist so that the rig's knee
// hinge lines up with the subject's: a Forward/Backward sign slip would flip it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/filter/joint_limits.hpp"
#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/math/rotation.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/solve/solve.hpp"

using namespace keyrig;
using keypoints::HumanBone;
using math::Vec3;

namespace {

// The demo character with its humanoid match, body axes and the built-in MediaPipe-33 map.
struct DemoHumanoid {
  skeleton::Skeleton skel;
  keypoints::HumanoidMatch match;
  math::Mat3 axes;
  keypoints::JointMap map;
};

std::optional<DemoHumanoid> demo_humanoid() {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  if (!skel) return std::nullopt;
  keypoints::HumanoidMatch match = keypoints::match_humanoid(*skel);
  const auto axes = keypoints::humanoid_body_axes(*skel, match);
  if (!axes) return std::nullopt;
  keypoints::JointMap map = keypoints::humanoid_map(*skel, match, keypoints::Layout::MediaPipe33);
  return DemoHumanoid{std::move(*skel), std::move(match), *axes, std::move(map)};
}

}  // namespace

TEST(BendReference, ThighTwistFollowsTheSubjectsKneeHinge) {
  const auto h = demo_humanoid();
  ASSERT_TRUE(h);
  const skeleton::Skeleton& rig = h->skel;
  const keypoints::HumanoidMatch& match = h->match;
  const keypoints::JointMap& map = h->map;
  ASSERT_TRUE(match.is_humanoid());
  const auto clip = demo::synthesize_mediapipe_clip({});  // includes a squat: knees bend forward
  auto plan = solve::compile_plan(rig, map, clip.names, &h->axes);
  ASSERT_TRUE(plan) << plan.error().to_string();
  auto solved = solve::solve_clip(rig, *plan, clip, {});
  ASSERT_TRUE(solved);
  const int hip = clip.find("left_hip"), knee = clip.find("left_knee"), ankle = clip.find("left_ankle");
  const int thigh = match[HumanBone::LeftUpperLeg];
  // The rig's hinge axis at rest: cross(thigh direction, backward) = the body's left.
  const Vec3 rest_dir = math::translation_of(rig.rest_world()[static_cast<size_t>(match[HumanBone::LeftLowerLeg])]) -
                        math::translation_of(rig.rest_world()[static_cast<size_t>(thigh)]);
  const Vec3 rest_hinge = rest_dir.normalized().cross(Vec3(-h->axes.col(2))).normalized();
  const math::Quat rest_rot = math::rotation_of(rig.rest_world()[static_cast<size_t>(thigh)]);
  int checked = 0;
  skeleton::Pose pose;
  for (int f = 0; f < clip.frame_count(); ++f) {
    const Vec3 u = clip.position(f, knee) - clip.position(f, hip);
    const Vec3 v = clip.position(f, ankle) - clip.position(f, knee);
    const Vec3 bend = u.cross(v);
    if (bend.norm() / (u.norm() * v.norm()) < 0.2) continue;  // nearly straight: no hinge to follow
    solve::pose_at(rig, *solved, f, pose);
    const auto world = skeleton::compute_world(rig, pose);
    const math::Quat rot = math::rotation_of(world[static_cast<size_t>(thigh)]);
    const Vec3 hinge = rot * (rest_rot.conjugate() * rest_hinge);
    EXPECT_GT(hinge.dot(bend.normalized()), 0.95) << "frame " << f;
    ++checked;
  }
  EXPECT_GT(checked, 5) << "the clip should bend the knee clearly in several frames";
}

// A limb bent the wrong way (knee forwards, elbow backwards) must not twist its upper bone by
// 180° to make the bend look normal in the bone's frame: the bend reference is sign-checked
// against the rig's hinge carried by the bone's swing in the posed body, so the upper bone keeps
// its twist and the bend shows (and joint limits can stop it). For the elbow only bends below its
// free_twist_from_deg (20°) are checked: a larger one is a twisted arm (next test).
TEST(BendReference, AWrongWayBendDoesNotFlipTheUpperBonesTwist) {
  const auto h = demo_humanoid();
  ASSERT_TRUE(h);
  const skeleton::Skeleton& rig = h->skel;
  const keypoints::HumanoidMatch& match = h->match;
  const keypoints::JointMap& map = h->map;
  auto clip = demo::synthesize_mediapipe_clip({});
  const int lh = clip.find("left_hip"), rh = clip.find("right_hip");
  struct Limb {
    const char *a, *b, *c;
    double sign;  // rotation about (bone × body back) that swings the end the wrong way
    double deg;   // by this much
    HumanBone upper;
  };
  // Knee: the shin swung 40° towards the front; elbow: the forearm 12° towards the back.
  const Limb limbs[] = {{"left_hip", "left_knee", "left_ankle", -1.0, 40.0, HumanBone::LeftUpperLeg},
                        {"left_shoulder", "left_elbow", "left_wrist", 1.0, 12.0, HumanBone::LeftUpperArm}};
  for (int f = 0; f < clip.frame_count(); ++f) {
    const Vec3 left = (clip.position(f, lh) - clip.position(f, rh)).normalized();
    const Vec3 back = -left.cross(Vec3::UnitY()).normalized();
    for (const Limb& l : limbs) {
      const int a = clip.find(l.a), b = clip.find(l.b), c = clip.find(l.c);
      const Vec3 bone = (clip.position(f, b) - clip.position(f, a)).normalized();
      Vec3 axis = bone.cross(back);
      if (axis.norm() < 0.3) axis = left;  // bone nearly along the back axis: bend about left
      const double len = (clip.position(f, c) - clip.position(f, b)).norm();
      clip.positions[static_cast<size_t>(f * clip.point_count() + c)] =
          clip.position(f, b) +
          len * (math::Quat(Eigen::AngleAxisd(l.sign * l.deg * std::numbers::pi / 180.0, axis.normalized())) * bone);
    }
  }
  auto plan = solve::compile_plan(rig, map, clip.names, &h->axes);
  ASSERT_TRUE(plan) << plan.error().to_string();
  auto solved = solve::solve_clip(rig, *plan, clip, {});
  ASSERT_TRUE(solved);
  const filter::JointLimits presets = filter::humanoid_joint_limits(rig, match, h->axes);
  skeleton::Pose pose;
  for (const Limb& l : limbs) {
    const filter::JointLimit* lim = nullptr;
    for (const auto& x : presets.limits)
      if (x.joint == match[l.upper]) lim = &x;
    ASSERT_NE(lim, nullptr);
    double worst = 0.0;
    for (int f = 0; f < clip.frame_count(); ++f) {
      solve::pose_at(rig, *solved, f, pose);
      worst = std::max(worst, std::abs(filter::limit_angles(*lim, pose.local[static_cast<size_t>(lim->joint)].rotation).twist_rad));
    }
    EXPECT_LT(worst * 180.0 / std::numbers::pi, 60.0) << l.a << ": the upper bone twisted to undo the bend";
  }
}

// An elbow cannot bend backwards, so the subject's shoulder–elbow–wrist plane is always read as
// a forward bend, whatever twist of the upper arm that takes: the rig's hinge carried by the
// upper arm's swing from its T-pose rest is no guide to the arm's twist far from the rest pose.
// Raised straight up (a triceps stretch, forearm hanging behind the head) that hinge points to
// the front and the real bend is 180° from it; held sideways with the forearm up (a "goalpost")
// the real bend is 90° from it, and tracker noise tips it either side of 90°. Reading the bend
// against that hinge turned both into backward elbows. Straightening from there, a bend below
// 20° (free_twist_from_deg) keeps the twist of the frames before it.
TEST(BendReference, ElbowsFarFromTheRestPoseBendForwards) {
  const auto h = demo_humanoid();
  ASSERT_TRUE(h);
  const skeleton::Skeleton& rig = h->skel;
  const keypoints::HumanoidMatch& match = h->match;
  const keypoints::JointMap& map = h->map;
  const int upper = match[HumanBone::LeftUpperArm], lower = match[HumanBone::LeftLowerArm],
            hand = match[HumanBone::LeftHand];
  ASSERT_GE(upper, 0);
  ASSERT_GE(lower, 0);
  ASSERT_GE(hand, 0);
  // The demo character's left arm: local +Y along the bone, local +Z to the front at rest (the
  // side its elbow bends to).
  struct Case {
    const char* name;
    double arm_up_deg;      // the upper arm's elevation from sideways (+90: straight up)
    double flexion_deg;     // the subject's elbow flexion, towards `bend` below, at the first frame
    double last_flexion_deg;  // … and at the last, linearly in between
    bool bend_up_or_back;   // false: the forearm swings up (goalpost); true: back (behind the head)
  };
  const Case cases[] = {{"triceps stretch", 90.0, 140.0, 140.0, true},
                        {"goalpost", 0.0, 90.0, 90.0, false},
                        {"triceps stretch, straightening", 90.0, 140.0, 6.0, true},
                        {"goalpost, straightening", 0.0, 90.0, 6.0, false}};
  for (const Case& k : cases) {
    auto clip = demo::synthesize_mediapipe_clip({});
    const int lh = clip.find("left_hip"), rh = clip.find("right_hip"), sh = clip.find("left_shoulder"),
              el = clip.find("left_elbow"), wr = clip.find("left_wrist");
    const double deg = std::numbers::pi / 180.0;
    std::vector<double> flexion_at(static_cast<size_t>(clip.frame_count()));
    for (int f = 0; f < clip.frame_count(); ++f) {
      const double flex = k.flexion_deg + (k.last_flexion_deg - k.flexion_deg) * f / (clip.frame_count() - 1.0);
      flexion_at[static_cast<size_t>(f)] = flex;
      const Vec3 left = (clip.position(f, lh) - clip.position(f, rh)).normalized();
      const Vec3 back = -left.cross(Vec3::UnitY()).normalized();
      const Vec3 up = back.cross(left).normalized();
      const Vec3 s = clip.position(f, sh);
      const double lu = (clip.position(f, el) - s).norm(), lf = (clip.position(f, wr) - clip.position(f, el)).norm();
      const Vec3 dir_u = std::cos(k.arm_up_deg * deg) * left + std::sin(k.arm_up_deg * deg) * up;
      // The bend direction, tipped ±15° (alternating frames) about the upper arm by tracker noise.
      const Vec3 side = k.bend_up_or_back ? back : up;
      const double tip = (f % 2 == 0 ? 15.0 : -15.0) * deg;
      const Vec3 bend = math::Quat(Eigen::AngleAxisd(tip, dir_u)) * side;
      const Vec3 dir_f = std::cos(flex * deg) * dir_u + std::sin(flex * deg) * bend;
      const Vec3 wrist_before = clip.position(f, wr);
      const Vec3 e = s + lu * dir_u, w = e + lf * dir_f;
      clip.positions[static_cast<size_t>(f * clip.point_count() + el)] = e;
      clip.positions[static_cast<size_t>(f * clip.point_count() + wr)] = w;
      for (const char* p : {"left_pinky", "left_index", "left_thumb"}) {  // the hand moves with the wrist
        const size_t i = static_cast<size_t>(f * clip.point_count() + clip.find(p));
        clip.positions[i] += w - wrist_before;
      }
    }
    auto plan = solve::compile_plan(rig, map, clip.names, &h->axes);
    ASSERT_TRUE(plan) << plan.error().to_string();
    auto solved = solve::solve_clip(rig, *plan, clip, {});
    ASSERT_TRUE(solved);
    skeleton::Pose pose;
    double worst_flexion_error = 0.0, worst_forearm_error = 0.0;
    for (int f = 0; f < clip.frame_count(); ++f) {
      solve::pose_at(rig, *solved, f, pose);
      const auto world = skeleton::compute_world(rig, pose);
      const math::Quat ru = math::rotation_of(world[static_cast<size_t>(upper)]);
      const Vec3 forearm = (math::translation_of(world[static_cast<size_t>(hand)]) -
                            math::translation_of(world[static_cast<size_t>(lower)])).normalized();
      const double flexion = std::atan2(forearm.dot(ru * Vec3::UnitZ()), forearm.dot(ru * Vec3::UnitY())) / deg;
      worst_flexion_error = std::max(worst_flexion_error, std::abs(flexion - flexion_at[static_cast<size_t>(f)]));
      const Vec3 target = (clip.position(f, wr) - clip.position(f, el)).normalized();
      worst_forearm_error = std::max(worst_forearm_error, std::acos(std::clamp(forearm.dot(target), -1.0, 1.0)) / deg);
    }
    std::printf("[elbow] %s: worst rig elbow flexion error %.1f deg, forearm off its keypoints %.1f deg\n", k.name,
                worst_flexion_error, worst_forearm_error);
    EXPECT_LT(worst_flexion_error, 5.0) << k.name << ": the rig's elbow should bend forwards as far as the subject's";
    EXPECT_LT(worst_forearm_error, 2.0) << k.name;
  }
}
