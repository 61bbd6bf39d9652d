#include <gtest/gtest.h>

#include "keyrig/math/rotation.hpp"
#include "keyrig/skeleton/animation.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/skeleton/skeleton.hpp"

using namespace keyrig;
using namespace keyrig::math;
using namespace keyrig::skeleton;

namespace {

// root → a → b, plus root → c; non-trivial rest rotations.
SkeletonDesc small_desc() {
  SkeletonDesc d;
  d.where = "test";
  JointDesc root;
  root.name = "root";
  root.rest_local.translation = Vec3(0, 1, 0);
  root.rest_local.rotation = Quat(Eigen::AngleAxisd(0.3, Vec3::UnitY()));
  JointDesc a;
  a.name = "a";
  a.parent = 0;
  a.rest_local.translation = Vec3(0, 0.5, 0);
  a.rest_local.rotation = Quat(Eigen::AngleAxisd(0.5, Vec3(1, 0, 1).normalized()));
  JointDesc b;
  b.name = "b";
  b.parent = 1;
  b.rest_local.translation = Vec3(0.1, 0.4, 0);
  JointDesc c;
  c.name = "c";
  c.parent = 0;
  c.rest_local.translation = Vec3(0.3, 0, 0.1);
  d.joints = {root, a, b, c};
  return d;
}

}  // namespace

TEST(Skeleton, BuildsParentsFirstAndComputesRestWorld) {
  auto s = build_skeleton(small_desc());
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->joint_count(), 4);
  for (int i = 0; i < 4; ++i) EXPECT_LT(s->parent(i), i);
  EXPECT_EQ(s->find("b"), 2);
  EXPECT_EQ(s->find("nope"), -1);
  // Rest world of b by hand.
  const auto d = small_desc();
  const Mat4 expect = d.joints[0].rest_local.to_matrix() * d.joints[1].rest_local.to_matrix() *
                      d.joints[2].rest_local.to_matrix();
  EXPECT_LT((s->rest_world()[2] - expect).norm(), 1e-12);
  // Default inverse bind = inverse rest world.
  EXPECT_LT((s->joint_from_bind(2) * s->rest_world()[2] - Mat4::Identity()).norm(), 1e-12);
  // Tails: a's tail is b's origin; leaf b continues a→b by half.
  EXPECT_LT((s->tail_local(1) - Vec3(0.1, 0.4, 0)).norm(), 1e-12);
  const Vec3 pb = translation_of(s->rest_world()[2]);
  const Vec3 pa = translation_of(s->rest_world()[1]);
  EXPECT_LT((transform_point(s->rest_world()[2], s->tail_local(2)) - (pb + 0.5 * (pb - pa))).norm(), 1e-12);
}

TEST(Skeleton, BonesNeverEndAtTheirOwnOrigin) {
  // CMU's hands: hand → finger base and thumb, both at the hand's origin; the finger base's child
  // lies 0.07 further on. And an End Site of OFFSET 0 0 0 (CMU's head): an explicit zero tail.
  SkeletonDesc d = small_desc();  // root → a → b, root → c
  JointDesc base, thumb, tip;
  base.name = "base";
  base.parent = 2;  // at b's origin, rotated: its tail is turned into b's frame
  base.rest_local.rotation = Quat(Eigen::AngleAxisd(0.7, Vec3(0, 0, 1)));
  thumb.name = "thumb";
  thumb.parent = 2;  // at b's origin, a leaf
  tip.name = "tip";
  tip.parent = 4;
  tip.rest_local.translation = Vec3(0.07, 0, 0);
  d.joints.push_back(base);
  d.joints.push_back(thumb);
  d.joints.push_back(tip);
  d.joints[3].tail_local = Vec3::Zero();  // c: an End Site at its origin
  auto s = build_skeleton(d);
  ASSERT_TRUE(s) << s.error().to_string();
  const auto world_tail = [&](const char* name) {
    const int j = s->find(name);
    return Vec3(transform_point(s->rest_world()[static_cast<size_t>(j)], s->tail_local(j)));
  };
  const auto origin = [&](const char* name) { return Vec3(translation_of(s->rest_world()[static_cast<size_t>(s->find(name))])); };
  // The leaf thumb continues the nearest bone of non-zero length (a → b) by half.
  const Vec3 ab = origin("b") - origin("a");
  EXPECT_LT((world_tail("thumb") - (origin("b") + 0.5 * ab)).norm(), 1e-12);
  // b's tail: the mean of what its two coincident children lend (the tip, the thumb's tail).
  EXPECT_LT((world_tail("b") - 0.5 * (origin("tip") + world_tail("thumb"))).norm(), 1e-12);
  EXPECT_GT((world_tail("b") - origin("b")).norm(), 0.03);
  // c's zero End Site: the estimate (root → c continued by half).
  EXPECT_LT((world_tail("c") - (origin("c") + 0.5 * (origin("c") - origin("root")))).norm(), 1e-12);
}

TEST(Skeleton, ReordersChildrenBeforeParents) {
  SkeletonDesc d = small_desc();
  // Put b first: b's parent (a) comes later in the list.
  std::swap(d.joints[0], d.joints[2]);  // order: b, a, root, c
  d.joints[0].parent = 1;  // b -> a
  d.joints[1].parent = 2;  // a -> root
  d.joints[2].parent = -1;
  d.joints[3].parent = 2;
  auto s = build_skeleton(d);
  ASSERT_TRUE(s) << s.error().to_string();
  for (int i = 0; i < 4; ++i) EXPECT_LT(s->parent(i), i);
  EXPECT_EQ(s->name(0), "root");
  EXPECT_EQ(s->name(s->parent(s->find("b"))), "a");
}

TEST(Skeleton, RejectsBadDescriptions) {
  {
    SkeletonDesc d;
    EXPECT_EQ(build_skeleton(d).error().code, ErrorCode::Format);
  }
  {
    auto d = small_desc();
    d.joints[2].parent = 9;
    auto r = build_skeleton(d);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::Format);
    EXPECT_EQ(r.error().where, "test/joints/2");
  }
  {
    auto d = small_desc();
    d.joints[1].parent = 2;  // a <-> b cycle
    EXPECT_EQ(build_skeleton(d).error().code, ErrorCode::Format);
  }
  {
    auto d = small_desc();
    d.joints[3].name = "a";
    EXPECT_EQ(build_skeleton(d).error().code, ErrorCode::Format);
  }
  {
    auto d = small_desc();
    d.joints[1].rest_local.scale = Vec3(1, 2, 1);
    auto r = build_skeleton(d);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::Unsupported);
    EXPECT_NE(r.error().message.find("non-uniform"), std::string::npos);
  }
  {
    auto d = small_desc();
    d.joints[1].rest_local.translation.x() = std::nan("");
    EXPECT_EQ(build_skeleton(d).error().code, ErrorCode::Format);
  }
}

TEST(Fk, MatchesHandComposition) {
  auto s = build_skeleton(small_desc());
  ASSERT_TRUE(s);
  Pose pose = rest_pose(*s);
  pose.local[1].rotation = Quat(Eigen::AngleAxisd(0.9, Vec3(0.2, 0.3, 1).normalized()));
  pose.local[0].translation = Vec3(1, 2, 3);
  const auto world = compute_world(*s, pose);
  const Mat4 expect = pose.local[0].to_matrix() * pose.local[1].to_matrix() * pose.local[2].to_matrix();
  EXPECT_LT((world[2] - expect).norm(), 1e-12);
  // The root's parent transform applies.
  auto d = small_desc();
  Transform above;
  above.rotation = Quat(Eigen::AngleAxisd(-kPi / 2, Vec3::UnitX()));  // a Z-up to Y-up node
  d.joints[0].world_from_root_parent = above.to_matrix();
  auto s2 = build_skeleton(d);
  ASSERT_TRUE(s2);
  const auto w2 = compute_world(*s2, pose);
  EXPECT_LT((w2[2] - above.to_matrix() * expect).norm(), 1e-12);
}

TEST(Fk, ScaleOfParentScalesChildOffsets) {
  auto d = small_desc();
  d.joints[0].rest_local.scale = Vec3::Constant(2.0);
  auto s = build_skeleton(d);
  ASSERT_TRUE(s);
  const auto p = joint_positions(*s, rest_pose(*s));
  EXPECT_NEAR((p[1] - p[0]).norm(), 1.0, 1e-12);  // 0.5 × 2
}

TEST(Animation, SamplesLinearStepAndSlerp) {
  auto s = build_skeleton(small_desc());
  ASSERT_TRUE(s);
  Animation anim;
  Channel t;
  t.joint = 0;
  t.path = ChannelPath::Translation;
  t.times_s = {0.0, 1.0};
  t.values = {0, 0, 0, 2, 4, 6};
  Channel r;
  r.joint = 1;
  r.path = ChannelPath::Rotation;
  r.times_s = {0.0, 2.0};
  const Quat q0 = Quat::Identity();
  const Quat q1(Eigen::AngleAxisd(1.0, Vec3(0, 0, 1)));
  r.values = {q0.x(), q0.y(), q0.z(), q0.w(), q1.x(), q1.y(), q1.z(), q1.w()};
  Channel st = t;
  st.joint = 3;
  st.interpolation = Interpolation::Step;
  anim.channels = {t, r, st};
  EXPECT_DOUBLE_EQ(anim.duration_s(), 2.0);
  EXPECT_EQ(anim.key_times().size(), 3u);
  Pose out;
  sample_animation(*s, anim, 0.5, rest_pose(*s), out);
  EXPECT_LT((out.local[0].translation - Vec3(1, 2, 3)).norm(), 1e-12);
  EXPECT_NEAR(angle_of(out.local[1].rotation), 0.25, 1e-9);
  EXPECT_LT(out.local[3].translation.norm(), 1e-12);  // step holds the first key
  sample_animation(*s, anim, 5.0, rest_pose(*s), out);  // clamped
  EXPECT_LT((out.local[0].translation - Vec3(2, 4, 6)).norm(), 1e-12);
  EXPECT_EQ(out.local[2].translation, s->rest_local(2).translation);  // untouched joint
}
