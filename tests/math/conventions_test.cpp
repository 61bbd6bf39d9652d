// The conventions test: the authority for math/conventions.hpp. Uses rotations that are not
// symmetric, so a transposed block cannot pass.
#include <gtest/gtest.h>

#include "keyrig/math/rotation.hpp"
#include "keyrig/math/types.hpp"

using namespace keyrig::math;

namespace {

bool is_near(const Mat4& a, const Mat4& b, double tol = 1e-12) { return (a - b).cwiseAbs().maxCoeff() <= tol; }

}  // namespace

TEST(Conventions, PlusNinetyAboutZMapsXToY) {
  const Quat q(Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ()));
  const Vec3 v = q * Vec3::UnitX();
  EXPECT_NEAR(v.x(), 0.0, 1e-12);
  EXPECT_NEAR(v.y(), 1.0, 1e-12);
  EXPECT_NEAR(v.z(), 0.0, 1e-12);
  const Mat3 r = q.toRotationMatrix();
  // Column 0 is the image of +X.
  EXPECT_NEAR(r(1, 0), 1.0, 1e-12);
  EXPECT_NEAR(r(0, 1), -1.0, 1e-12);
}

TEST(Conventions, QuaternionComponentOrderIsExplicit) {
  const Quat a = quat_from_xyzw(0.1, 0.2, 0.3, 0.9);
  EXPECT_EQ(a.x(), 0.1);
  EXPECT_EQ(a.w(), 0.9);
  const Quat b = quat_from_wxyz(0.9, 0.1, 0.2, 0.3);
  EXPECT_EQ(a.coeffs(), b.coeffs());
  const auto xyzw = to_xyzw(a);
  EXPECT_EQ(xyzw[3], 0.9);
  EXPECT_EQ(xyzw[0], 0.1);
  // Eigen's coeffs() stores w last, like glTF.
  EXPECT_EQ(a.coeffs()[3], 0.9);
}

TEST(Conventions, FromRowsIsTransposedFromColumns) {
  const Vec4 a(1, 2, 3, 4), b(5, 6, 7, 8), c(9, 10, 11, 12), d(13, 14, 15, 16);
  const Mat4 rows = mat4_from_rows(a, b, c, d);
  const Mat4 cols = mat4_from_columns(a, b, c, d);
  EXPECT_TRUE(is_near(rows, cols.transpose()));
  EXPECT_FALSE(is_near(rows, cols));
  EXPECT_EQ(rows(0, 1), 2.0);  // m(r, c): row 0, column 1
  EXPECT_EQ(cols(1, 0), 2.0);
  EXPECT_EQ(cols(2, 3), cols.col(3)[2]);
}

TEST(Conventions, ColumnMajorArrayHasTranslationLast) {
  std::array<double, 16> a{};
  for (int i = 0; i < 16; ++i) a[static_cast<size_t>(i)] = i;
  const Mat4 m = mat4_from_column_major(a);
  EXPECT_EQ(m(0, 3), 12.0);
  EXPECT_EQ(m(1, 0), 1.0);
  EXPECT_EQ(translation_of(m), Vec3(12, 13, 14));
  EXPECT_EQ(to_column_major(m), a);
}

TEST(Conventions, TrsToMatrixRoundTripWithNonSymmetricRotation) {
  Transform t;
  t.translation = Vec3(1.0, -2.0, 0.5);
  t.rotation = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  t.scale = Vec3::Constant(2.0);
  const Mat4 m = t.to_matrix();
  // The matrix maps a local point p to T + R * (s * p).
  const Vec3 p(0.3, 0.1, -0.4);
  const Vec3 expected = t.translation + t.rotation * (2.0 * p);
  EXPECT_LT((transform_point(m, p) - expected).norm(), 1e-12);
  // Rotation is not symmetric: its transpose maps p elsewhere.
  const Mat3 r = t.rotation.toRotationMatrix();
  EXPECT_GT((r.transpose() * p - r * p).norm(), 1e-3);
  // Back to a quaternion (sign-agnostic).
  const Quat back = rotation_of(m);
  EXPECT_NEAR(std::abs(back.dot(t.rotation)), 1.0, 1e-12);
  // Column-major round trip through a glTF-style array.
  EXPECT_TRUE(is_near(mat4_from_column_major(to_column_major(m)), m));
}

TEST(Conventions, CompositionChainsFrames) {
  Transform parent_from_joint, world_from_parent;
  parent_from_joint.translation = Vec3(0, 1, 0);
  parent_from_joint.rotation = Quat(Eigen::AngleAxisd(0.4, Vec3::UnitX()));
  world_from_parent.translation = Vec3(2, 0, 0);
  world_from_parent.rotation = Quat(Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ()));
  const Mat4 world_from_joint = world_from_parent.to_matrix() * parent_from_joint.to_matrix();
  // The joint origin: the parent rotates (0,1,0) to (-1,0,0), then translates by (2,0,0).
  EXPECT_LT((translation_of(world_from_joint) - Vec3(1, 0, 0)).norm(), 1e-12);
  // The wrong order gives a different result.
  const Mat4 wrong = parent_from_joint.to_matrix() * world_from_parent.to_matrix();
  EXPECT_FALSE(is_near(wrong, world_from_joint, 1e-6));
}

TEST(Conventions, AngleConversions) {
  EXPECT_DOUBLE_EQ(deg_from_rad(kPi), 180.0);
  EXPECT_DOUBLE_EQ(rad_from_deg(90.0), kPi / 2);
}
