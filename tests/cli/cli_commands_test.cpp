// End-to-end tests of `keyrig explain`, `info`, `map`, `demo` and of the CLI's error handling.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/io/joint_map_io.hpp"
#include "support/data_dir.hpp"
#include "support/gltf_validator.hpp"
#include "support/run_cli.hpp"

using namespace keyrig;

namespace {

// The four matrix rows that `explain` prints after the "rows:" line.
math::Mat4 parse_rows(const std::string& out) {
  std::istringstream in(out.substr(out.find("rows:") + 5));
  math::Mat4 m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) in >> m(r, c);
  return m;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(CliExplain, PrintsRowsAndTheRotationInWords) {
  // SimpleSkin: node_2 (pivot at (0, 1, 0)) turns about +Z. For a rotation by θ about Z through
  // p, the difference matrix is [R | p − R·p]: row 0 = (cos, −sin, 0, sin θ), row 1 = (sin, cos,
  // 0, 1 − cos θ). The off-diagonal signs tell a transposed print at once.
  const std::string path = test::require_data_file("models/gltf/SimpleSkin.gltf");
  auto model = io::load_gltf(path);
  ASSERT_TRUE(model);
  const auto& ch = model->animations.back().channels.at(0);
  const int key = 3;
  const math::Quat q = math::quat_from_xyzw(ch.values[4 * key], ch.values[4 * key + 1], ch.values[4 * key + 2],
                                            ch.values[4 * key + 3]);
  const double theta = 2.0 * std::atan2(q.z(), q.w());
  ASSERT_GT(std::abs(theta), 0.1);
  const test::CliResult r = test::run_cli({"explain", path, "--joint", "node_2", "--frame", std::to_string(key)});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const math::Mat4 m = parse_rows(r.output);
  const double c = std::cos(theta), s = std::sin(theta);
  EXPECT_NEAR(m(0, 0), c, 1e-5);
  EXPECT_NEAR(m(0, 1), -s, 1e-5);
  EXPECT_NEAR(m(1, 0), s, 1e-5);
  EXPECT_NEAR(m(0, 3), s, 1e-5);
  EXPECT_NEAR(m(1, 3), 1.0 - c, 1e-5);
  EXPECT_NEAR(m(3, 3), 1.0, 1e-9);
  EXPECT_NEAR(m(3, 0), 0.0, 1e-9);
  std::ostringstream angle;
  angle.setf(std::ios::fixed);
  angle.precision(3);
  angle << std::abs(theta) * 180.0 / math::kPi << " degrees";
  EXPECT_NE(r.output.find(angle.str()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(theta > 0 ? "(0.0000, 0.0000, 1.0000)" : "(0.0000, 0.0000, -1.0000)"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("(0.0000, 1.0000, 0.0000) m"), std::string::npos) << r.output;  // the pivot
}

TEST(CliExplain, BadJointOrFrameIsOneClearError) {
  const std::string path = test::require_data_file("models/gltf/SimpleSkin.gltf");
  test::CliResult r = test::run_cli({"explain", path, "--joint", "nope", "--frame", "0"});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.output.find("no joint named 'nope'"), std::string::npos) << r.output;
  r = test::run_cli({"explain", path, "--joint", "node_2", "--frame", "999"});
  EXPECT_EQ(r.exit_code, 64);
  EXPECT_NE(r.output.find("out of range"), std::string::npos) << r.output;
}

TEST(CliInfo, ShowsTreeDirectionsAndHumanoidBones) {
  const test::CliResult r = test::run_cli({"info", test::require_data_file("models/gltf/CesiumMan.glb")});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("19 joints"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("leftUpperArm"), std::string::npos);
  EXPECT_NE(r.output.find("recognised as a humanoid"), std::string::npos);
  EXPECT_NE(r.output.find("bone ("), std::string::npos);
}

TEST(CliMap, PrintsAMapThatPoseAcceptsBack) {
  const std::string model = test::require_data_file("models/gltf/robot_quaternius.glb");
  const test::CliResult r = test::run_cli({"map", model});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto m = io::read_joint_map_from_memory(std::as_bytes(std::span(r.output.data(), r.output.size())), "stdout");
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_GT(m->joints.size(), 10u);
  EXPECT_FALSE(m->unmatched.empty());  // the robot has no hand or foot bones: listed
  // Edited map back through --map.
  const std::string dir = test::scratch_dir("cli_map");
  ASSERT_TRUE(io::write_file_atomic(dir + "/robot.map.json", r.output));
  const test::CliResult demo = test::run_cli({"demo", "-o", dir + "/demo"});
  ASSERT_EQ(demo.exit_code, 0) << demo.output;
  const test::CliResult p = test::run_cli(
      {"pose", model, dir + "/demo/demo_landmarks.json", "-o", dir + "/robot.glb", "--map", dir + "/robot.map.json"});
  EXPECT_EQ(p.exit_code, 0) << p.output;
  EXPECT_NE(p.output.find("map file"), std::string::npos) << p.output;
}

TEST(CliMap, Body25LayoutUsesOpenPosePointNames) {
  const std::string model = test::require_data_file("models/gltf/CesiumMan.glb");
  const test::CliResult r = test::run_cli({"map", model, "--layout", "body25"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto m = io::read_joint_map_from_memory(std::as_bytes(std::span(r.output.data(), r.output.size())), "stdout");
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_EQ(m->named_points.at("hip_center").mean_of, std::vector<std::string>{"mid_hip"});
  EXPECT_EQ(m->named_points.at("left_foot_index").mean_of,
            (std::vector<std::string>{"left_big_toe", "left_small_toe"}));
  const test::CliResult bad = test::run_cli({"map", model, "--layout", "body26"});
  EXPECT_EQ(bad.exit_code, 64) << bad.output;
}

// info reads a BVH as the rig it would be (it printed a tinygltf JSON error); explain refuses one
// and an ANIMATED without the joint (it exited 0).
TEST(CliInfo, BvhSkeletonsAndExplainsRefusals) {
  const std::string cxk = test::require_data_file("keypoints/video2bvh_cxk/cxk.bvh");
  const test::CliResult r = test::run_cli({"info", cxk});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("BVH, 22 joints, 900 frames"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("reading as +z up"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("recognised as a humanoid"), std::string::npos) << r.output;
  const std::string bandai = test::require_data_file("bvh/bandai_namco/dataset-1_bow_normal_001.bvh");
  const test::CliResult b = test::run_cli({"info", bandai});
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_NE(b.output.find("the rig's rest pose takes frame"), std::string::npos) << b.output;

  const test::CliResult e = test::run_cli({"explain", cxk, "--joint", "Hips"});
  EXPECT_EQ(e.exit_code, 69) << e.output;
  EXPECT_NE(e.output.find("explain reads glTF files"), std::string::npos) << e.output;
  const std::string fox = test::require_data_file("models/gltf/Fox.glb");
  const std::string cesium = test::require_data_file("models/gltf/CesiumMan.glb");
  const test::CliResult other = test::run_cli({"explain", fox, cesium, "--joint", "b_Hip_01"});
  EXPECT_EQ(other.exit_code, 65) << other.output;
  EXPECT_NE(other.output.find("ANIMATED must be MODEL or a file written from it"), std::string::npos) << other.output;
}

TEST(CliMap, BvhModelInGuessedOrGivenUnits) {
  const std::string bvh = test::require_data_file("bvh/cmu/02_01.bvh");
  const test::CliResult r = test::run_cli({"map", bvh, "--layout", "h36m17"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("assuming CMU units"), std::string::npos) << r.output;
  const std::size_t json = r.output.find('{');
  ASSERT_NE(json, std::string::npos);
  const std::string text = r.output.substr(json);
  auto m = io::read_joint_map_from_memory(std::as_bytes(std::span(text.data(), text.size())), "stdout");
  ASSERT_TRUE(m) << m.error().to_string();
  ASSERT_FALSE(m->scale_chains.empty());
  // The hip height of a CMU subject in metres (it would be ~17 if the units were not converted).
  EXPECT_GT(m->scale_chains[0].rig_length, 0.7);
  EXPECT_LT(m->scale_chains[0].rig_length, 1.2);
  const test::CliResult cm = test::run_cli({"map", bvh, "--units", "cm"});
  ASSERT_EQ(cm.exit_code, 0) << cm.output;
  EXPECT_EQ(cm.output.find("assuming"), std::string::npos) << cm.output;
}

TEST(CliDemo, WritesAValidAnimatedGlbWithNoInputFiles) {
  const std::string dir = test::scratch_dir("cli_demo") + "/out";
  std::filesystem::remove_all(dir);
  const test::CliResult r = test::run_cli({"demo", "-o", dir});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(dir + "/demo_posed.glb"), std::string::npos) << r.output;
  auto posed = io::load_gltf(dir + "/demo_posed.glb");
  ASSERT_TRUE(posed) << posed.error().to_string();
  ASSERT_EQ(posed->animation_names.size(), 1u);
  EXPECT_EQ(posed->animation_names[0], "demo_landmarks");
  EXPECT_GT(posed->animations[0].channels.size(), 10u);
  const auto v = test::run_gltf_validator(dir + "/demo_posed.glb");
  ASSERT_TRUE(v.ran) << v.messages;
  EXPECT_EQ(v.errors, 0) << v.messages;
}

TEST(CliErrors, BadInputsFailWithOneLineAndTheirExitCode) {
  const std::string fox = test::require_data_file("models/gltf/Fox.glb");
  const std::string dir = test::scratch_dir("cli_errors");
  const std::string good_kp = test::fixture("good/keypoints/mediapipe_world.json");
  const std::string cesium = test::require_data_file("models/gltf/CesiumMan.glb");
  struct Case {
    std::vector<std::string> args;
    int exit_code;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"pose", test::fixture("bad/gltf/truncated.glb"), good_kp, "-o", dir + "/o.glb"}, 65, "truncated.glb"},
      {{"pose", test::fixture("bad/gltf/accessor_out_of_range.gltf"), good_kp, "-o", dir + "/o.glb"}, 65, "/accessors/"},
      {{"pose", fox, test::fixture("bad/keypoints/nan_string.json"), "-o", dir + "/o.glb"}, 65, "nan_string.json"},
      {{"pose", fox, test::fixture("bad/keypoints/wrong_point_count.json"), "-o", dir + "/o.glb"}, 65, "wrong_point_count.json"},
      {{"pose", fox, test::fixture("good/keypoints/fox_two_points.json"), "-o", dir + "/o.glb", "--map",
        test::fixture("bad/map/unknown_joint.map.json")}, 65, "b_Tail99"},
      {{"pose", fox, dir + "/missing.json", "-o", dir + "/o.glb"}, 66, "missing.json"},
      {{"pose", cesium, good_kp, "-o", dir + "/o.fbx"}, 64, ".fbx"},
      // Out of range, said in words (CLI11's own check printed a bound of 309 digits; an infinite
      // unit reached BvhReadOptions's field name).
      {{"pose", cesium, good_kp, "--fps", "1e400", "-o", dir + "/o.glb"}, 64, "expected a finite number > 0, got '1e400'"},
      {{"pose", cesium, good_kp, "--units", "1e400", "-o", dir + "/o.glb"}, 64, "--units: expected m, cm, mm"},
      {{"pose", cesium, good_kp, "-o", dir + "/o.glb", "--confidence", "2"}, 64, "confidence"},
      {{"pose", cesium, good_kp, "-o", dir + "/no/such/dir/o.glb"}, 73, "o.glb"},
      // MediaPipe landmarks onto a quadruped: no built-in map applies.
      {{"pose", fox, good_kp, "-o", dir + "/o.glb"}, 65, "not recognised as a humanoid"},
      {{"frobnicate"}, 64, ""},
  };
  for (const auto& c : cases) {
    const test::CliResult r = test::run_cli(c.args);
    EXPECT_EQ(r.exit_code, c.exit_code) << c.args[0] << " " << (c.args.size() > 2 ? c.args[2] : "") << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.says << " not in: " << r.output;
    if (c.exit_code != 64 || c.says != "") {
      // One line, starting with "keyrig: ".
      EXPECT_EQ(r.output.rfind("keyrig: ", 0), 0u) << r.output;
      EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/no/such/dir"));
}

TEST(CliErrors, AFailedRunLeavesAnExistingOutputUntouched) {
  const std::string fox = test::require_data_file("models/gltf/Fox.glb");
  const std::string dir = test::scratch_dir("cli_untouched");
  const std::string out = dir + "/keep.glb";
  ASSERT_TRUE(io::write_file_atomic(out, std::string("previous contents")));
  const test::CliResult r = test::run_cli({"pose", fox, test::fixture("bad/keypoints/truncated.json"), "-o", out});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(read_text(out), "previous contents");
  // And no temporary file is left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1);
}

// An output that names one of the run's inputs (by any spelling) is refused before anything is
// read or written: `pose`, `eval` and `batch` used to replace the model, the clip or the keypoints.
TEST(CliErrors, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
  const std::string dir = test::scratch_dir("cli_output_is_input");
  for (const auto& e : std::filesystem::directory_iterator(dir)) std::filesystem::remove_all(e.path());  // a rerun's
  const std::string model = dir + "/model.glb", clip = dir + "/clip.bvh";
  std::filesystem::copy_file(test::require_data_file("models/gltf/CesiumMan.glb"), model);
  std::filesystem::copy_file(test::require_data_file("bvh/cmu/02_01.bvh"), clip);
  const std::string model_bytes = read_text(model), clip_bytes = read_text(clip);
  auto refused = [&](const std::vector<std::string>& args, const std::string& input) {
    const test::CliResult r = test::run_cli(args);
    EXPECT_EQ(r.exit_code, 64) << r.output;
    EXPECT_NE(r.output.find("names an input of this run (" + input + ")"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;  // one line
  };
  refused({"pose", model, clip, "--units", "0.056444", "-o", model}, model);
  refused({"pose", model, clip, "--units", "0.056444", "-o", dir + "/./../cli_output_is_input/model.glb"}, model);
  const std::string bvh_out = dir + "/clip.bvh";
  refused({"pose", model, clip, "--units", "0.056444", "-o", bvh_out}, clip);
  // batch writes dir/clip.glb: here that is the model.
  const std::string same_stem = dir + "/clip.glb";
  std::filesystem::copy_file(model, same_stem);
  refused({"batch", same_stem, clip, "--units", "0.056444", "-o", dir}, same_stem);
  EXPECT_EQ(read_text(same_stem), model_bytes);
  EXPECT_EQ(read_text(model), model_bytes);
  EXPECT_EQ(read_text(clip), clip_bytes);
  // eval: neither report may replace an input, and a missing folder for the second output fails
  // before the first is written.
  const std::string posed = dir + "/posed.glb", json = dir + "/report.json";
  ASSERT_EQ(test::run_cli({"pose", model, clip, "--units", "0.056444", "-o", posed}).exit_code, 0);
  const test::CliResult e = test::run_cli({"eval", model, posed, clip, "--units", "0.056444", "--json", dir + "/clip.json"});
  EXPECT_EQ(e.exit_code, 0) << e.output;  // another file: fine
  ASSERT_TRUE(io::write_file_atomic(json, std::string("previous report")));
  const test::CliResult missing =
      test::run_cli({"eval", model, posed, clip, "--units", "0.056444", "--json", json, "--plot", dir + "/no/such/p.svg"});
  EXPECT_EQ(missing.exit_code, 73) << missing.output;
  EXPECT_EQ(read_text(json), "previous report");
}

// `map` and `info` print their result: a standard output that cannot take it (a full disk, here
// /dev/full) fails the run with the output exit code instead of 0.
TEST(CliErrors, AStandardOutputThatCannotBeWrittenFailsTheRun) {
  ASSERT_TRUE(std::filesystem::exists("/dev/full"));
  const std::string cesium = test::require_data_file("models/gltf/CesiumMan.glb");
  for (const char* command : {"map", "info"}) {
    const std::string line = std::string("'") + KEYRIG_CLI_PATH + "' " + command + " '" + cesium + "' > /dev/full 2>/dev/null";
    const int status = std::system(line.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << command;
    EXPECT_EQ(WEXITSTATUS(status), 73) << command;
    const std::string ok = std::string("'") + KEYRIG_CLI_PATH + "' " + command + " '" + cesium + "' > /dev/null";
    EXPECT_EQ(std::system(ok.c_str()), 0) << command;
  }
}

TEST(CliProgress, ShownOnATerminalOnly) {
  // `script` gives the command a pseudo-terminal; through a pipe no progress is printed. Its
  // stdin is /dev/null explicitly: CI runs with stdin closed, and `script` then exits early.
  ASSERT_EQ(std::system("command -v script >/dev/null 2>&1"), 0) << "util-linux `script` is needed for this test";
  const std::string dir = test::scratch_dir("cli_progress");
  const std::string cmd = std::string("script -qec \"'") + KEYRIG_CLI_PATH + "' demo -o '" + dir +
                          "/out'\" /dev/null < /dev/null > '" + dir + "/tty.txt' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_NE(read_text(dir + "/tty.txt").find("solving: 100% (121/121 frames)"), std::string::npos)
      << read_text(dir + "/tty.txt");
  const test::CliResult piped = test::run_cli({"demo", "-o", dir + "/out2"});
  ASSERT_EQ(piped.exit_code, 0);
  EXPECT_EQ(piped.output.find("solving:"), std::string::npos) << piped.output;
}

// Help is not an error: `keyrig --help` and each sub-command's `--help` print their usage and exit
// 0; no sub-command is a usage error (64) that points at --help.
TEST(CliCommands, HelpExitsZeroForEverySubcommand) {
  const test::CliResult top = test::run_cli({"--help"});
  EXPECT_EQ(top.exit_code, 0) << top.output;
  EXPECT_NE(top.output.find("Subcommands:"), std::string::npos) << top.output;
  for (const char* sub : {"pose", "bench", "batch", "info", "explain", "demo", "map", "eval", "render"}) {
    const test::CliResult r = test::run_cli({sub, "--help"});
    EXPECT_EQ(r.exit_code, 0) << sub << ": " << r.output;
    EXPECT_NE(r.output.find("Usage:"), std::string::npos) << sub << ": " << r.output;
    EXPECT_NE(top.output.find(sub), std::string::npos) << sub << " is not listed";
  }
  const test::CliResult none = test::run_cli({});
  EXPECT_EQ(none.exit_code, 64) << none.output;
  EXPECT_NE(none.output.find("--help"), std::string::npos) << none.output;
}
