// End-to-end tests of `keyrig bench` (runs, prints its numbers in the documented format, exit
// codes on bad input; never a speed) and `keyrig batch` (outputs equal one-by-one `keyrig pose`).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/keypoints_io.hpp"
#include "support/data_dir.hpp"
#include "support/run_cli.hpp"

using namespace keyrig;

namespace {

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A folder with the demo character and MediaPipe clips of three motions.
struct Files {
  std::string dir, model, demo, left, right;
};

Files make_files(const std::string& name) {
  Files f;
  f.dir = test::scratch_dir(name);
  f.model = f.dir + "/character.glb";
  const std::vector<std::byte> glb = demo::build_humanoid_glb();
  std::ofstream(f.model, std::ios::binary).write(reinterpret_cast<const char*>(glb.data()),
                                                 static_cast<std::streamsize>(glb.size()));
  demo::SyntheticMotion m;
  f.demo = f.dir + "/wave.json";
  write_text(f.demo, demo::to_mediapipe_world_json(demo::synthesize_mediapipe_clip(m)));
  m.kind = demo::SyntheticMotion::Kind::RaiseLeftArm;
  m.duration_s = 1.0;
  f.left = f.dir + "/left.json";
  write_text(f.left, demo::to_mediapipe_world_json(demo::synthesize_mediapipe_clip(m)));
  m.kind = demo::SyntheticMotion::Kind::RaiseRightArm;
  f.right = f.dir + "/right.json";
  write_text(f.right, demo::to_mediapipe_world_json(demo::synthesize_mediapipe_clip(m)));
  return f;
}

const std::regex kTimingLine(R"(keyrig bench: solve ([0-9]+\.[0-9]{3}) µs/frame, ([0-9]+) frames/s)");

}  // namespace

TEST(CliBench, TimesTheDemoHumanoidAndPrintsMicrosecondsAndFramesPerSecond) {
  const Files f = make_files("cli_bench_demo");
  const test::CliResult r = test::run_cli({"bench", f.demo, "--min-time", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, kTimingLine)) << r.output;
  const double us = std::stod(m[1].str());
  const double fps = std::stod(m[2].str());
  EXPECT_GT(us, 0.0);
  // The two numbers are the same measurement (fps = 10^6 / µs), whatever the machine's speed.
  EXPECT_NEAR(fps * us / 1e6, 1.0, 0.02) << r.output;
  EXPECT_NE(r.output.find("the built-in demo humanoid"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("built-in mediapipe33 humanoid map"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("filter none"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("121 frames x 1 passes"), std::string::npos) << r.output;
}

TEST(CliBench, TakesAModelAndAFilterName) {
  const Files f = make_files("cli_bench_model");
  const test::CliResult r = test::run_cli({"bench", f.left, "--model", f.model, "--filter", "none", "--min-time", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, kTimingLine)) << r.output;
  EXPECT_NE(r.output.find("onto " + f.model), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("22 joints"), std::string::npos) << r.output;
}

TEST(CliBench, TimesTheStreamingFiltersWithTheSolve) {
  const Files f = make_files("cli_bench_stream");
  const test::CliResult r = test::run_cli({"bench", f.left, "--filter", "stream", "--min-time", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, kTimingLine)) << r.output;
  EXPECT_NE(r.output.find("filter stream"), std::string::npos) << r.output;
  EXPECT_EQ(test::run_cli({"bench", f.left, "--filter", "offline"}).exit_code, 64);  // not per frame
}

TEST(CliBench, BadInputGivesOneErrorAndTheDocumentedExitCode) {
  const Files f = make_files("cli_bench_bad");
  const test::CliResult missing = test::run_cli({"bench", f.dir + "/nope.json"});
  EXPECT_EQ(missing.exit_code, 66) << missing.output;
  EXPECT_NE(missing.output.find("nope.json"), std::string::npos) << missing.output;

  const std::string bad = f.dir + "/bad.json";
  write_text(bad, "[[{\"x\": 1, \"y\": ");
  const test::CliResult malformed = test::run_cli({"bench", bad});
  EXPECT_EQ(malformed.exit_code, 65) << malformed.output;
  EXPECT_NE(malformed.output.find("bad.json"), std::string::npos) << malformed.output;

  EXPECT_EQ(test::run_cli({"bench", f.demo, "--filter", "kalman9"}).exit_code, 64);
  EXPECT_EQ(test::run_cli({"bench", f.demo, "--min-time", "-1"}).exit_code, 64);
  EXPECT_EQ(test::run_cli({"bench", f.demo, "--confidence", "2"}).exit_code, 64);
  EXPECT_EQ(test::run_cli({"bench", f.demo, "--model", f.dir + "/none.glb"}).exit_code, 66);
  EXPECT_EQ(test::run_cli({"bench"}).exit_code, 64);
}

TEST(CliBatch, OutputsEqualOneByOnePoseOutputs) {
  const Files f = make_files("cli_batch");
  const std::string out = f.dir + "/batch";
  std::filesystem::remove_all(out);
  const test::CliResult r = test::run_cli({"batch", f.model, f.demo, f.left, f.right, "-o", out, "--jobs", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("3 of 3 clips posed"), std::string::npos) << r.output;
  for (const std::string& clip : {f.demo, f.left, f.right}) {
    const std::string stem = io::file_stem(clip);
    const std::string single = f.dir + "/single_" + stem + ".glb";
    // Same animation name as batch gives it: the clip's stem.
    const test::CliResult one = test::run_cli({"pose", f.model, clip, "-o", single});
    ASSERT_EQ(one.exit_code, 0) << one.output;
    const std::string a = read_bytes(out + "/" + stem + ".glb"), b = read_bytes(single);
    EXPECT_GT(a.size(), 1000u) << stem;
    EXPECT_TRUE(a == b) << stem << ": batch output differs from keyrig pose's";
  }
  // The three outputs are different animations (the test would pass on three copies otherwise).
  EXPECT_NE(read_bytes(out + "/left.glb"), read_bytes(out + "/right.glb"));
}

TEST(CliBatch, ReportsEachBadClipAndStillWritesTheGoodOnes) {
  const Files f = make_files("cli_batch_bad");
  const std::string out = f.dir + "/batch";
  std::filesystem::remove_all(out);
  const std::string bad = f.dir + "/broken.json";
  write_text(bad, "{\"fps\": 30, \"frames\": [[1, 2]]}");
  const test::CliResult r = test::run_cli({"batch", f.model, f.left, bad, "-o", out});
  EXPECT_EQ(r.exit_code, 65) << r.output;
  EXPECT_NE(r.output.find("broken.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 of 2 clips posed"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(out + "/left.glb"));
  EXPECT_FALSE(std::filesystem::exists(out + "/broken.glb"));
}

TEST(CliBatch, RefusesClipsThatWouldOverwriteEachOther) {
  const Files f = make_files("cli_batch_dup");
  std::filesystem::create_directories(f.dir + "/other");
  const std::string twin = f.dir + "/other/left.json";
  std::filesystem::copy_file(f.left, twin, std::filesystem::copy_options::overwrite_existing);
  const test::CliResult r = test::run_cli({"batch", f.model, f.left, twin, "-o", f.dir + "/dup"});
  EXPECT_EQ(r.exit_code, 64) << r.output;
  EXPECT_NE(r.output.find("left"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(f.dir + "/dup/left.glb"));
}
