// End-to-end: `keyrig pose --depth auto|none|SCALE --feet lock|free --ground place|keep --joint-limits hinges|all|off`.
#include <gtest/gtest.h>

#include "support/data_dir.hpp"
#include "support/run_cli.hpp"

using namespace keyrig;

TEST(CliFeetDepth, DefaultsFollowTheInputAndFlagsOverrideThem) {
  const std::string npy = test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy");
  const std::string model = test::require_data_file("models/gltf/CesiumMan.glb");
  const std::string dir = test::scratch_dir("feet_depth_cli");
  const std::vector<std::string> base = {"pose", model, npy, "--layout", "h36m17", "--units", "mm", "--up", "+z"};
  auto with = [&](std::vector<std::string> extra, const std::string& out) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    a.push_back("-o");
    a.push_back(dir + "/" + out);
    return test::run_cli(a);
  };
  const test::CliResult d = with({}, "default.glb");
  ASSERT_EQ(d.exit_code, 0) << d.output;
  EXPECT_NE(d.output.find("depth auto (the tracker's depth: gain "), std::string::npos) << d.output;
  // The floor the dance was levelled on, and from what (its feet travel; some frames stand still).
  EXPECT_NE(d.output.find("x its noise across); floor levelled by "), std::string::npos) << d.output;
  EXPECT_NE(d.output.find(" still foot samples, the balance of "), std::string::npos) << d.output;
  EXPECT_NE(d.output.find(" standing frames); feet locked ("), std::string::npos) << d.output;
  EXPECT_NE(d.output.find("joint limits hinges"), std::string::npos) << d.output;  // knees and elbows by default
  const test::CliResult l = with({"--joint-limits", "all"}, "limits.glb");
  ASSERT_EQ(l.exit_code, 0) << l.output;
  EXPECT_NE(l.output.find("joint limits all"), std::string::npos) << l.output;
  const test::CliResult s = with({"--depth", "2.5", "--feet", "free", "--joint-limits", "off"}, "scaled.glb");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_NE(s.output.find("depth scaled; feet free; joint limits off"), std::string::npos) << s.output;
  const test::CliResult n = with({"--depth", "none"}, "none.glb");
  ASSERT_EQ(n.exit_code, 0) << n.output;
  EXPECT_NE(n.output.find("depth none"), std::string::npos) << n.output;
  for (const char* bad : {"0", "-1", "abc", "2x"}) {
    const test::CliResult b = with({"--depth", bad}, "bad.glb");
    EXPECT_EQ(b.exit_code, 64) << bad << ": " << b.output;
    EXPECT_NE(b.output.find("--depth"), std::string::npos) << b.output;
  }
  EXPECT_EQ(with({"--feet", "skate"}, "bad.glb").exit_code, 64);
  EXPECT_EQ(with({"--joint-limits", "some"}, "bad.glb").exit_code, 64);
  EXPECT_EQ(with({"--joint-limits", "knees"}, "bad.glb").exit_code, 64);  // the knee-only set became hinges
}

TEST(CliFeetDepth, MocapClipsGetNoDepthRepairByDefault) {
  const std::string bvh = test::require_data_file("bvh/bandai_namco/dataset-1_run_normal_001.bvh");
  const std::string model = test::require_data_file("models/gltf/CesiumMan.glb");
  const test::CliResult r = test::run_cli({"pose", model, bvh, "-o", test::scratch_dir("feet_depth_cli") + "/run.glb"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("depth none; feet locked"), std::string::npos) << r.output;
}

// `--ground place|keep`: a mocap walk retargeted onto the robot (which floated 0.14 m) is placed by
// default and says by how much; keep leaves the root as solved; a stream is placed by a running
// offset that ends near the offline one.
TEST(CliFeetDepth, GroundPlacementIsTheDefaultForMocapAndCanBeKept) {
  const std::string bvh = test::require_data_file("bvh/cmu/02_01.bvh");
  const std::string model = test::require_data_file("models/gltf/robot_quaternius.glb");
  const std::string dir = test::scratch_dir("feet_depth_cli");
  auto run = [&](std::vector<std::string> extra, const std::string& out) {
    std::vector<std::string> a = {"pose", model, bvh, "--units", "0.056444", "-o", dir + "/" + out};
    a.insert(a.end(), extra.begin(), extra.end());
    return test::run_cli(a);
  };
  const test::CliResult d = run({}, "ground_default.glb");
  ASSERT_EQ(d.exit_code, 0) << d.output;
  const size_t at = d.output.find("placed on the ground (root ");
  ASSERT_NE(at, std::string::npos) << d.output;
  const double offset = std::stod(d.output.substr(at + std::string("placed on the ground (root ").size()));
  EXPECT_LT(offset, -0.1) << d.output;
  EXPECT_GT(offset, -0.2) << d.output;
  const test::CliResult k = run({"--ground", "keep"}, "ground_keep.glb");
  ASSERT_EQ(k.exit_code, 0) << k.output;
  EXPECT_EQ(k.output.find("placed on the ground"), std::string::npos) << k.output;
  // A stream is placed by a running offset: it ends within 2 cm of the offline one (−0.149 m; the
  // stream's own foot tracks differ).
  const test::CliResult s = run({"--filter", "stream"}, "ground_stream.glb");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const size_t sat = s.output.find("placed on the ground (root ");
  ASSERT_NE(sat, std::string::npos) << s.output;
  const double stream_offset = std::stod(s.output.substr(sat + std::string("placed on the ground (root ").size()));
  EXPECT_NEAR(stream_offset, offset, 0.02) << s.output;
  EXPECT_EQ(run({"--ground", "float"}, "bad.glb").exit_code, 64);
}
