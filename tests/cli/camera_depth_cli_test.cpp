// End-to-end: `keyrig pose --image-points FILE.npy --image-size WxH [--camera-fov DEG]` on
// video2bvh's dance and the OpenPose detections its lifter saw.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/data_dir.hpp"
#include "support/run_cli.hpp"

using namespace keyrig;

TEST(CliCameraDepth, ImagePointsSwitchDepthAutoToTheCamera) {
  const std::string npy = test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy");
  const std::string npy2d = test::require_data_file("keypoints/video2bvh_cxk/2d_pose.npy");
  const std::string model = test::require_data_file("keypoints/video2bvh_cxk/cxk.bvh");
  const std::string dir = test::scratch_dir("camera_depth_cli");
  const std::vector<std::string> base = {"pose", model, npy, "--units", "mm", "--up", "+z", "--model-up", "+z"};
  auto with = [&](std::vector<std::string> extra, const std::string& out) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    a.push_back("-o");
    a.push_back(dir + "/" + out);
    return test::run_cli(a);
  };
  const test::CliResult c = with({"--image-points", npy2d, "--image-size", "1920x1080"}, "camera.bvh");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(c.output.find("depth auto"), std::string::npos) << c.output;
  EXPECT_NE(c.output.find("keyrig: camera: focal 1663 px"), std::string::npos) << c.output;  // 60° across 1920 px
  const test::CliResult o = with({}, "ortho.bvh");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_EQ(o.output.find("keyrig: camera:"), std::string::npos) << o.output;

  // Bad input: one clear error naming the flag or file, exit 64, no output written.
  const std::string out = dir + "/bad.bvh";
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"--image-points", npy2d},                                   // no size
        std::vector<std::string>{"--image-points", npy2d, "--image-size", "1920"},           // bad size
        std::vector<std::string>{"--image-points", npy, "--image-size", "1920x1080"},        // 3D, not 2D
        std::vector<std::string>{"--image-points", npy2d, "--image-size", "1920x1080", "--filter", "stream"},
        std::vector<std::string>{"--image-points", npy2d, "--image-size", "1920x1080", "--depth", "none"}}) {
    const test::CliResult b = with(bad, "bad.bvh");
    EXPECT_TRUE(b.exit_code == 64 || b.exit_code == 65) << b.exit_code << ": " << b.output;  // usage or input
    EXPECT_TRUE(b.output.find("--image-size") != std::string::npos || b.output.find("2d_pose.npy") != std::string::npos ||
                b.output.find("3d_pose.npy") != std::string::npos || b.output.find("--image-points") != std::string::npos)
        << b.output;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
  // Said plainly: 3D keypoints given as image points; image points that --depth none would ignore.
  EXPECT_NE(with({"--image-points", npy, "--image-size", "1920x1080"}, "bad.bvh").output.find("3D keypoints go as KEYPOINTS"),
            std::string::npos);
  EXPECT_NE(with({"--image-points", npy2d, "--image-size", "1920x1080", "--depth", "none"}, "bad.bvh")
                .output.find("would be ignored"),
            std::string::npos);
}
