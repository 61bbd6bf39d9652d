#include <gtest/gtest.h>

#include "keyrig/skeleton/fk.hpp"
#include "keyrig/skin/lbs.hpp"

using namespace keyrig;
using namespace keyrig::math;

namespace {

// Two joints along +Y (a bent "arm"), four vertices: two weighted to joint 0, one to joint 1,
// one blended 50/50.
struct Fixture {
  skeleton::Skeleton skel;
  skin::SkinnedMesh mesh;
};

Fixture make() {
  skeleton::SkeletonDesc d;
  skeleton::JointDesc a;
  a.name = "upper";
  a.rest_local.translation = Vec3(0.2, 1.0, -0.1);
  a.rest_local.rotation = Quat(Eigen::AngleAxisd(0.4, Vec3(0, 0, 1)));
  skeleton::JointDesc b;
  b.name = "lower";
  b.parent = 0;
  b.rest_local.translation = Vec3(0, 0.5, 0);
  d.joints = {a, b};
  Fixture f{*skeleton::build_skeleton(d), {}};
  const auto& rw = f.skel.rest_world();
  auto world_pt = [&](int j, Vec3 local) -> Vec3f { return transform_point(rw[static_cast<size_t>(j)], local).cast<float>(); };
  f.mesh.positions = {world_pt(0, Vec3(0.05, 0.1, 0)), world_pt(0, Vec3(-0.05, 0.2, 0)),
                      world_pt(1, Vec3(0.05, 0.3, 0.02)), world_pt(1, Vec3(0.0, 0.0, 0.05))};
  f.mesh.normals = {Vec3f(1, 0, 0), Vec3f(0, 0, 1), Vec3f(1, 0, 0), Vec3f(0, 1, 0)};
  f.mesh.joints = {{0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}};
  f.mesh.weights = {{1, 0, 0, 0}, {1, 0, 0, 0}, {1, 0, 0, 0}, {0.5f, 0.5f, 0, 0}};
  return f;
}

}  // namespace

TEST(Skinning, RestPoseLeavesEveryVertexInPlace) {
  Fixture f = make();
  const auto world = skeleton::compute_world(f.skel, skeleton::rest_pose(f.skel));
  std::vector<Mat4f> skin(2);
  skin::skinning_matrices(f.skel, world, skin);
  std::vector<Vec3f> out(4), nout(4);
  skin::skin_mesh(f.mesh, skin, out, nout);
  for (size_t v = 0; v < 4; ++v) {
    EXPECT_LT((out[v] - f.mesh.positions[v]).norm(), 1e-6f) << v;
    EXPECT_LT((nout[v] - f.mesh.normals[v]).norm(), 1e-6f) << v;
  }
}

TEST(Skinning, RotatingOneJointMovesOnlyItsVerticesByTheExpectedAmount) {
  Fixture f = make();
  skeleton::Pose pose = skeleton::rest_pose(f.skel);
  const Quat turn(Eigen::AngleAxisd(0.8, Vec3(1, 0.5, 0).normalized()));
  pose.local[1].rotation = turn * pose.local[1].rotation;
  const auto world = skeleton::compute_world(f.skel, pose);
  std::vector<Mat4f> skin(2);
  skin::skinning_matrices(f.skel, world, skin);
  std::vector<Vec3f> out(4);
  skin::skin_mesh(f.mesh, skin, out, {});
  // Joint-0 vertices do not move.
  EXPECT_LT((out[0] - f.mesh.positions[0]).norm(), 1e-6f);
  EXPECT_LT((out[1] - f.mesh.positions[1]).norm(), 1e-6f);
  // The joint-1 vertex rotates rigidly about joint 1's origin: by the turn in world terms.
  const Vec3 pivot = translation_of(f.skel.rest_world()[1]);
  const Quat world_turn = rotation_of(f.skel.rest_world()[0]) * turn * rotation_of(f.skel.rest_world()[0]).conjugate();
  const Vec3 expect = pivot + world_turn * (f.mesh.positions[2].cast<double>() - pivot);
  EXPECT_LT((out[2].cast<double>() - expect).norm(), 1e-5);
  EXPECT_GT((out[2] - f.mesh.positions[2]).norm(), 0.05f);
  // The blended vertex moves half way (linear blend of the two rigid motions).
  const Vec3 rigid1 = pivot + world_turn * (f.mesh.positions[3].cast<double>() - pivot);
  const Vec3 half = 0.5 * (f.mesh.positions[3].cast<double>() + rigid1);
  EXPECT_LT((out[3].cast<double>() - half).norm(), 1e-5);
}
