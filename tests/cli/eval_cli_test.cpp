// End-to-end: `keyrig eval` on a self-retarget (known answer ≈ 0) and on a wrong animation, its
// JSON checked against the library's computation, its SVG, and its errors on bad input.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/io/file.hpp"
#include "keyrig/io/gltf.hpp"
#include "keyrig/io/keypoints_io.hpp"
#include "keyrig/pipeline/evaluate.hpp"
#include "keyrig/pipeline/rig_file.hpp"
#include "keyrig/skeleton/fk.hpp"
#include "support/data_dir.hpp"
#include "support/run_cli.hpp"

using namespace keyrig;
using math::Vec3;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The Fox's Walk as keypoints named after its joints (our own FK), written once per test run.
struct FoxWalk {
  std::string fox, keypoints, posed;
  int frames = 0;
};

const FoxWalk& fox_walk() {
  static FoxWalk w = [] {
    FoxWalk out;
    out.fox = test::require_data_file("models/gltf/Fox.glb");
    auto fox = io::load_gltf(out.fox);
    if (!fox) {
      ADD_FAILURE() << "cannot load " << out.fox;
      return out;
    }
    int walk = -1;
    for (size_t i = 0; i < fox->animation_names.size(); ++i)
      if (fox->animation_names[i] == "Walk") walk = static_cast<int>(i);
    if (walk < 0) {
      ADD_FAILURE() << "no Walk animation in " << out.fox;
      return out;
    }
    const skeleton::Animation& anim = fox->animations[static_cast<size_t>(walk)];
    keypoints::KeypointClip clip;
    clip.names = fox->skeleton.names();
    clip.fps = 24.0;
    skeleton::Pose pose;
    for (double t : anim.key_times()) {
      skeleton::sample_animation(fox->skeleton, anim, t, skeleton::rest_pose(fox->skeleton), pose);
      clip.times_s.push_back(t);
      for (const Vec3& p : skeleton::joint_positions(fox->skeleton, pose)) {
        clip.positions.push_back(p);
        clip.confidence.push_back(1.0f);
      }
    }
    out.frames = clip.frame_count();
    const std::string dir = test::scratch_dir("eval_fox");
    out.keypoints = dir + "/fox_walk.json";
    out.posed = dir + "/fox_walk_posed.glb";
    EXPECT_TRUE(io::write_keypoints_json(clip, out.keypoints));
    const test::CliResult r = test::run_cli({"pose", out.fox, out.keypoints, "--filter", "none", "-o", out.posed});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }();
  return w;
}

}  // namespace

TEST(CliEval, SelfRetargetHasNearZeroErrorAndTheJsonMatchesTheLibrary) {
  const FoxWalk& w = fox_walk();
  const std::string dir = test::scratch_dir("eval_fox");
  const std::string json_path = dir + "/eval.json", svg_path = dir + "/eval.svg";
  std::filesystem::remove(json_path);
  std::filesystem::remove(svg_path);
  const test::CliResult r =
      test::run_cli({"eval", w.fox, w.posed, w.keypoints, "--json", json_path, "--plot", svg_path});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Direction error per map reference"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("all references, all frames"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("MPJPE"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;

  const nlohmann::json j = nlohmann::json::parse(slurp(json_path));
  EXPECT_EQ(j["format"], "keyrig.eval");
  EXPECT_EQ(j["inputs"]["frames"], w.frames);
  EXPECT_EQ(j["inputs"]["animation"], "fox_walk");
  const double median = j["summary"]["direction_error_deg"]["median"];
  const double worst = j["summary"]["direction_error_deg"]["max"];
  EXPECT_LT(median, 0.05);
  EXPECT_LT(worst, 1.0);
  EXPECT_LT(j["summary"]["mpjpe_m"].get<double>(), 1e-3);
  EXPECT_TRUE(j["summary"]["positions_comparable"].get<bool>());
  EXPECT_EQ(j["frames"]["direction_mean_deg"].size(), static_cast<size_t>(w.frames));
  EXPECT_EQ(j["frames"]["time_s"].size(), static_cast<size_t>(w.frames));
  EXPECT_GT(j["references"].size(), 10u);
  EXPECT_EQ(j["held"]["frames_with_held_joints"], 0);

  // The same numbers from the library.
  auto model = pipeline::read_rig_file(w.fox);
  auto posed = pipeline::read_rig_file(w.posed);
  auto clip = io::read_keypoints(w.keypoints);
  ASSERT_TRUE(model && posed && clip);
  auto poses = pipeline::sample_last_animation(model->skeleton, *posed, clip->times_s,
                                               clip->times_s.front());
  ASSERT_TRUE(poses) << poses.error().to_string();
  auto rep = pipeline::evaluate(model->skeleton, *poses, *clip, {});
  ASSERT_TRUE(rep) << rep.error().to_string();
  EXPECT_NEAR(j["summary"]["direction_error_deg"]["mean"].get<double>(), rep->direction_deg.mean,
              1e-9);
  EXPECT_NEAR(j["summary"]["pa_mpjpe_m"].get<double>(), rep->pa_mpjpe_m.value, 1e-12);
  EXPECT_EQ(j["summary"]["direction_error_deg"]["count"].get<long>(), rep->direction_deg.count);

  const std::string svg = slurp(svg_path);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<polyline"), std::string::npos);
  EXPECT_NE(svg.find("Direction error per frame"), std::string::npos);
  EXPECT_NE(svg.find("Jitter"), std::string::npos);

  // The same chart as a PNG, through the renderer: 960 × 540, not blank.
  const std::string png_path = dir + "/eval.png";
  std::filesystem::remove(png_path);
  const test::CliResult p =
      test::run_cli({"eval", w.fox, w.posed, w.keypoints, "--plot", png_path});
  ASSERT_EQ(p.exit_code, 0) << p.output;
  const std::string png = slurp(png_path);
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  auto be = [&](size_t o) {
    return (std::uint32_t(std::uint8_t(png[o])) << 24) |
           (std::uint32_t(std::uint8_t(png[o + 1])) << 16) |
           (std::uint32_t(std::uint8_t(png[o + 2])) << 8) | std::uint32_t(std::uint8_t(png[o + 3]));
  };
  EXPECT_EQ(be(16), 960u);
  EXPECT_EQ(be(20), 540u);
  EXPECT_GT(png.size(), 5000u) << "a blank picture compresses to almost nothing";
}

// The Fox's own last animation (Run) against the Walk keypoints: clearly wrong, and the
// numbers must say so.
TEST(CliEval, AWrongAnimationHasLargeErrors) {
  const FoxWalk& w = fox_walk();
  const std::string json_path = test::scratch_dir("eval_fox") + "/wrong.json";
  const test::CliResult r = test::run_cli({"eval", w.fox, w.fox, w.keypoints, "--json", json_path});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(slurp(json_path));
  EXPECT_EQ(j["inputs"]["animation"], "Run");
  // The Fox's Run is shorter than its Walk: said, not silently measured past its end.
  EXPECT_NE(r.output.find("was it posed from this clip?"), std::string::npos) << r.output;
  EXPECT_GT(j["summary"]["direction_error_deg"]["mean"].get<double>(), 5.0);
  EXPECT_GT(j["summary"]["mpjpe_m"].get<double>(), 0.01);
}

TEST(CliEval, BadInputsFailWithClearErrors) {
  const FoxWalk& w = fox_walk();
  const std::string dir = test::scratch_dir("eval_bad");
  {
    const test::CliResult r = test::run_cli({"eval", w.fox, w.posed, dir + "/missing.json"});
    EXPECT_EQ(r.exit_code, 66) << r.output;
    EXPECT_NE(r.output.find("missing.json"), std::string::npos) << r.output;
  }
  {
    const test::CliResult r =
        test::run_cli({"eval", w.fox, w.posed, w.keypoints, "--plot", dir + "/plot.pdf"});
    EXPECT_EQ(r.exit_code, 69) << r.output;
    EXPECT_NE(r.output.find(".svg"), std::string::npos) << r.output;
  }
  {
    // A model without animations as ANIMATED.
    const std::string demo = dir + "/demo.glb";
    ASSERT_TRUE(io::write_file_atomic(demo, demo::build_humanoid_glb()));
    const test::CliResult r = test::run_cli({"eval", demo, demo, w.keypoints});
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("demo.glb"), std::string::npos) << r.output;
  }
  {
    // ANIMATED from another rig: joints missing.
    const std::string cesium = test::require_data_file("models/gltf/CesiumMan.glb");
    const test::CliResult r = test::run_cli({"eval", w.fox, cesium, w.keypoints});
    EXPECT_EQ(r.exit_code, 65) << r.output;
    EXPECT_NE(r.output.find("has no joint"), std::string::npos) << r.output;
  }
  {
    const test::CliResult r =
        test::run_cli({"eval", w.fox, w.posed, w.keypoints, "--confidence", "2"});
    EXPECT_EQ(r.exit_code, 64) << r.output;
  }
}

// video2bvh's dance: its own BVH solve against keyrig's solve onto the same skeleton (the numbers
// of docs/eval.md), and ANIMATED with another rest pose than MODEL is refused.
TEST(CliEval, Video2bvhDanceKeyrigAgainstVideo2bvhsOwnSolve) {
  const std::string bvh = test::require_data_file("keypoints/video2bvh_cxk/cxk.bvh");
  const std::string npy = test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy");
  const std::string dir = test::scratch_dir("eval_cxk");
  const std::string ours = dir + "/keyrig_cxk.bvh", ours_json = dir + "/keyrig.json",
                    theirs_json = dir + "/v2b.json";
  const test::CliResult p = test::run_cli(
      {"pose", bvh, npy, "--units", "mm", "--up", "+z", "--model-up", "+z", "--filter", "none", "--depth", "none",
       "--feet", "free", "--ground", "keep", "-o", ours});
  ASSERT_EQ(p.exit_code, 0) << p.output;
  const test::CliResult a =
      test::run_cli({"eval", bvh, bvh, npy, "--units", "mm", "--up", "+z", "--model-units", "mm",
                     "--model-up", "+z", "--json", theirs_json});
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const test::CliResult b =
      test::run_cli({"eval", ours, ours, npy, "--units", "mm", "--up", "+z", "--depth", "none", "--json", ours_json});
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const nlohmann::json theirs = nlohmann::json::parse(slurp(theirs_json)),
                       mine = nlohmann::json::parse(slurp(ours_json));
  EXPECT_EQ(theirs["inputs"]["frames"], 900);
  EXPECT_EQ(mine["inputs"]["frames"], 900);
  // Both follow the limbs exactly; keyrig fits the multi-reference bones better on its own map.
  for (const auto* j : {&theirs, &mine})
    for (const auto& r : (*j)["references"])
      if (r["label"] == "LeftUpLeg -> LeftLeg" || r["label"] == "RightArm -> RightForeArm") {
        EXPECT_LT(r["error_deg"]["max"].get<double>(), 0.01) << r.dump();
      }
  EXPECT_LT(mine["summary"]["direction_error_deg"]["p95"].get<double>(), 10.0);
  EXPECT_GT(theirs["summary"]["direction_error_deg"]["p95"].get<double>(), 20.0);
  // Same skeleton, same proportions: positions are comparable, within 10 cm on average.
  EXPECT_TRUE(theirs["positions"]["comparable"].get<bool>());
  EXPECT_LT(theirs["summary"]["mpjpe_m"].get<double>(), 0.1);
  EXPECT_LT(mine["summary"]["mpjpe_m"].get<double>(), 0.1);
  // keyrig's BVH is Y-up with its own rest pose: measuring it on cxk.bvh's rest pose is refused.
  const test::CliResult c = test::run_cli({"eval", bvh, ours, npy, "--units", "mm", "--up", "+z",
                                           "--model-units", "mm", "--model-up", "+z"});
  EXPECT_EQ(c.exit_code, 65) << c.output;
  EXPECT_NE(c.output.find("another rest pose"), std::string::npos) << c.output;
}
