// End-to-end: `keyrig render` writes PNG pictures and contact sheets, and refuses bad options.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/data_dir.hpp"
#include "support/run_cli.hpp"

using namespace keyrig;

namespace {

// Width and height from a PNG's IHDR chunk (bytes 16..23, big-endian); {0, 0} if not a PNG.
std::pair<std::uint32_t, std::uint32_t> png_size(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  unsigned char h[24] = {};
  f.read(reinterpret_cast<char*>(h), sizeof h);
  if (!f || h[1] != 'P' || h[2] != 'N' || h[3] != 'G') return {0, 0};
  auto be = [&](int o) {
    return std::uint32_t(h[o]) << 24 | std::uint32_t(h[o + 1]) << 16 |
           std::uint32_t(h[o + 2]) << 8 | h[o + 3];
  };
  return {be(16), be(20)};
}

}  // namespace

TEST(CliRender, OneFrameAndAContactSheet) {
  const std::string cesium = test::require_data_file("models/gltf/CesiumMan.glb");
  const std::string dir = test::scratch_dir("render_cli");
  const std::string one = dir + "/one.png", sheet = dir + "/sheet.png";
  std::filesystem::remove(one);
  std::filesystem::remove(sheet);
  {
    const test::CliResult r =
        test::run_cli({"render", cesium, "-o", one, "--width", "120", "--height", "90"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(png_size(one), (std::pair<std::uint32_t, std::uint32_t>{120, 90}));
  }
  {
    // Seven frames of its own walk in 3 columns: a 3 × 3 grid.
    const test::CliResult r =
        test::run_cli({"render", cesium, cesium, "-o", sheet, "--frames", "0-12:2", "--width", "64",
                       "--height", "80", "--columns", "3"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("rendered 7 frames"), std::string::npos) << r.output;
    EXPECT_EQ(png_size(sheet), (std::pair<std::uint32_t, std::uint32_t>{192, 240}));
  }
}

// The keypoints are drawn where `keyrig pose` put the subject: a lifter's hips are held in place
// and pose moved them by their feet, so render moves them too (they were 0.5-1 m off the rig late
// in the dance); --root-motion keep draws them as given.
TEST(CliRender, KeypointsMoveAsPoseMovedThem) {
  const std::string cesium = test::require_data_file("models/gltf/CesiumMan.glb");
  const std::string npy = test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy");
  const std::string dir = test::scratch_dir("render_cli");
  const std::string posed = dir + "/dance.glb", sheet = dir + "/dance.png";
  const test::CliResult p = test::run_cli({"pose", cesium, npy, "--units", "mm", "--up", "+z", "-o", posed});
  ASSERT_EQ(p.exit_code, 0) << p.output;
  ASSERT_NE(p.output.find("by its feet"), std::string::npos) << p.output;
  const std::vector<std::string> base = {"render", cesium, posed, "--keypoints", npy, "--units", "mm", "--up", "+z",
                                         "--frames", "0,450,899", "--width", "64", "--height", "64", "-o", sheet};
  const test::CliResult moved = test::run_cli(base);
  ASSERT_EQ(moved.exit_code, 0) << moved.output;
  EXPECT_NE(moved.output.find("keypoints moved by their feet"), std::string::npos) << moved.output;
  // One drawn frame decides nothing: the whole clip does (the last frame alone used to keep them).
  std::vector<std::string> last = base;
  last[10] = "899";
  const test::CliResult one = test::run_cli(last);
  ASSERT_EQ(one.exit_code, 0) << one.output;
  EXPECT_NE(one.output.find("keypoints moved by their feet"), std::string::npos) << one.output;
  std::vector<std::string> keep = base;
  keep.insert(keep.end(), {"--root-motion", "keep"});
  const test::CliResult kept = test::run_cli(keep);
  ASSERT_EQ(kept.exit_code, 0) << kept.output;
  EXPECT_EQ(kept.output.find("keypoints moved"), std::string::npos) << kept.output;
}

TEST(CliRender, BadOptionsFailWithClearErrors) {
  const std::string cesium = test::require_data_file("models/gltf/CesiumMan.glb");
  const std::string dir = test::scratch_dir("render_cli");
  {
    const test::CliResult r =
        test::run_cli({"render", cesium, cesium, "-o", dir + "/x.png", "--frames", "0-100000"});
    EXPECT_EQ(r.exit_code, 64) << r.output;
    EXPECT_NE(r.output.find("out of range"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir + "/x.png"));
  }
  {
    const test::CliResult r =
        test::run_cli({"render", cesium, cesium, "-o", dir + "/x.png", "--frames", "1,a"});
    EXPECT_EQ(r.exit_code, 64) << r.output;
    EXPECT_NE(r.output.find("--frames"), std::string::npos) << r.output;
  }
  {
    const test::CliResult r = test::run_cli({"render", cesium, "-o", dir + "/x.jpg"});
    EXPECT_EQ(r.exit_code, 64) << r.output;
  }
  {  // A sheet too large to hold (90 frames of 4096 x 4096 crashed after 2 minutes at 14 GB; CesiumMan has 48).
    const test::CliResult r = test::run_cli(
        {"render", cesium, cesium, "-o", dir + "/x.png", "--frames", "0-47:1", "--width", "4096", "--height", "4096"});
    EXPECT_EQ(r.exit_code, 64) << r.output;
    EXPECT_NE(r.output.find("render fewer frames or smaller"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir + "/x.png"));
  }
  {
    const test::CliResult r = test::run_cli({"render", dir + "/missing.glb", "-o", dir + "/x.png"});
    EXPECT_EQ(r.exit_code, 66) << r.output;
    EXPECT_NE(r.output.find("missing.glb"), std::string::npos) << r.output;
  }
}

// Bandai's actor onto CesiumMan: very different proportions, so eval says positions are not
// comparable (and still measures directions).
TEST(CliEval, DifferentProportionsAreFlaggedAsNotComparable) {
  const std::string cesium = test::require_data_file("models/gltf/CesiumMan.glb");
  const std::string clip = test::require_data_file("bvh/bandai_namco/dataset-1_run_normal_001.bvh");
  const std::string dir = test::scratch_dir("eval_bandai");
  const std::string out = dir + "/run.glb", json = dir + "/run.json";
  ASSERT_EQ(test::run_cli({"pose", cesium, clip, "--filter", "none", "--depth", "none", "--feet", "free", "-o", out}).exit_code, 0);
  const test::CliResult r = test::run_cli({"eval", cesium, out, clip, "--json", json});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("mostly measure proportions"), std::string::npos) << r.output;
  std::ifstream f(json);
  std::stringstream s;
  s << f.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(s.str());
  EXPECT_FALSE(j["positions"]["comparable"].get<bool>());
  EXPECT_GT(j["positions"]["proportion_mismatch"].get<double>(), 0.1);
  EXPECT_LT(j["summary"]["reference_median_deg"]["max"].get<double>(), 5.0);
  ASSERT_EQ(j["feet"].size(), 2u);
}
