// MediaPipe image landmarks next to world landmarks (MediaPipe Tasks' PoseLandmarkerResult:
// "landmarks" are normalized image coordinates, "worldLandmarks" metres): the clip comes from the
// world ones, io::read_mediapipe_image_points turns the image ones into pixels, and `keyrig pose
// KEYPOINTS.json --image-size WxH` repairs depth on the camera rays from them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/filter/camera.hpp"
#include "keyrig/io/image_points_io.hpp"
#include "keyrig/io/keypoints_io.hpp"
#include "support/data_dir.hpp"
#include "support/run_cli.hpp"

namespace keyrig {
namespace {

using nlohmann::json;

std::string write(const std::string& name, const std::string& text) {
  const std::string path = test::scratch_dir("mediapipe_image") + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

json landmark(double x, double y, double z, double visibility, double presence = 1.0) {
  return {{"x", x}, {"y", y}, {"z", z}, {"visibility", visibility}, {"presence", presence}};
}

// Frame f, landmark i: world (0.01 i, −0.02 i + f, 0.003 i), image (0.3 + 0.01 i, 0.2 + 0.005 i).
json tasks_frame(int f, bool empty = false) {
  json world = json::array(), image = json::array();
  if (!empty)
    for (int i = 0; i < 33; ++i) {
      world.push_back(landmark(0.01 * i, -0.02 * i + f, 0.003 * i, 0.9));
      image.push_back(landmark(0.3 + 0.01 * i, 0.2 + 0.005 * i + 0.01 * f, -0.1, 0.8, 0.5));
    }
  return {{"timestamp_ms", 40 * f}, {"landmarks", image}, {"worldLandmarks", world}};
}

TEST(MediaPipeImageLandmarks, WorldFromWorldLandmarksPixelsFromTheImageOnes) {
  const json doc = {{"frames", {tasks_frame(0), tasks_frame(1), tasks_frame(2, true)}}};
  const std::string path = write("tasks.json", doc.dump());
  auto clip = io::read_keypoints(path);
  ASSERT_TRUE(clip) << clip.error().to_string();
  ASSERT_EQ(clip->frame_count(), 3);
  // The world landmarks, not the image ones: x as written (the axis change keeps x).
  for (int i = 0; i < 33; ++i) EXPECT_NEAR(clip->position(0, i).x(), 0.01 * i, 1e-12) << i;
  EXPECT_NEAR(clip->position(1, 5).z(), -0.015, 1e-12);  // z → −z
  EXPECT_EQ(clip->conf(2, 0), 0.0f);                      // no pose in frame 2
  auto image = io::read_mediapipe_image_points(path, *clip, {.width_px = 640, .height_px = 480});
  ASSERT_TRUE(image) << image.error().to_string();
  EXPECT_EQ(image->point_count, 33);
  EXPECT_EQ(image->frame_count(), 3);
  EXPECT_NEAR(image->pixel(1, 10).x(), 640.0 * 0.4, 1e-9);
  EXPECT_NEAR(image->pixel(1, 10).y(), 480.0 * (0.2 + 0.05 + 0.01), 1e-9);
  EXPECT_NEAR(image->conf(1, 10), 0.4f, 1e-6);  // visibility × presence
  EXPECT_EQ(image->conf(2, 10), 0.0f);
}

TEST(MediaPipeImageLandmarks, FilesWithoutImageLandmarksAreClearErrors) {
  // keyrig's own shape: "landmarks" alone are world landmarks, as before; no image landmarks.
  json legacy = {{"frames", json::array()}};
  for (int f = 0; f < 2; ++f) {
    json frame = tasks_frame(f);
    frame.erase("worldLandmarks");
    legacy["frames"].push_back(frame);
  }
  const std::string legacy_path = write("legacy.json", legacy.dump());
  auto clip = io::read_keypoints(legacy_path);
  ASSERT_TRUE(clip) << clip.error().to_string();
  EXPECT_NEAR(clip->position(0, 10).x(), 0.4, 1e-12);  // read as world, as documented
  auto none = io::read_mediapipe_image_points(legacy_path, *clip, {.width_px = 640, .height_px = 480});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::Format);
  EXPECT_NE(none.error().where.find("legacy.json"), std::string::npos) << none.error().to_string();
  // Bare arrays of landmarks are world landmarks only.
  const std::string bare = write("bare.json", demo::to_mediapipe_world_json(demo::synthesize_mediapipe_clip()));
  auto bare_clip = io::read_keypoints(bare);
  ASSERT_TRUE(bare_clip) << bare_clip.error().to_string();
  auto bare_image = io::read_mediapipe_image_points(bare, *bare_clip, {.width_px = 640, .height_px = 480});
  ASSERT_FALSE(bare_image);
  EXPECT_NE(bare_image.error().to_string().find("world landmarks"), std::string::npos) << bare_image.error().to_string();
  // The pairing is checked: size, layout, frame count.
  const std::string tasks = write("tasks2.json", json({{"frames", {tasks_frame(0), tasks_frame(1)}}}).dump());
  auto two = io::read_keypoints(tasks);
  ASSERT_TRUE(two);
  EXPECT_FALSE(io::read_mediapipe_image_points(tasks, *two, {.width_px = 0, .height_px = 480}));
  EXPECT_FALSE(io::read_mediapipe_image_points(tasks, *bare_clip, {.width_px = 640, .height_px = 480}));
  keypoints::KeypointClip other = *two;
  other.layout = "h36m17";
  EXPECT_FALSE(io::read_mediapipe_image_points(tasks, other, {.width_px = 640, .height_px = 480}));
}

// End to end: the built-in MediaPipe motion seen by a 60° camera 3 m in front of the subject,
// written as PoseLandmarkerResult frames; `--image-size` alone switches depth auto to the camera
// fitted from the file's own image landmarks, which looks along the subject's −Z as the real one.
TEST(MediaPipeImageLandmarks, PoseUsesTheFilesOwnImageLandmarks) {
  const keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip();
  filter::PinholeCamera camera;  // camera_from_keyrig = diag(1, −1, −1): looking along keyrig −Z
  const int width = 1280, height = 720;
  camera.focal_px = filter::focal_from_fov(60.0 * 3.14159265358979 / 180.0, width, height);
  camera.principal_px = math::Vec2(width / 2.0, height / 2.0);
  const math::Vec3 centre(0.0, 1.0, 3.0);
  json frames = json::array();
  for (int f = 0; f < clip.frame_count(); ++f) {
    json world = json::array(), image = json::array();
    const math::Vec3 hips = 0.5 * (clip.position(f, 23) + clip.position(f, 24));
    for (int i = 0; i < clip.point_count(); ++i) {
      const math::Vec3 p = clip.position(f, i), w = p - hips;
      world.push_back(landmark(w.x(), -w.y(), -w.z(), clip.conf(f, i)));
      const math::Vec2 px = camera.project(camera.camera_from_keyrig * (p - centre));
      image.push_back(landmark(px.x() / width, px.y() / height, 0.0, clip.conf(f, i)));
    }
    frames.push_back({{"timestamp_ms", 1000.0 * clip.times_s[static_cast<size_t>(f)]}, {"landmarks", image},
                      {"worldLandmarks", world}});
  }
  const std::string path = write("demo_tasks.json", json({{"frames", frames}}).dump());
  const std::string model = test::require_data_file("models/gltf/CesiumMan.glb");
  const std::string dir = test::scratch_dir("mediapipe_image");
  const test::CliResult r =
      test::run_cli({"pose", model, path, "--image-size", "1280x720", "-o", dir + "/camera.glb"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const size_t at = r.output.find("keyrig: camera: focal ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const size_t look = r.output.find("looking along (", at);
  ASSERT_NE(look, std::string::npos) << r.output;
  double axis[3] = {0, 0, 0};
  ASSERT_EQ(std::sscanf(r.output.c_str() + look, "looking along (%lf %lf %lf)", &axis[0], &axis[1], &axis[2]), 3)
      << r.output;
  EXPECT_LT(axis[2], -0.95) << r.output;  // along −Z, as the camera that made the points
  const test::CliResult plain = test::run_cli({"pose", model, path, "-o", dir + "/plain.glb"});
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(plain.output.find("keyrig: camera:"), std::string::npos) << plain.output;
  // --image-size with keypoints that have no image landmarks (and no --image-points): an error.
  const std::string bare = write("bare_cli.json", demo::to_mediapipe_world_json(clip));
  const test::CliResult bad = test::run_cli({"pose", model, bare, "--image-size", "1280x720", "-o", dir + "/bad.glb"});
  EXPECT_NE(bad.exit_code, 0) << bad.output;
  EXPECT_NE(bad.output.find("bare_cli.json"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.glb"));
}

}  // namespace
}  // namespace keyrig
