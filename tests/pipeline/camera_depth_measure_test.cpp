// Measurements of the camera depth repair (filter/camera_depth.hpp, issue 4): the CMU walk 02_01
// as Human3.6M-17 keypoints (the clean reference), seen by a known pinhole camera (the 2D), its 3D
// corrupted by the documented noise model (eval/noise_model.hpp); and video2bvh's real dance with
// the OpenPose detections its lifter saw. The numbers printed here are the ones in
// docs/feet-and-depth.md ("Camera depth repair").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "keyrig/eval/noise_model.hpp"
#include "keyrig/filter/camera.hpp"
#include "keyrig/filter/camera_depth.hpp"
#include "keyrig/filter/depth_repair.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/io/image_points_io.hpp"
#include "keyrig/io/npy_io.hpp"
#include "keyrig/keypoints/point_tree.hpp"
#include "keyrig/pipeline/pose_pipeline.hpp"
#include "keyrig/pipeline/skeleton_source.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "support/cmu_walk.hpp"
#include "support/data_dir.hpp"

namespace keyrig {
namespace {

using keypoints::KeypointClip;
using math::Vec2;
using math::Vec3;

using test::cmu_walk_h36m;

const std::vector<int>& parents() {
  static const std::vector<int> p = keypoints::layout_point_parents(keypoints::Layout::H36M17);
  return p;
}

double mpjpe(const KeypointClip& a, const KeypointClip& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.positions.size(); ++i) s += (a.positions[i] - b.positions[i]).norm();
  return s / static_cast<double>(a.positions.size());
}

// Mean over the tree's bones of (std / mean) of the bone's length over the clip.
double bone_spread(const KeypointClip& c) {
  double total = 0.0;
  int bones = 0;
  for (const auto& [a, b] : keypoints::point_tree_bones(parents())) {
    double s = 0.0, s2 = 0.0;
    for (int f = 0; f < c.frame_count(); ++f) {
      const double l = (c.position(f, b) - c.position(f, a)).norm();
      s += l;
      s2 += l * l;
    }
    const double n = c.frame_count(), mean = s / n;
    if (mean < 1e-6) continue;  // a bone of zero length (CMU's neck and head points can coincide)
    total += std::sqrt(std::max(0.0, s2 / n - mean * mean)) / mean;
    ++bones;
  }
  return total / bones;
}

// Share of (bone, frame) whose depth offset along `axis` has the wrong sign, among those whose
// clean offset is at least 5 cm deep.
double flip_rate(const KeypointClip& c, const KeypointClip& clean, const Vec3& axis) {
  long wrong = 0, counted = 0;
  for (const auto& [a, b] : keypoints::point_tree_bones(parents()))
    for (int f = 0; f < c.frame_count(); ++f) {
      const double truth = (clean.position(f, b) - clean.position(f, a)).dot(axis);
      if (std::abs(truth) < 0.05) continue;
      ++counted;
      if ((c.position(f, b) - c.position(f, a)).dot(axis) * truth < 0.0) ++wrong;
    }
  return counted ? static_cast<double>(wrong) / static_cast<double>(counted) : 0.0;
}

struct Scene {
  KeypointClip clean, noisy;
  keypoints::ImagePoints image;
  filter::PinholeCamera camera;
};

// A 1920×1080 camera with a 60° field of view, 1.3 m high and 4 m from the walk's middle (keyrig
// +Z side), pitched 6° down; 2D = the clean clip projected + 1.5 px Gaussian noise; 3D = the noise
// model with depth ×0.4 about each frame's mean along the optical axis, 2 cm extra depth noise and
// 1 cm on every axis.
Scene make_scene() {
  Scene s;
  s.clean = cmu_walk_h36m();
  Vec3 mid = Vec3::Zero();
  for (const Vec3& p : s.clean.positions) mid += p;
  mid /= static_cast<double>(s.clean.positions.size());
  s.camera.focal_px = filter::focal_from_fov(60.0 * std::numbers::pi / 180.0, 1920, 1080);
  s.camera.principal_px = Vec2(960, 540);
  const math::Mat3 pitch = Eigen::AngleAxisd(-6.0 * std::numbers::pi / 180.0, Vec3::UnitX()).toRotationMatrix();
  s.camera.camera_from_keyrig = (pitch * math::Mat3(Vec3(1, -1, -1).asDiagonal())).transpose();
  const Vec3 centre(mid.x(), 1.3, mid.z() + 4.0);
  const Vec3 t = -(s.camera.camera_from_keyrig * centre);
  std::mt19937 rng(7);
  std::normal_distribution<double> px(0.0, 1.5);
  s.image.width_px = 1920;
  s.image.height_px = 1080;
  s.image.point_count = s.clean.point_count();
  s.image.source = "<projected>";
  for (const Vec3& p : s.clean.positions) {
    const Vec3 q = s.camera.camera_from_keyrig * p + t;
    EXPECT_GT(q.z(), 1.5);
    s.image.pixels.push_back(s.camera.project(q) + Vec2(px(rng), px(rng)));
    s.image.confidence.push_back(1.0f);
  }
  eval::NoiseParams np;
  np.seed = 5;
  np.position_sigma_m = 0.01;
  np.depth_sigma_m = 0.02;
  np.depth_scale = 0.4;
  np.camera_axis = s.camera.axis_keyrig();
  auto noisy = eval::add_noise(s.clean, np);
  EXPECT_TRUE(noisy.ok());
  s.noisy = std::move(noisy->clip);
  return s;
}

TEST(CameraDepthMeasure, ProjectedWalkCameraAgainstOrthographicRepair) {
  const Scene s = make_scene();
  const Vec3 axis = s.camera.axis_keyrig();
  auto ortho = filter::repair_depth(s.noisy, parents(), {.depth_axis = axis});
  ASSERT_TRUE(ortho.ok());
  KeypointClip cam = s.noisy;
  filter::PinholeCamera fitted;
  filter::CameraRepairCounts counts;
  ASSERT_TRUE(filter::repair_depth_camera_in_place(cam, parents(), s.image, {}, {}, {.quantile = 0.6}, &fitted, &counts).ok());
  const double angle = Eigen::AngleAxisd(fitted.camera_from_keyrig * s.camera.camera_from_keyrig.transpose()).angle();
  const double e_raw = mpjpe(s.noisy, s.clean), e_ortho = mpjpe(*ortho, s.clean), e_cam = mpjpe(cam, s.clean);
  std::printf("[camera] CMU 02_01 seen from 4 m (60 deg FOV, 1.5 px noise), 3D depth x0.4 + 2 cm depth + 1 cm noise:\n"
              "[camera]   MPJPE none %.1f mm, orthographic %.1f mm, camera %.1f mm\n"
              "[camera]   bone-length spread (std/mean) none %.3f, orthographic %.3f, camera %.3f (clean %.3f)\n"
              "[camera]   wrong-sign depth offsets (bones >= 5 cm deep) none %.1f %%, orthographic %.1f %%, camera %.1f %%\n"
              "[camera]   fitted rotation %.2f deg off; depth gain %.2f; %ld on rays, %ld rays missed, %ld without 2D, %ld kept\n",
              1000 * e_raw, 1000 * e_ortho, 1000 * e_cam, bone_spread(s.noisy), bone_spread(*ortho), bone_spread(cam),
              bone_spread(s.clean), 100 * flip_rate(s.noisy, s.clean, axis), 100 * flip_rate(*ortho, s.clean, axis),
              100 * flip_rate(cam, s.clean, axis), angle * 180 / std::numbers::pi, counts.depth_gain, counts.on_ray, counts.ray_missed,
              counts.no_pixel, counts.kept);
  // The repair with the known camera (calibrated: only the per-frame translations fitted).
  KeypointClip known = s.noisy;
  const filter::DepthModel model = filter::make_depth_model(
      parents(), filter::calibrate_bone_lengths(s.noisy, keypoints::point_tree_bones(parents()), {.quantile = 0.6}));
  filter::CameraRepairCounts known_counts;
  const size_t n = static_cast<size_t>(known.point_count());
  for (int f = 0; f < known.frame_count(); ++f) {
    const size_t base = static_cast<size_t>(f) * n;
    const auto points = std::span<Vec3>(known.positions).subspan(base, n);
    const auto conf = std::span<const float>(known.confidence).subspan(base, n);
    const auto pixels = std::span<const Vec2>(s.image.pixels).subspan(base, n);
    const auto pconf = std::span<const float>(s.image.confidence).subspan(base, n);
    const auto previous = f > 0 ? std::span<const Vec3>(known.positions).subspan(base - n, n) : std::span<const Vec3>{};
    Vec3 t;
    const bool ok = filter::fit_frame_translation(s.camera, points, conf, pixels, pconf, 0.5, t);
    known_counts += filter::repair_depth_camera_frame(model, {}, s.camera, ok ? &t : nullptr, {.gain = counts.depth_gain, .noise_ratio = counts.noise_ratio}, conf,
                                                      pixels, pconf, points, previous);
  }
  const double e_known = mpjpe(known, s.clean);
  std::printf("[camera]   known camera: MPJPE %.1f mm, bone spread %.3f, wrong sign %.1f %%; %ld on rays, %ld missed\n",
              1000 * e_known, bone_spread(known), 100 * flip_rate(known, s.clean, axis), known_counts.on_ray,
              known_counts.ray_missed);
  // Both repairs beat the raw points. Since depth passes continuously through the camera plane
  // (DepthRepairParams::full_depth_evidence, full_ray_evidence; 2026-12-21) the orthographic
  // repair is the better of the two on this walk unless the camera is known: with the fitted
  // one (rotation 4.4° off here) the camera path loses to it (docs/feet-and-depth.md).
  EXPECT_LT(e_ortho, 0.9 * e_raw);
  EXPECT_LT(e_cam, e_raw);
  EXPECT_LT(e_known, e_ortho);
  EXPECT_LT(e_known, 0.9 * e_cam);
  EXPECT_LT(bone_spread(cam), bone_spread(s.noisy));
  EXPECT_LT(bone_spread(known), bone_spread(*ortho));
  for (double q : {0.75, 0.9}) {
    KeypointClip c = s.noisy;
    filter::CameraRepairCounts qc;
    ASSERT_TRUE(filter::repair_depth_camera_in_place(c, parents(), s.image, {}, {}, {.quantile = q}, nullptr, &qc).ok());
    std::printf("[camera]   bone-length quantile %.2f: MPJPE %.1f mm, wrong sign %.1f %%, %ld missed\n", q,
                1000 * mpjpe(c, s.clean), 100 * flip_rate(c, s.clean, axis), qc.ray_missed);
  }
  // The focal length is not fitted: the result with a wrong field of view.
  for (double fov : {45.0, 75.0}) {
    KeypointClip c = s.noisy;
    ASSERT_TRUE(filter::repair_depth_camera_in_place(c, parents(), s.image, {.fov_deg = fov}).ok());
    std::printf("[camera]   assumed FOV %.0f deg (true 60): MPJPE %.1f mm\n", fov, 1000 * mpjpe(c, s.clean));
  }
}

TEST(CameraDepthMeasure, PoseClipUsesTheCameraWhenImagePointsAreGiven) {
  const Scene s = make_scene();
  auto model = io::load_gltf(test::require_data_file("models/gltf/CesiumMan.glb"));
  ASSERT_TRUE(model.ok());
  const skeleton::Skeleton& rig = model->skeleton;
  pipeline::PoseOptions base{.depth = pipeline::DepthMode::None, .feet = pipeline::FeetMode::Free};
  auto clean = pipeline::pose_clip(rig, s.clean, {}, {}, {}, base);
  ASSERT_TRUE(clean.ok());
  pipeline::PoseOptions ortho_opts = base;
  ortho_opts.depth = pipeline::DepthMode::Auto;
  pipeline::PoseOptions cam_opts = ortho_opts;
  cam_opts.image_points = s.image;
  auto ortho = pipeline::pose_clip(rig, s.noisy, {}, {}, {}, ortho_opts);
  auto cam = pipeline::pose_clip(rig, s.noisy, {}, {}, {}, cam_opts);
  ASSERT_TRUE(ortho.ok());
  ASSERT_TRUE(cam.ok()) << cam.error().to_string();
  EXPECT_FALSE(ortho->camera.has_value());
  ASSERT_TRUE(cam->camera.has_value());
  EXPECT_GT(cam->camera_counts.on_ray, 0);
  // Rig joints (root-relative) against the rig posed from the clean clip.
  auto joint_error = [&](const pipeline::PoseResult& r) {
    double sum = 0.0;
    long n = 0;
    skeleton::Pose pa, pb;
    for (size_t f = 0; f < r.solved.times_s.size(); ++f) {
      solve::pose_at(rig, r.solved, static_cast<int>(f), pa);
      solve::pose_at(rig, clean->solved, static_cast<int>(f), pb);
      const auto a = skeleton::joint_positions(rig, pa), b = skeleton::joint_positions(rig, pb);
      const int root = r.solved.root_joint;
      for (size_t j = 0; j < a.size(); ++j, ++n)
        sum += ((a[j] - a[static_cast<size_t>(root)]) - (b[j] - b[static_cast<size_t>(root)])).norm();
    }
    return sum / static_cast<double>(n);
  };
  const double e_ortho = joint_error(*ortho), e_cam = joint_error(*cam);
  std::printf("[camera] CesiumMan posed from the corrupted walk, root-relative joints vs the clean solve: "
              "--depth auto %.1f mm, with --image-points %.1f mm\n", 1000 * e_ortho, 1000 * e_cam);
  // Stream filtering cannot fit a camera on the whole clip: one clear error.
  pipeline::PoseOptions stream = cam_opts;
  stream.filter = filter::FilterMode::Stream;
  auto st = pipeline::pose_clip(rig, s.noisy, {}, {}, {}, stream);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().where, "--image-points");
}

TEST(CameraDepthMeasure, Video2bvhDanceAgainstItsOpenPoseDetections) {
  io::NpyKeypointOptions o;
  o.metres_per_unit = 0.001;
  o.up = "+z";
  auto clip = io::read_npy_keypoints(test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy"), o);
  ASSERT_TRUE(clip.ok());
  // The video's size is not published; its detections reach x = 1257, y = 1075: 1920×1080 assumed.
  auto image = io::read_npy_image_points(test::require_data_file("keypoints/video2bvh_cxk/2d_pose.npy"), *clip,
                                         {.width_px = 1920, .height_px = 1080});
  ASSERT_TRUE(image.ok());
  auto camera = filter::fit_camera(*clip, *image);
  ASSERT_TRUE(camera.ok());
  const filter::ReprojectionError raw = filter::reprojection_error(*clip, *image, *camera);
  auto ortho = filter::repair_depth(*clip, parents());
  ASSERT_TRUE(ortho.ok());
  const filter::ReprojectionError e_ortho = filter::reprojection_error(*ortho, *image, *camera);
  KeypointClip cam = *clip;
  filter::CameraRepairCounts counts;
  ASSERT_TRUE(filter::repair_depth_camera_in_place(cam, parents(), *image, {}, {}, {.quantile = 0.6}, nullptr, &counts).ok());
  const filter::ReprojectionError e_cam = filter::reprojection_error(cam, *image, *camera);
  const Vec3 axis = camera->axis_keyrig();
  std::printf("[camera] video2bvh dance (900 frames), OpenPose BODY_25 2D, 1920x1080, 60 deg FOV: camera looks "
              "along (%.3f %.3f %.3f), focal %.0f px\n"
              "[camera]   reprojection rms (median) px: lifter 3D %.1f (%.1f), orthographic repair %.1f (%.1f), "
              "camera repair %.1f (%.1f)\n"
              "[camera]   bone-length spread: lifter %.3f, orthographic %.3f, camera %.3f\n"
              "[camera]   %ld on rays, %ld rays missed, %ld without 2D, %ld kept, %d frames without a camera\n",
              axis.x(), axis.y(), axis.z(), camera->focal_px, raw.rms_px, raw.median_px, e_ortho.rms_px,
              e_ortho.median_px, e_cam.rms_px, e_cam.median_px, bone_spread(*clip), bone_spread(*ortho),
              bone_spread(cam), counts.on_ray, counts.ray_missed, counts.no_pixel, counts.kept,
              counts.frames_without_camera);
  EXPECT_LT(e_cam.median_px, 0.5 * raw.median_px);
  EXPECT_LT(bone_spread(cam), bone_spread(*clip));
  EXPECT_EQ(counts.frames_without_camera, 0);
}

}  // namespace
}  // namespace keyrig
