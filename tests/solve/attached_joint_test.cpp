// Attached joints (solve::attach_joints): a foot that is an IK target — a child of the rig's root,
// not of its lower leg — is solved as if it hung from the lower leg with its rest offset kept, its
// references swing it on top, and the result is expressed in its real parent's frame. The rig is
// built here with arbitrary (non-symmetric) rest rotations on every joint.
#include <gtest/gtest.h>

#include <cmath>

#include "keyrig/filter/foot_lock.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "keyrig/solve/solve.hpp"

using namespace keyrig;
using math::Mat4;
using math::Quat;
using math::Vec3;

namespace {

Quat aa(double angle, const Vec3& axis) { return Quat(Eigen::AngleAxisd(angle, axis.normalized())); }

// Joints: Root → Hips → UpperLeg → LowerLeg, and Foot, a child of Root (detached), with given
// rest world rotations and positions; rest_local = (rest world_from_parent)⁻¹ · rest world_from_joint.
struct Rig {
  skeleton::Skeleton skel;
  int root = 0, hips = 0, upper = 0, lower = 0, foot = 0;
};

Rig make_rig() {
  struct W {
    const char* name;
    int parent;
    Quat rot;
    Vec3 pos;
  };
  const std::vector<W> w = {
      {"Root", -1, aa(0.4, Vec3(0.3, 1, 0.2)), Vec3(0.0, 0.0, 0.0)},
      {"Foot", 0, aa(2.5, Vec3(0.1, 0.9, -0.4)), Vec3(0.1, 0.03, -0.05)},  // before the leg in the list
      {"Hips", 0, aa(1.1, Vec3(1, 0.5, -0.3)), Vec3(0.0, 1.0, 0.0)},
      {"UpperLeg", 2, aa(2.0, Vec3(0.2, -1, 0.7)), Vec3(0.1, 0.95, 0.0)},
      {"LowerLeg", 3, aa(-0.8, Vec3(1, 1, 1)), Vec3(0.1, 0.5, 0.02)},
  };
  skeleton::SkeletonDesc d;
  for (const W& j : w) {
    skeleton::JointDesc jd;
    jd.name = j.name;
    jd.parent = j.parent;
    const Quat prot = j.parent < 0 ? Quat::Identity() : w[static_cast<size_t>(j.parent)].rot;
    const Vec3 ppos = j.parent < 0 ? Vec3::Zero() : w[static_cast<size_t>(j.parent)].pos;
    jd.rest_local.rotation = (prot.conjugate() * j.rot).normalized();
    jd.rest_local.translation = prot.conjugate() * (j.pos - ppos);
    d.joints.push_back(jd);
  }
  // Bone ends: the shin ends at the ankle (0.1, 0.08, 0), the foot points forward.
  d.joints[4].tail_local = w[4].rot.conjugate() * (Vec3(0.1, 0.08, 0.0) - w[4].pos);
  d.joints[1].tail_local = w[1].rot.conjugate() * (Vec3(0.1, 0.0, 0.15) - w[1].pos);
  Rig r{*skeleton::build_skeleton(d)};
  r.root = r.skel.find("Root");
  r.hips = r.skel.find("Hips");
  r.upper = r.skel.find("UpperLeg");
  r.lower = r.skel.find("LowerLeg");
  r.foot = r.skel.find("Foot");
  return r;
}

keypoints::PointExpr pt(const char* n) { return {{n}}; }

keypoints::Reference bone_ref(const std::string& joint, const char* from, const char* to) {
  keypoints::Reference r;
  r.rig.kind = keypoints::RigVector::Kind::Joints;
  r.rig.from = joint;
  r.rig.to = joint;
  r.rig.to_tail = true;
  r.points.from = pt(from);
  r.points.to = pt(to);
  return r;
}

// hip → knee → ankle drive the leg; ankle → toe the foot (no point for the foot itself).
keypoints::JointMap leg_map() {
  keypoints::JointMap m;
  m.root = "UpperLeg";
  keypoints::JointMapping ul{"UpperLeg", pt("hip"), 1.0, {}, {}};
  keypoints::JointMapping ll{"LowerLeg", pt("knee"), 1.0, {bone_ref("LowerLeg", "knee", "ankle")}, {}};
  keypoints::JointMapping ft{"Foot", std::nullopt, 1.0, {bone_ref("Foot", "ankle", "toe")}, {}};
  m.joints = {ul, ll, ft};
  m.source = "test";
  return m;
}

const std::vector<std::string> kPoints = {"hip", "knee", "ankle", "toe"};

// A walking-like leg: thigh and shin swing, the toe points forward and down by turns.
std::vector<Vec3> subject_frame(int f) {
  const double t = 0.2 * f;
  const Vec3 hip(0.1 + 0.05 * std::sin(t), 0.95, 0.3 * t);
  const Vec3 thigh = Vec3(0.05, -1.0, 0.5 * std::sin(t)).normalized();
  const Vec3 shin = Vec3(-0.05, -1.0, 0.5 * std::sin(t) - 0.6 * (1.0 + std::cos(t))).normalized();
  const Vec3 toe_dir = Vec3(0.1, -0.5 * std::sin(t), 1.0).normalized();
  const Vec3 knee = hip + std::hypot(0.45, 0.02) * thigh;  // the rig's own bone lengths
  const Vec3 ankle = knee + std::hypot(0.42, 0.02) * shin;
  return {hip, knee, ankle, ankle + 0.15 * toe_dir};
}

Vec3 origin(const Mat4& m) { return math::translation_of(m); }

// Where a foot rigidly attached to the lower leg would be: world_from_lower · (rest world_from_lower)⁻¹ ·
// rest world_from_foot.
Mat4 rigid_foot(const Rig& r, const std::vector<Mat4>& world) {
  const auto& rest = r.skel.rest_world();
  return world[static_cast<size_t>(r.lower)] * Mat4(rest[static_cast<size_t>(r.lower)].inverse()) *
         rest[static_cast<size_t>(r.foot)];
}

struct Solved {
  solve::SolvePlan plan;
  std::vector<skeleton::Pose> poses;
};

Solved solve_frames(const Rig& r, int frames, float toe_confidence) {
  auto plan = solve::compile_plan(r.skel, leg_map(), kPoints);
  EXPECT_TRUE(plan) << plan.error().to_string();
  const std::vector<std::pair<int, int>> attach = {{r.foot, r.lower}};
  EXPECT_TRUE(solve::attach_joints(*plan, r.skel, attach));
  solve::SolveParams params;
  params.root_scale = 1.0;
  solve::SolveWorkspace ws(r.skel);
  Solved out{*plan, {}};
  for (int f = 0; f < frames; ++f) {
    const std::vector<Vec3> pts = subject_frame(f);
    const std::vector<float> conf = {1.0f, 1.0f, 1.0f, toe_confidence};
    skeleton::Pose pose = skeleton::rest_pose(r.skel);
    solve::solve_frame(r.skel, *plan, params, 1.0, pts, conf, ws, pose);
    out.poses.push_back(pose);
  }
  return out;
}

}  // namespace

TEST(AttachedJoint, DetachedFootFollowsTheLowerLegAndAimsAtTheToe) {
  const Rig r = make_rig();
  const Solved s = solve_frames(r, 40, 1.0f);
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (size_t f = 0; f < s.poses.size(); ++f) {
    SCOPED_TRACE(f);
    // Plain FK over the real tree: the solver's local translation and rotation for the foot are in
    // its real parent's (Root's) frame.
    const std::vector<Mat4> world = skeleton::compute_world(r.skel, s.poses[f]);
    const Mat4& foot = world[static_cast<size_t>(r.foot)];
    EXPECT_LT((origin(foot) - origin(rigid_foot(r, world))).norm(), 1e-9);
    // The shin ends at the ankle point, the foot's origin keeps its rest offset to it.
    const std::vector<Vec3> pts = subject_frame(static_cast<int>(f));
    const Vec3 shin_end = math::transform_point(world[static_cast<size_t>(r.lower)], r.skel.tail_local(r.lower));
    EXPECT_LT((shin_end - pts[2]).norm(), 1e-6);
    const Vec3 rest_ankle = math::transform_point(r.skel.rest_world()[static_cast<size_t>(r.lower)], r.skel.tail_local(r.lower));
    const double rest_gap = (rest_ankle - origin(r.skel.rest_world()[static_cast<size_t>(r.foot)])).norm();
    EXPECT_NEAR((origin(foot) - shin_end).norm(), rest_gap, 1e-9);
    // Its bone points from the ankle to the toe.
    const Vec3 dir = math::transform_vector(foot, r.skel.tail_local(r.foot)).normalized();
    EXPECT_GT(dir.dot((pts[3] - pts[2]).normalized()), 1.0 - 1e-9);
    lo = lo.cwiseMin(origin(foot));
    hi = hi.cwiseMax(origin(foot));
  }
  EXPECT_GT((hi - lo).norm(), 1.0);  // it walked with the leg (the hip moves 2.3 m forward)
}

TEST(AttachedJoint, WithoutFootReferencesTheFootIsRigidOnTheLowerLeg) {
  const Rig r = make_rig();
  const Solved s = solve_frames(r, 20, 0.0f);  // toe not confident: the foot has no valid reference
  for (size_t f = 0; f < s.poses.size(); ++f) {
    const std::vector<Mat4> world = skeleton::compute_world(r.skel, s.poses[f]);
    EXPECT_LT((world[static_cast<size_t>(r.foot)] - rigid_foot(r, world)).norm(), 1e-9) << f;
  }
}

TEST(AttachedJoint, SolvedClipCarriesTheFootTranslationAndPoseAtReproducesIt) {
  const Rig r = make_rig();
  const Solved s = solve_frames(r, 12, 1.0f);
  keypoints::KeypointClip clip;
  clip.names = kPoints;
  for (int f = 0; f < 12; ++f) {
    clip.times_s.push_back(f / 30.0);
    for (const Vec3& p : subject_frame(f)) clip.positions.push_back(p), clip.confidence.push_back(1.0f);
  }
  solve::SolveParams params;
  params.root_scale = 1.0;
  auto solved = solve::solve_clip(r.skel, s.plan, clip, params);
  ASSERT_TRUE(solved) << solved.error().to_string();
  EXPECT_EQ(solved->translation_joints, std::vector<int>{r.foot});
  EXPECT_NE(std::find(solved->rotation_joints.begin(), solved->rotation_joints.end(), r.foot),
            solved->rotation_joints.end());
  for (int f = 0; f < 12; ++f) {
    skeleton::Pose p;
    solve::pose_at(r.skel, *solved, f, p);
    const std::vector<Mat4> a = skeleton::compute_world(r.skel, p);
    const std::vector<Mat4> b = skeleton::compute_world(r.skel, s.poses[static_cast<size_t>(f)]);
    EXPECT_LT((a[static_cast<size_t>(r.foot)] - b[static_cast<size_t>(r.foot)]).norm(), 1e-9) << f;
    EXPECT_GT((p.local[static_cast<size_t>(r.foot)].translation - r.skel.rest_local(r.foot).translation).norm(), 0.01);
  }
}

TEST(AttachedJoint, FollowAttachmentsMovesTheFootWithAChangedLeg) {
  const Rig r = make_rig();
  const Solved s = solve_frames(r, 3, 1.0f);
  skeleton::Pose pose = s.poses[2];
  const Quat foot_rot_before = pose.local[static_cast<size_t>(r.foot)].rotation;
  pose.local[static_cast<size_t>(r.lower)].rotation = aa(0.7, Vec3(1, 0.2, 0)) * pose.local[static_cast<size_t>(r.lower)].rotation;
  std::vector<Mat4> world(static_cast<size_t>(r.skel.joint_count()));
  solve::follow_attachments(r.skel, s.plan, pose, world);
  const std::vector<Mat4> fk = skeleton::compute_world(r.skel, pose);
  EXPECT_LT((origin(fk[static_cast<size_t>(r.foot)]) - origin(rigid_foot(r, fk))).norm(), 1e-9);
  EXPECT_LT((world[static_cast<size_t>(r.foot)] - fk[static_cast<size_t>(r.foot)]).norm(), 1e-9);
  // A driven foot keeps its own orientation (the one its references gave).
  EXPECT_GT(std::abs(foot_rot_before.dot(pose.local[static_cast<size_t>(r.foot)].rotation)), 1.0 - 1e-12);
}

TEST(AttachedJoint, FootLockMovesADetachedFootWithTheLeg) {
  const Rig r = make_rig();
  const Solved s = solve_frames(r, 2, 1.0f);
  filter::FootLocker locker(r.skel, {filter::LegChain{r.upper, r.lower, r.foot, true}}, 0);
  skeleton::Pose p0 = s.poses[0];
  locker.apply({true}, p0);  // contact starts: locked where it is
  const Vec3 target = origin(skeleton::compute_world(r.skel, p0)[static_cast<size_t>(r.foot)]);
  // The body moves 4 cm up and 5 cm forward; the foot would follow it without the lock.
  skeleton::Pose p1 = s.poses[0];
  p1.local[static_cast<size_t>(r.upper)].translation += Vec3(0.0, 0.04, 0.05);
  std::vector<Mat4> world(static_cast<size_t>(r.skel.joint_count()));
  solve::follow_attachments(r.skel, s.plan, p1, world);
  const Quat foot_world_before = math::rotation_of(world[static_cast<size_t>(r.foot)]);
  ASSERT_GT((origin(world[static_cast<size_t>(r.foot)]) - target).norm(), 0.05);
  locker.apply({true}, p1);
  const std::vector<Mat4> fk = skeleton::compute_world(r.skel, p1);
  EXPECT_LT((origin(fk[static_cast<size_t>(r.foot)]) - target).norm(), 1e-6);
  EXPECT_LT((origin(fk[static_cast<size_t>(r.foot)]) - origin(rigid_foot(r, fk))).norm(), 1e-9);
  EXPECT_GT(std::abs(foot_world_before.dot(math::rotation_of(fk[static_cast<size_t>(r.foot)]))), 1.0 - 1e-9);
}

TEST(AttachedJoint, AttachJointsRejectsDescendantsAndCycles) {
  const Rig r = make_rig();
  auto plan = solve::compile_plan(r.skel, leg_map(), kPoints);
  ASSERT_TRUE(plan);
  const std::vector<std::pair<int, int>> below = {{r.upper, r.lower}};
  EXPECT_EQ(solve::attach_joints(*plan, r.skel, below).error().code, ErrorCode::InvalidArgument);
  const std::vector<std::pair<int, int>> cycle = {{r.hips, r.foot}, {r.foot, r.lower}};
  auto st = solve::attach_joints(*plan, r.skel, cycle);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("cycle"), std::string::npos);
  const std::vector<std::pair<int, int>> twice = {{r.foot, r.lower}, {r.foot, r.upper}};
  EXPECT_FALSE(solve::attach_joints(*plan, r.skel, twice));
  const std::vector<std::pair<int, int>> bad = {{r.foot, 99}};
  EXPECT_FALSE(solve::attach_joints(*plan, r.skel, bad));
}
