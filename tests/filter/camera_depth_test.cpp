#include "keyrig/filter/camera_depth.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "keyrig/filter/camera.hpp"

namespace keyrig::filter {
namespace {

using math::Vec2;
using math::Vec3;

// A small body: 0 root; 1 ← 0; 2 ← 1; 3 ← 0; 4 ← 3; 5 ← 0; 6 ← 5; 7 ← 6. Limbs swing in depth.
const std::vector<int> kParents = {-1, 0, 1, 0, 3, 0, 5, 6};

std::vector<Vec3> true_frame(double t) {
  const Vec3 root(0.2 * std::sin(0.3 * t), 0.95, -0.4 * t);
  std::vector<Vec3> p(8);
  p[0] = root;
  p[1] = p[0] + Vec3(0.1, -0.42, 0.25 * std::cos(t));
  p[2] = p[1] + Vec3(0.0, -0.40, -0.20 * std::sin(t));
  p[3] = p[0] + Vec3(-0.1, -0.42, -0.25 * std::cos(t));
  p[4] = p[3] + Vec3(0.0, -0.40, 0.15 * std::sin(t));
  p[5] = p[0] + Vec3(0.0, 0.50, 0.05);
  p[6] = p[5] + Vec3(0.20, 0.05, 0.10 * std::cos(1.3 * t));
  p[7] = p[6] + Vec3(0.25, -0.05, 0.20 * std::sin(0.7 * t));
  return p;
}

// A camera 3.5 m in front of the start (keyrig +Z), yawed 20° and pitched 8° down.
PinholeCamera true_camera() {
  PinholeCamera cam;
  cam.focal_px = focal_from_fov(60.0 * std::numbers::pi / 180.0, 1920, 1080);
  cam.principal_px = Vec2(960, 540);
  const math::Mat3 yaw = Eigen::AngleAxisd(20.0 * std::numbers::pi / 180.0, Vec3::UnitY()).toRotationMatrix();
  const math::Mat3 pitch = Eigen::AngleAxisd(-8.0 * std::numbers::pi / 180.0, Vec3::UnitX()).toRotationMatrix();
  // keyrig_from_camera_axes = yaw · pitch · diag(1, −1, −1); camera_from_keyrig is its transpose.
  cam.camera_from_keyrig = (yaw * pitch * math::Mat3(Vec3(1, -1, -1).asDiagonal())).transpose();
  return cam;
}
const Vec3 kCameraCentre(0.8, 1.4, 3.5);

Vec3 translation_of(const PinholeCamera& cam) { return -(cam.camera_from_keyrig * kCameraCentre); }

struct Synthetic {
  keypoints::KeypointClip clip;
  keypoints::ImagePoints image;
};

Synthetic synthetic(int frames) {
  Synthetic s;
  const PinholeCamera cam = true_camera();
  const Vec3 t = translation_of(cam);
  s.clip.names = {"r", "a", "b", "c", "d", "e", "f", "g"};
  s.image.width_px = 1920;
  s.image.height_px = 1080;
  s.image.point_count = 8;
  s.image.source = "<test>";
  for (int f = 0; f < frames; ++f) {
    s.clip.times_s.push_back(f / 30.0);
    for (const Vec3& p : true_frame(0.15 * f)) {
      s.clip.positions.push_back(p);
      s.clip.confidence.push_back(1.0f);
      s.image.pixels.push_back(cam.project(cam.camera_from_keyrig * p + t));
      s.image.confidence.push_back(1.0f);
    }
  }
  return s;
}

DepthModel model_for(const std::vector<Vec3>& p) {
  BoneLengths b;
  for (size_t i = 1; i < p.size(); ++i) {
    b.bones.push_back({kParents[i], static_cast<int>(i)});
    b.length_m.push_back((p[i] - p[static_cast<size_t>(kParents[i])]).norm());
  }
  return make_depth_model(kParents, b);
}

TEST(Camera, FitRecoversRotationAndTranslationsFromExactProjections) {
  const Synthetic s = synthetic(60);
  auto cam = fit_camera(s.clip, s.image);
  ASSERT_TRUE(cam.ok()) << cam.error().message;
  const PinholeCamera truth = true_camera();
  EXPECT_NEAR(cam->focal_px, truth.focal_px, 1e-9);
  const double angle = Eigen::AngleAxisd(cam->camera_from_keyrig * truth.camera_from_keyrig.transpose()).angle();
  EXPECT_LT(angle, 1e-6) << "rotation error (rad)";
  Vec3 t;
  ASSERT_TRUE(fit_frame_translation(*cam, std::span(s.clip.positions).subspan(0, 8), std::span(s.clip.confidence).subspan(0, 8),
                                    std::span(s.image.pixels).subspan(0, 8), std::span(s.image.confidence).subspan(0, 8),
                                    0.5, t));
  EXPECT_LT((cam->centre_keyrig(t) - kCameraCentre).norm(), 1e-6);
  EXPECT_LT(reprojection_error(s.clip, s.image, *cam).rms_px, 1e-6);
  // Without the rotation fit the default orientation (looking along −Z) is 21° off: large error.
  auto fixed = fit_camera(s.clip, s.image, {.fit_rotation = false});
  ASSERT_TRUE(fixed.ok());
  EXPECT_GT(reprojection_error(s.clip, s.image, *fixed).rms_px, 5.0);
}

TEST(CameraDepth, RestoresPointsExactlyFromRaysWhereTheOrthographicRuleCannot) {
  const Synthetic s = synthetic(40);
  const PinholeCamera cam = true_camera();
  const Vec3 t = translation_of(cam);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  double ortho_err = 0.0, cam_err = 0.0;
  for (int f : {0, 7, 19, 33}) {
    const std::vector<Vec3> truth(s.clip.positions.begin() + 8 * f, s.clip.positions.begin() + 8 * (f + 1));
    std::vector<Vec3> p = truth;
    // Compress depth along the optical axis and add 2 cm noise across it (a lifter's error).
    const Vec3 axis = cam.axis_keyrig();
    for (Vec3& q : p) {
      const double d = (q - truth[0]).dot(axis);
      q -= 0.6 * d * axis;
      const Vec3 n(noise(rng), noise(rng), noise(rng));
      q += n - n.dot(axis) * axis;
    }
    std::vector<Vec3> ortho = p;
    const std::span<const float> conf(s.clip.confidence.data(), 8);
    const auto counts = repair_depth_camera_frame(model_for(truth), {}, cam, &t, {.gain = 2.5}, conf,
                                                  std::span(s.image.pixels).subspan(8 * static_cast<size_t>(f), 8),
                                                  std::span(s.image.confidence).subspan(0, 8), p);
    EXPECT_GE(counts.on_ray, 6);
    repair_depth_frame(model_for(truth), {.depth_axis = axis}, {.gain = 2.5}, conf, ortho);
    // The root keeps its measured distance: compare root-relative.
    for (size_t i = 1; i < 8; ++i) {
      cam_err += ((p[i] - p[0]) - (truth[i] - truth[0])).norm();
      ortho_err += ((ortho[i] - ortho[0]) - (truth[i] - truth[0])).norm();
    }
    // The root is on its ray.
    EXPECT_LT((cam.project(cam.camera_from_keyrig * p[0] + t) - s.image.pixel(f, 0)).norm(), 1e-6);
  }
  std::printf("[camera] 2 cm across-noise, depth x0.4: mean root-relative error camera %.1f mm, orthographic %.1f mm\n",
              1000 * cam_err / 28.0, 1000 * ortho_err / 28.0);
  EXPECT_GT(ortho_err / 28.0, 0.02);  // the orthographic rule keeps the 2 cm across-noise and more
  EXPECT_LT(cam_err, 0.5 * ortho_err);
}

TEST(CameraDepth, ExactWithExactInputsAndRootOnItsRay) {
  const Synthetic s = synthetic(10);
  const PinholeCamera cam = true_camera();
  const Vec3 t = translation_of(cam);
  const std::vector<Vec3> truth(s.clip.positions.begin() + 40, s.clip.positions.begin() + 48);
  std::vector<Vec3> p = truth;
  for (Vec3& q : p) q -= 0.6 * (q - truth[0]).dot(cam.axis_keyrig()) * cam.axis_keyrig();
  repair_depth_camera_frame(model_for(truth), {}, cam, &t, {.gain = 2.5}, std::span(s.clip.confidence).subspan(0, 8),
                            std::span(s.image.pixels).subspan(40, 8), std::span(s.image.confidence).subspan(0, 8), p);
  for (size_t i = 0; i < 8; ++i) EXPECT_LT((p[i] - truth[i]).norm(), 1e-9) << "point " << i;
}

// The camera path's counterpart of DepthRepair.DepthPassesThroughTheCameraPlaneWithoutAJump: a
// bone calibrated 0.5 m whose child lies on one ray, 14 cm or more from the two points at 0.5 m
// on it (the bone measures shorter than its calibration), its measured position sweeping along
// the ray through the middle between them over 160 frames. The old choice of the nearer root
// (full_ray_evidence 0) jumped 28 cm along the ray in one frame; now the child moves along the
// ray, on it in every frame.
TEST(CameraDepth, ChildMovesAlongItsRayBetweenTheRootsWithoutAJump) {
  const PinholeCamera cam = true_camera();
  const Vec3 t = translation_of(cam), c = cam.centre_keyrig(t);
  const Vec3 parent(0.0, 1.0, 0.0);
  const Vec3 d = (parent + Vec3(0.45, 0.0, 0.1) - c).normalized();  // the child's ray
  const Vec3 mid = c + (parent - c).dot(d) * d;                     // its point nearest the parent
  const double r = (mid - parent).norm(), h = 0.14;
  BoneLengths b;
  b.bones = {{0, 1}};
  b.length_m = {std::sqrt(r * r + h * h)};
  const DepthModel model = make_depth_model({-1, 0}, b);
  const std::vector<float> conf(2, 1.0f);
  const std::vector<Vec2> pixels = {cam.project(cam.camera_from_keyrig * parent + t),
                                    cam.project(cam.camera_from_keyrig * (mid + 0.1 * d) + t)};
  auto sweep = [&](const DepthRepairParams& params, double& largest_step, double& off_ray) {
    largest_step = off_ray = 0.0;
    std::vector<Vec3> previous;
    for (int f = 0; f <= 160; ++f) {
      const double u = -0.08 + 0.16 * f / 160.0;
      std::vector<Vec3> p = {parent, mid + u * d};
      const auto counts = repair_depth_camera_frame(model, params, cam, &t, {}, conf, pixels, conf, p, previous);
      EXPECT_EQ(counts.on_ray, 1) << f;
      off_ray = std::max(off_ray, ((p[1] - c) - (p[1] - c).dot(d) * d).norm());
      if (f > 10) largest_step = std::max(largest_step, (p[1] - previous[1]).norm());  // after the start
      previous = p;
    }
  };
  double step = 0.0, step_old = 0.0, off = 0.0, off_old = 0.0;
  sweep({}, step, off);
  sweep({.full_ray_evidence = 0.0}, step_old, off_old);
  std::printf("[camera] child swept along its ray between the two roots: largest step %.1f mm (nearer root: %.1f mm)\n",
              1000 * step, 1000 * step_old);
  EXPECT_LT(step, 0.03);
  EXPECT_GT(step_old, 0.2);
  EXPECT_LT(off, 1e-9);
  // A point missing in the previous frame (not finite) gives no temporal prior: still on the ray.
  std::vector<Vec3> p = {parent, mid + 0.05 * d};
  const std::vector<Vec3> previous = {parent, Vec3::Constant(std::nan(""))};
  const auto counts = repair_depth_camera_frame(model, {}, cam, &t, {}, conf, pixels, conf, p, previous);
  EXPECT_EQ(counts.on_ray, 1);
  EXPECT_LT(((p[1] - c) - (p[1] - c).dot(d) * d).norm(), 1e-9);
  EXPECT_NEAR((p[1] - mid).dot(d), 0.05 / 0.8, 1e-9);  // the vote alone, proportional
}

TEST(CameraDepth, MissedRaysAndMissingPixelsFallBack) {
  const Synthetic s = synthetic(4);
  const PinholeCamera cam = true_camera();
  const Vec3 t = translation_of(cam);
  const std::vector<Vec3> truth(s.clip.positions.begin(), s.clip.positions.begin() + 8);
  DepthModel model = model_for(truth);
  model.length_m[2] = 0.2;  // far shorter than the 2D separation of points 1 and 2: the ray misses
  std::vector<float> pconf(8, 1.0f);
  pconf[4] = 0.0f;  // point 4's 2D point is missing
  std::vector<Vec3> p = truth;
  const auto counts = repair_depth_camera_frame(model, {}, cam, &t, {}, std::span(s.clip.confidence).subspan(0, 8),
                                                std::span(s.image.pixels).subspan(0, 8), pconf, p);
  EXPECT_EQ(counts.ray_missed, 1);
  EXPECT_EQ(counts.no_pixel, 1);
  EXPECT_EQ(counts.on_ray, 5);
  // A missed ray: the point of the bone's sphere nearest to the ray.
  EXPECT_NEAR((p[2] - p[1]).norm(), 0.2, 1e-9);
  const Vec3 d = cam.ray_keyrig(s.image.pixel(0, 2)), c = cam.centre_keyrig(t);
  auto ray_distance = [&](const Vec3& x) { return ((x - c) - (x - c).dot(d) * d).norm(); };
  EXPECT_NEAR(ray_distance(p[2]), ray_distance(p[1]) - 0.2, 1e-9);
  EXPECT_LT((p[4] - truth[4]).norm(), 1e-9);
  // No translation: every point gets the orthographic rule along the optical axis.
  std::vector<Vec3> q = truth;
  const auto none = repair_depth_camera_frame(model_for(truth), {}, cam, nullptr, {},
                                              std::span(s.clip.confidence).subspan(0, 8),
                                              std::span(s.image.pixels).subspan(0, 8), pconf, q);
  EXPECT_EQ(none.frames_without_camera, 1);
  EXPECT_EQ(none.no_pixel, 7);
}

TEST(CameraDepth, ClipRepairChecksItsInputs) {
  Synthetic s = synthetic(5);
  s.image.pixels.resize(s.image.pixels.size() - 8);
  s.image.confidence.resize(s.image.confidence.size() - 8);
  keypoints::KeypointClip c = s.clip;
  auto st = repair_depth_camera_in_place(c, kParents, s.image);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("4 frames"), std::string::npos) << st.error().message;
  EXPECT_EQ(st.error().where, "<test>");
  s = synthetic(5);
  s.image.width_px = 0;
  EXPECT_FALSE(repair_depth_camera_in_place(c, kParents, s.image).ok());
  EXPECT_FALSE(fit_camera(s.clip, synthetic(5).image, {.fov_deg = 180.0}).ok());
}

}  // namespace
}  // namespace keyrig::filter
