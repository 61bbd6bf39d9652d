// render: real pictures through OSMesa, checked by looking for the model where the camera must
// put it (orthographic, from +Z, +Y up: the character's left on the image's right).
#include "keyrig/render/render.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "support/data_dir.hpp"

using namespace keyrig;
using math::Vec3;

namespace {

bool is_background(const render::Image& im, int x, int y) {
  return im.pixel(x, y) == render::kBackground;
}

// Any non-background pixel within `r` pixels of (x, y).
bool covered_near(const render::Image& im, const math::Vec2& p, int r = 2) {
  for (int y = int(p.y()) - r; y <= int(p.y()) + r; ++y)
    for (int x = int(p.x()) - r; x <= int(p.x()) + r; ++x)
      if (x >= 0 && y >= 0 && x < im.width && y < im.height && !is_background(im, x, y))
        return true;
  return false;
}

double coverage(const render::Image& im) {
  long n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) n += !is_background(im, x, y);
  return double(n) / double(im.width * im.height);
}

}  // namespace

TEST(Render, DemoCharacterWithTheLeftArmRaisedShowsItOnTheImagesRightAboveTheHead) {
  auto skel = skeleton::build_skeleton(demo::build_humanoid_desc());
  ASSERT_TRUE(skel);
  const std::vector<skin::SkinnedMesh> meshes{demo::build_humanoid_mesh()};
  skeleton::Pose pose = skeleton::rest_pose(*skel);
  const int arm = skel->find("LeftUpperArm");
  ASSERT_GE(arm, 0);
  // World rotation +90° about Z (the T-pose arm along +X turns to +Y), written as a local one.
  const math::Quat parent_world =
      math::rotation_of(skel->rest_world()[static_cast<size_t>(skel->parent(arm))]);
  const math::Quat raise(Eigen::AngleAxisd(math::kPi / 2, Vec3::UnitZ()));
  pose.local[static_cast<size_t>(arm)].rotation = parent_world.conjugate() * raise * parent_world *
                                                  pose.local[static_cast<size_t>(arm)].rotation;
  const auto world = skeleton::compute_world(*skel, pose);
  auto at = [&](const char* name) {
    return math::translation_of(world[static_cast<size_t>(skel->find(name))]);
  };
  const Vec3 left_hand = at("LeftHand"), right_hand = at("RightHand"), head = at("Head");
  ASSERT_GT(left_hand.y(), head.y());  // the pose is what the test means

  const std::vector<Vec3> keypoints{Vec3(-0.6, 0.3, 0.0)};  // off the body, lower left
  const std::vector<skeleton::Pose> poses{pose};
  const render::Framing framing = render::frame_bounds(*skel, meshes, poses, keypoints);
  auto renderer = render::OffscreenRenderer::create(320, 320);
  ASSERT_TRUE(renderer) << renderer.error().to_string();
  render::Scene scene;
  scene.skeleton = &*skel;
  scene.meshes = meshes;
  scene.pose = &pose;
  scene.keypoints = keypoints;
  const render::Image im = renderer->render(scene, framing);
  ASSERT_EQ(im.width, 320);
  ASSERT_EQ(im.height, 320);
  ASSERT_TRUE(render::write_png(test::scratch_dir("render") + "/demo_left_arm_up.png", im));

  const math::Vec2 lh = render::pixel_of(framing, 320, 320, left_hand);
  const math::Vec2 rh = render::pixel_of(framing, 320, 320, right_hand);
  const math::Vec2 hd = render::pixel_of(framing, 320, 320, head);
  EXPECT_GT(lh.x(), 160.0) << "the character's left must be on the image's right";
  EXPECT_LT(rh.x(), 160.0);
  EXPECT_LT(lh.y(), hd.y()) << "the raised hand is above the head (image y grows downwards)";
  EXPECT_TRUE(covered_near(im, lh)) << "no pixels at the raised left hand " << lh.transpose();
  EXPECT_TRUE(covered_near(im, rh)) << "no pixels at the right hand " << rh.transpose();
  // Where the left hand would be in the T-pose there is nothing now.
  const Vec3 t_pose_left_hand(-right_hand.x(), right_hand.y(), right_hand.z());
  EXPECT_FALSE(covered_near(im, render::pixel_of(framing, 320, 320, t_pose_left_hand), 1));
  // The keypoint dot, in its colour, where the camera puts it.
  const math::Vec2 kp = render::pixel_of(framing, 320, 320, keypoints[0]);
  EXPECT_EQ(im.pixel(int(kp.x()), int(kp.y())), render::kKeypointColour);
  // The torso is lit mesh: neither background nor black.
  const math::Vec2 chest =
      render::pixel_of(framing, 320, 320, 0.5 * (at("Chest") + at("Spine")) + Vec3(0.04, 0, 0));
  const auto c = im.pixel(int(chest.x()), int(chest.y()));
  EXPECT_NE(c, render::kBackground);
  EXPECT_GT(int(c[0]) + int(c[1]) + int(c[2]), 150);
}

TEST(Render, CesiumManSilhouetteCoversAPlausibleArea) {
  auto model = io::load_gltf(test::require_data_file("models/gltf/CesiumMan.glb"));
  ASSERT_TRUE(model) << model.error().to_string();
  const skeleton::Pose pose = skeleton::rest_pose(model->skeleton);
  const std::vector<skeleton::Pose> poses{pose};
  const render::Framing framing = render::frame_bounds(model->skeleton, model->meshes, poses);
  // Upright: taller than wide, about 1.5 m.
  EXPECT_GT(framing.max.y() - framing.min.y(), 1.0);
  auto renderer = render::OffscreenRenderer::create(200, 300);
  ASSERT_TRUE(renderer);
  render::Scene scene;
  scene.skeleton = &model->skeleton;
  scene.meshes = model->meshes;
  scene.pose = &pose;
  scene.draw_skeleton = false;
  const render::Image im = renderer->render(scene, framing);
  ASSERT_TRUE(render::write_png(test::scratch_dir("render") + "/cesium_rest.png", im));
  const double cov = coverage(im);
  EXPECT_GT(cov, 0.08) << "silhouette too small";
  EXPECT_LT(cov, 0.6) << "silhouette too large";
  // The silhouette's pixel box is where the camera puts the framing box (within the margin's
  // few pixels), so the mesh is framed, centred and not cut off.
  int x0 = im.width, x1 = -1, y0 = im.height, y1 = -1;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (!is_background(im, x, y))
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  const math::Vec2 lo =
      render::pixel_of(framing, im.width, im.height, Vec3(framing.min.x(), framing.max.y(), 0));
  const math::Vec2 hi =
      render::pixel_of(framing, im.width, im.height, Vec3(framing.max.x(), framing.min.y(), 0));
  EXPECT_NEAR(x0, lo.x(), 3.0);
  EXPECT_NEAR(x1, hi.x(), 3.0);
  EXPECT_NEAR(y0, lo.y(), 3.0);
  EXPECT_NEAR(y1, hi.y(), 3.0);
  EXPECT_GT(x0, 0);
  EXPECT_LT(x1, im.width - 1);
  EXPECT_TRUE(is_background(im, 0, 0) && is_background(im, im.width - 1, im.height - 1));
}

TEST(Render, ContactSheetTilesFramesAndPngIsWritten) {
  render::Image a{2, 1, {255, 0, 0, 0, 255, 0}};
  render::Image b{2, 1, {0, 0, 255, 9, 9, 9}};
  const std::vector<render::Image> imgs{a, b, a};
  const render::Image s = render::contact_sheet(imgs, 2);
  ASSERT_EQ(s.width, 4);
  ASSERT_EQ(s.height, 2);
  EXPECT_EQ(s.pixel(2, 0), (std::array<std::uint8_t, 3>{0, 0, 255}));
  EXPECT_EQ(s.pixel(1, 1), (std::array<std::uint8_t, 3>{0, 255, 0}));
  EXPECT_EQ(s.pixel(3, 1), render::kBackground);
  const std::string path = test::scratch_dir("render") + "/sheet.png";
  ASSERT_TRUE(render::write_png(path, s));
  EXPECT_GT(std::filesystem::file_size(path), 8u);
  EXPECT_FALSE(render::write_png(path, render::Image{}));
  EXPECT_FALSE(render::OffscreenRenderer::create(8, 8));
}
