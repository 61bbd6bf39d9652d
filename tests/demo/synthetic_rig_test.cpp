// The benchmark rigs: sizes as asked, and solving a rig's own clip reproduces the clip.
#include <gtest/gtest.h>

#include "keyrig/demo/synthetic_rig.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/solve/solve.hpp"

using namespace keyrig;

TEST(SyntheticRig, RejectsOutOfRangeParameters) {
  auto small = demo::make_synthetic_rig(demo::kSyntheticRigMinJoints - 1, 10);
  ASSERT_FALSE(small);
  EXPECT_EQ(small.error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(small.error().where, "joint_count");
  auto frames = demo::make_synthetic_rig(20, 0);
  ASSERT_FALSE(frames);
  EXPECT_EQ(frames.error().where, "frames");
  auto fps = demo::make_synthetic_rig(20, 10, 0.0);
  ASSERT_FALSE(fps);
  EXPECT_EQ(fps.error().where, "fps");
}

TEST(SyntheticRig, HasTheRequestedJointCountAndOnePointPerJoint) {
  for (int n = demo::kSyntheticRigMinJoints; n <= 220; ++n) {
    auto rig = demo::make_synthetic_rig(n, 5);
    ASSERT_TRUE(rig) << n << ": " << rig.error().to_string();
    EXPECT_EQ(rig->skeleton.joint_count(), n);
    EXPECT_EQ(rig->clip.point_count(), n);
    EXPECT_EQ(rig->clip.frame_count(), 5);
    EXPECT_EQ(rig->clip.names, rig->skeleton.names());
  }
}

// The clip is the rig's own motion, so the solve must give back every joint's world position:
// joints with several children in full orientation (Wahba), those with one leaf child by a swing.
TEST(SyntheticRig, SolvingItsOwnClipReproducesTheKeypoints) {
  for (int n : {20, 100}) {
    auto rig = demo::make_synthetic_rig(n, 40);
    ASSERT_TRUE(rig) << rig.error().to_string();
    const auto& skel = rig->skeleton;
    auto plan = solve::compile_plan(skel, rig->map, rig->clip.names);
    ASSERT_TRUE(plan) << plan.error().to_string();
    solve::SolveParams params;
    params.root_scale = 1.0;
    auto solved = solve::solve_clip(skel, *plan, rig->clip, params);
    ASSERT_TRUE(solved) << solved.error().to_string();
    int branching = 0, single = 0;
    for (int j = 0; j < n; ++j) {
      branching += skel.children(j).size() >= 2 ? 1 : 0;
      single += skel.children(j).size() == 1 ? 1 : 0;
    }
    EXPECT_GT(single, 0);
    EXPECT_EQ(solved->totals.wahba, branching * rig->clip.frame_count()) << n;
    EXPECT_EQ(solved->totals.swing, single * rig->clip.frame_count()) << n;
    EXPECT_EQ(solved->totals.fallback + solved->totals.held, 0) << n;
    skeleton::Pose pose;
    double worst = 0.0;
    for (int f = 0; f < rig->clip.frame_count(); ++f) {
      solve::pose_at(skel, *solved, f, pose);
      const auto world = skeleton::compute_world(skel, pose);
      for (int j = 0; j < n; ++j)
        worst = std::max(worst, (math::translation_of(world[static_cast<size_t>(j)]) - rig->clip.position(f, j)).norm());
    }
    EXPECT_LT(worst, 1e-6) << n << " joints";
  }
}
