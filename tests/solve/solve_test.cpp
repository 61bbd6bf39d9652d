#include <gtest/gtest.h>

#include <random>

#include "keyrig/keypoints/humanoid.hpp"
#include "keyrig/math/rotation.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/solve/solve.hpp"

using namespace keyrig;
using namespace keyrig::math;

namespace {

Quat random_rotation(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, max_angle);
  return Quat(Eigen::AngleAxisd(u(rng), Vec3(n(rng), n(rng), n(rng)).normalized()));
}

// A random tree: joint 0 is the root with several branches; arbitrary joint frames.
skeleton::Skeleton random_skeleton(std::mt19937& rng, int joints, bool under_transformed_parent = false) {
  skeleton::SkeletonDesc d;
  if (under_transformed_parent) {
    // A scene node above the skeleton (like CesiumMan's Z_UP) and a first joint above the hub:
    // the solver must work in the parent frames, not assume identity above the root.
    skeleton::JointDesc top;
    top.name = "top";
    top.rest_local.translation = Vec3(0.3, -0.2, 0.5);
    top.rest_local.rotation = random_rotation(rng, kPi);
    top.rest_local.scale = Vec3::Constant(1.7);
    math::Transform scene;
    scene.rotation = Quat(Eigen::AngleAxisd(-kPi / 2, Vec3::UnitX()));
    scene.translation = Vec3(1, 2, 3);
    top.world_from_root_parent = scene.to_matrix();
    d.joints.push_back(top);
  }
  const int base = static_cast<int>(d.joints.size());
  std::uniform_real_distribution<double> len(0.1, 0.5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < joints; ++i) {
    skeleton::JointDesc j;
    j.name = "j" + std::to_string(i);
    j.parent = i == 0 ? base - 1 : base + (i <= 3 ? 0 : static_cast<int>(rng() % static_cast<unsigned>(i)));
    j.rest_local.rotation = random_rotation(rng, kPi);
    if (i > 0) j.rest_local.translation = Vec3(n(rng), n(rng), n(rng)).normalized() * len(rng);
    d.joints.push_back(j);
  }
  return *skeleton::build_skeleton(d);
}

keypoints::KeypointClip clip_from_poses(const skeleton::Skeleton& skel, const std::vector<skeleton::Pose>& poses) {
  keypoints::KeypointClip clip;
  clip.names = skel.names();
  for (size_t f = 0; f < poses.size(); ++f) {
    clip.times_s.push_back(static_cast<double>(f) / 30.0);
    for (const Vec3& p : skeleton::joint_positions(skel, poses[f])) {
      clip.positions.push_back(p);
      clip.confidence.push_back(1.0f);
    }
  }
  return clip;
}

}  // namespace

TEST(Solve, SelfRetargetReproducesJointPositionsOnRandomTrees) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    std::mt19937 rng(seed);
    const auto skel = random_skeleton(rng, 25);
    std::vector<skeleton::Pose> poses;
    for (int f = 0; f < 10; ++f) {
      skeleton::Pose p = skeleton::rest_pose(skel);
      for (auto& t : p.local) t.rotation = random_rotation(rng, 1.5) * t.rotation;
      p.local[0].translation = Vec3(0.1 * f, 0.9, -0.05 * f);
      poses.push_back(p);
    }
    const auto clip = clip_from_poses(skel, poses);
    const auto map = keypoints::identity_map(skel, clip.names);
    auto plan = solve::compile_plan(skel, map, clip.names);
    ASSERT_TRUE(plan) << plan.error().to_string();
    EXPECT_EQ(plan->root_joint, 0);
    auto solved = solve::solve_clip(skel, *plan, clip, {});
    ASSERT_TRUE(solved) << solved.error().to_string();
    EXPECT_NEAR(solved->root_scale, 1.0, 1e-12);
    EXPECT_GT(solved->totals.wahba, 0);
    skeleton::Pose out;
    for (int f = 0; f < 10; ++f) {
      solve::pose_at(skel, *solved, f, out);
      const auto got = skeleton::joint_positions(skel, out);
      for (int j = 0; j < skel.joint_count(); ++j)
        EXPECT_LT((got[static_cast<size_t>(j)] - clip.position(f, j)).norm(), 1e-9)
            << "seed " << seed << " frame " << f << " joint " << j;
    }
  }
}

TEST(Solve, SelfRetargetUnderATransformedParentAndAJointAboveTheRoot) {
  std::mt19937 rng(77);
  const auto skel = random_skeleton(rng, 20, true);
  ASSERT_EQ(skel.name(0), "top");
  std::vector<skeleton::Pose> poses;
  for (int f = 0; f < 6; ++f) {
    skeleton::Pose p = skeleton::rest_pose(skel);
    for (int j = 1; j < skel.joint_count(); ++j) {
      auto& t = p.local[static_cast<size_t>(j)];
      t.rotation = random_rotation(rng, 1.2) * t.rotation;
    }
    p.local[1].translation = Vec3(0.05 * f, 0.1, -0.02 * f);  // the hub moves inside "top"
    poses.push_back(p);
  }
  const auto clip = clip_from_poses(skel, poses);
  auto plan = solve::compile_plan(skel, keypoints::identity_map(skel, clip.names), clip.names);
  ASSERT_TRUE(plan) << plan.error().to_string();
  EXPECT_EQ(skel.name(plan->root_joint), "j0");  // the hub, below "top"
  auto solved = solve::solve_clip(skel, *plan, clip, {});
  ASSERT_TRUE(solved) << solved.error().to_string();
  skeleton::Pose out;
  for (int f = 0; f < 6; ++f) {
    solve::pose_at(skel, *solved, f, out);
    const auto got = skeleton::joint_positions(skel, out);
    for (int j = 0; j < skel.joint_count(); ++j)
      EXPECT_LT((got[static_cast<size_t>(j)] - clip.position(f, j)).norm(), 1e-9) << "frame " << f << " joint " << j;
  }
}

TEST(Solve, BlenderConventionBonesPointAlongLocalYToTheTarget) {
  // A chain whose bones lie along each joint's local +Y (Blender), aimed at targets.
  skeleton::SkeletonDesc d;
  for (int i = 0; i < 4; ++i) {
    skeleton::JointDesc j;
    j.name = "b" + std::to_string(i);
    j.parent = i - 1;
    j.rest_local.translation = i == 0 ? Vec3(0, 1, 0) : Vec3(0, 0.3, 0);
    j.rest_local.rotation = Quat(Eigen::AngleAxisd(0.2 * i, Vec3::UnitX()));
    d.joints.push_back(j);
  }
  const auto skel = *skeleton::build_skeleton(d);
  keypoints::KeypointClip clip;
  clip.names = {"b0", "b1", "b2", "b3"};
  clip.times_s = {0.0};
  // Targets: a zig-zag with non-symmetric directions.
  const std::vector<Vec3> targets = {Vec3(0, 1, 0), Vec3(0.3, 1.0, 0.0), Vec3(0.3, 1.0, 0.3), Vec3(0.3, 0.7, 0.3)};
  clip.positions = targets;
  clip.confidence = {1, 1, 1, 1};
  keypoints::JointMap map = keypoints::identity_map(skel, clip.names);
  map.root = "b0";
  auto plan = solve::compile_plan(skel, map, clip.names);
  ASSERT_TRUE(plan) << plan.error().to_string();
  auto solved = solve::solve_clip(skel, *plan, clip, {.root_scale = 1.0});
  ASSERT_TRUE(solved);
  skeleton::Pose pose;
  solve::pose_at(skel, *solved, 0, pose);
  const auto world = skeleton::compute_world(skel, pose);
  for (int i = 0; i < 3; ++i) {
    const Vec3 y_axis = world[static_cast<size_t>(i)].block<3, 1>(0, 1).normalized();
    const Vec3 want = (targets[static_cast<size_t>(i + 1)] - targets[static_cast<size_t>(i)]).normalized();
    EXPECT_LT((y_axis - want).norm(), 1e-9) << "bone " << i;
  }
}

TEST(Solve, OppositeTargetDirectionIsReachedWithoutNaN) {
  skeleton::SkeletonDesc d;
  skeleton::JointDesc a, b;
  a.name = "a";
  b.name = "b";
  b.parent = 0;
  b.rest_local.translation = Vec3(0, 0.5, 0);
  d.joints = {a, b};
  const auto skel = *skeleton::build_skeleton(d);
  keypoints::KeypointClip clip;
  clip.names = {"a", "b"};
  clip.times_s = {0.0};
  clip.positions = {Vec3(0, 0, 0), Vec3(0, -0.5, 0)};  // exactly opposite to the rest direction
  clip.confidence = {1, 1};
  auto map = keypoints::identity_map(skel, clip.names);
  map.root = "a";
  auto plan = solve::compile_plan(skel, map, clip.names);
  ASSERT_TRUE(plan);
  auto solved = solve::solve_clip(skel, *plan, clip, {.root_scale = 1.0});
  ASSERT_TRUE(solved);
  skeleton::Pose pose;
  solve::pose_at(skel, *solved, 0, pose);
  const auto p = skeleton::joint_positions(skel, pose);
  ASSERT_TRUE(p[1].allFinite());
  EXPECT_LT((p[1] - Vec3(0, -0.5, 0)).norm(), 1e-9);
}

TEST(Solve, LowConfidencePointHoldsTheLastGoodRotation) {
  skeleton::SkeletonDesc d;
  skeleton::JointDesc a, b, c;
  a.name = "a";
  b.name = "b";
  b.parent = 0;
  b.rest_local.translation = Vec3(0, 0.5, 0);
  c.name = "c";
  c.parent = 1;
  c.rest_local.translation = Vec3(0, 0.4, 0);
  d.joints = {a, b, c};
  const auto skel = *skeleton::build_skeleton(d);
  keypoints::KeypointClip clip;
  clip.names = {"a", "b", "c"};
  clip.times_s = {0.0, 0.1, 0.2};
  clip.positions = {Vec3(0, 0, 0), Vec3(0, 0.5, 0), Vec3(0.4, 0.5, 0),     // frame 0: c to the side
                    Vec3(0, 0, 0), Vec3(0, 0.5, 0), Vec3(0, 0.5, 0.4),     // frame 1: c unreliable
                    Vec3(0, 0, 0), Vec3(0, 0.5, 0), Vec3(0, 0.9, 0)};      // frame 2: c straight up
  clip.confidence = {1, 1, 1, 1, 1, 0.2f, 1, 1, 1};
  auto map = keypoints::identity_map(skel, clip.names);
  map.root = "a";
  auto plan = solve::compile_plan(skel, map, clip.names);
  ASSERT_TRUE(plan);
  auto solved = solve::solve_clip(skel, *plan, clip, {.min_confidence = 0.5, .root_scale = 1.0});
  ASSERT_TRUE(solved);
  EXPECT_EQ(solved->totals.held, 1);
  skeleton::Pose pose;
  solve::pose_at(skel, *solved, 1, pose);
  auto p = skeleton::joint_positions(skel, pose);
  EXPECT_LT((p[2] - Vec3(0.4, 0.5, 0)).norm(), 1e-9);  // held frame 0's direction
  solve::pose_at(skel, *solved, 2, pose);
  p = skeleton::joint_positions(skel, pose);
  EXPECT_LT((p[2] - Vec3(0, 0.9, 0)).norm(), 1e-9);
  // First frame unreliable: rest.
  clip.confidence = {1, 1, 0.1f, 1, 1, 1, 1, 1, 1};
  solved = solve::solve_clip(skel, *plan, clip, {.min_confidence = 0.5, .root_scale = 1.0});
  ASSERT_TRUE(solved);
  solve::pose_at(skel, *solved, 0, pose);
  p = skeleton::joint_positions(skel, pose);
  EXPECT_LT((p[2] - Vec3(0, 0.9, 0)).norm(), 1e-9);
}

TEST(Solve, DegenerateReferencesFallBackToSwingKeepingPreviousTwist) {
  // A hub with two children. Frame 0: both references valid (full orientation, a turn about
  // up). Frame 1: the side point is unreliable, so only "up" remains: swing from frame 0's
  // orientation keeps its twist. Frame 2: both valid but collinear: still finite, and the
  // strongest reference is met.
  skeleton::SkeletonDesc d;
  skeleton::JointDesc h, l, r;
  h.name = "hub";
  l.name = "left";
  l.parent = 0;
  l.rest_local.translation = Vec3(0.2, 0, 0);
  r.name = "up";
  r.parent = 0;
  r.rest_local.translation = Vec3(0, 0.5, 0);
  d.joints = {h, l, r};
  const auto skel = *skeleton::build_skeleton(d);
  keypoints::KeypointClip clip;
  clip.names = {"hub", "left", "up"};
  clip.times_s = {0.0, 0.1, 0.2};
  const Quat turn(Eigen::AngleAxisd(0.7, Vec3::UnitY()));
  const Quat tilt(Eigen::AngleAxisd(0.3, Vec3::UnitX()));
  clip.positions = {Vec3::Zero(), turn * Vec3(0.2, 0, 0), turn * Vec3(0, 0.5, 0),
                    Vec3::Zero(), Vec3(5, 5, 5),          tilt * Vec3(0, 0.5, 0),
                    Vec3::Zero(), Vec3(0, 0.2, 0),        Vec3(0, 0.5, 0)};
  clip.confidence = {1, 1, 1, 1, 0.0f, 1, 1, 1, 1};
  auto map = keypoints::identity_map(skel, clip.names);
  auto plan = solve::compile_plan(skel, map, clip.names);
  ASSERT_TRUE(plan);
  auto solved = solve::solve_clip(skel, *plan, clip, {.root_scale = 1.0});
  ASSERT_TRUE(solved);
  EXPECT_EQ(solved->totals.wahba, 1);
  EXPECT_EQ(solved->totals.fallback, 2);
  skeleton::Pose pose;
  solve::pose_at(skel, *solved, 1, pose);
  // Frame 1 = the minimal tilt applied to frame 0's orientation: the twist is frame 0's.
  const Quat expect = swing_rotation(turn * Vec3::UnitY(), tilt * Vec3::UnitY()) * turn;
  EXPECT_NEAR(std::abs(pose.local[0].rotation.dot(expect)), 1.0, 1e-9);
  solve::pose_at(skel, *solved, 2, pose);
  ASSERT_TRUE(pose.local[0].rotation.coeffs().allFinite());
  const auto p = skeleton::joint_positions(skel, pose);
  // Equal weights: the first reference ("left") is the strongest and is aimed exactly.
  EXPECT_LT(((p[1] - p[0]).normalized() - Vec3::UnitY()).norm(), 1e-9);
}

TEST(Solve, ValidatesParameters) {
  EXPECT_TRUE(solve::SolveParams{}.validate());
  EXPECT_EQ(solve::SolveParams{.min_confidence = 1.5}.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(solve::SolveParams{.min_confidence = -0.1}.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(solve::SolveParams{.root_scale = -1.0}.validate().error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(solve::SolveParams{.min_bend_sine = 1.0}.validate().error().code, ErrorCode::InvalidArgument);
}

TEST(Solve, UnknownJointOrPointInMapIsAClearError) {
  std::mt19937 rng(5);
  const auto skel = random_skeleton(rng, 6);
  keypoints::JointMap map;
  map.source = "my.map.json";
  map.joints.push_back({"nope", keypoints::PointExpr{{"j1"}}, 1.0, {}});
  auto plan = solve::compile_plan(skel, map, skel.names());
  ASSERT_FALSE(plan);
  EXPECT_EQ(plan.error().code, ErrorCode::NotFound);
  EXPECT_NE(plan.error().message.find("'nope'"), std::string::npos);
  EXPECT_EQ(plan.error().where, "my.map.json");
  map.joints[0] = {"j1", keypoints::PointExpr{{"missing_point"}}, 1.0, {}};
  plan = solve::compile_plan(skel, map, skel.names());
  ASSERT_FALSE(plan);
  EXPECT_EQ(plan.error().code, ErrorCode::NotFound);
  EXPECT_NE(plan.error().message.find("missing_point"), std::string::npos);
}
