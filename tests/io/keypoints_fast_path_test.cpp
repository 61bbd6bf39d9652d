// The simdjson fast paths (MediaPipe landmark documents, keyrig keypoints JSON) give bit-identical clips to the
// general (nlohmann) reader. The general reader is forced by a JSON depth limit of 3, which the
// fast path declines (it wants room for the {"frames": [[{...}]]} form) and a bare array of
// frames (depth 3) still satisfies.
#include <gtest/gtest.h>

#include <string>

#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/io/keypoints_io.hpp"

using namespace keyrig;

namespace {

Result<keypoints::KeypointClip> read(const std::string& text, int max_depth = 64) {
  io::KeypointReadOptions o;
  o.limits.max_json_depth = max_depth;
  return io::read_keypoints_from_memory(std::as_bytes(std::span(text.data(), text.size())), "clip.json", o);
}

void expect_identical(const keypoints::KeypointClip& a, const keypoints::KeypointClip& b) {
  EXPECT_EQ(a.layout, b.layout);
  EXPECT_EQ(a.names, b.names);
  EXPECT_EQ(a.fps, b.fps);
  EXPECT_EQ(a.times_s, b.times_s);
  EXPECT_EQ(a.confidence, b.confidence);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  for (size_t i = 0; i < a.positions.size(); ++i) ASSERT_EQ(a.positions[i], b.positions[i]) << i;
  EXPECT_EQ(a.source, b.source);
}

}  // namespace

TEST(MediaPipeFastPath, GivesTheGeneralReadersClipBitForBit) {
  demo::SyntheticMotion m;
  m.duration_s = 2.0;
  const std::string doc = demo::to_mediapipe_world_json(demo::synthesize_mediapipe_clip(m));
  // The bare-array form of the same frames, plus what the fast path must get right: integers,
  // exponents, -0, presence, visibility above 1 (clamped), unknown and duplicate keys (the last
  // wins), an empty and a null frame.
  std::string frames = doc.substr(doc.find("\"frames\":") + 9);
  frames.pop_back();  // the object's closing brace
  std::string extra = "[";
  for (int i = 0; i < 33; ++i)
    extra += std::string(i ? "," : "") + "{\"x\": " + std::to_string(i) + ", \"y\": -0, \"z\": 1.5e-1, \"visibility\": " +
             (i % 2 ? "2" : "0.25") + ", \"presence\": 0.5, \"note\": \"k\", \"x\": " + std::to_string(i) + ".5}";
  extra += "]";
  const std::string bare = frames.substr(0, frames.size() - 1) + ", [], null, " + extra + "]";

  auto fast = read(bare);
  auto general = read(bare, 3);
  ASSERT_TRUE(fast) << fast.error().to_string();
  ASSERT_TRUE(general) << general.error().to_string();
  expect_identical(*fast, *general);
  const int last = fast->frame_count() - 1;
  EXPECT_EQ(fast->position(last, 3).x(), 3.5);  // the duplicate "x" won
  EXPECT_FLOAT_EQ(fast->conf(last, 0), 0.125f);
  EXPECT_FLOAT_EQ(fast->conf(last, 1), 1.0f);
  EXPECT_FLOAT_EQ(fast->conf(last - 1, 0), 0.0f);  // null frame: missing points

  // The object form goes through the fast path too and gives the same frames.
  auto object = read(doc);
  ASSERT_TRUE(object) << object.error().to_string();
  auto general_object = read("{\"fps\": 30, \"frames\": " + frames + "}");
  ASSERT_TRUE(general_object);
  expect_identical(*object, *general_object);
}

TEST(MediaPipeFastPath, LeavesErrorsToTheGeneralReader) {
  // Each defect is reported with the general reader's message and location.
  const std::string lm = "{\"x\": 1, \"y\": 2, \"z\": 3}";
  std::string frame = "[";
  for (int i = 0; i < 33; ++i) frame += std::string(i ? "," : "") + lm;
  frame += "]";
  std::string bad_number = frame;
  bad_number.replace(bad_number.find("\"y\": 2"), 6, "\"y\": \"2\"");
  auto e1 = read("{\"frames\": [" + frame + "," + bad_number + "]}");
  ASSERT_FALSE(e1);
  EXPECT_EQ(e1.error().where, "clip.json: /frames/1/0/y");
  auto e2 = read("{\"frames\": [" + frame + ", [" + lm + "]]}");
  ASSERT_FALSE(e2);
  EXPECT_EQ(e2.error().where, "clip.json: /frames/1");
  EXPECT_NE(e2.error().message.find("found 1"), std::string::npos) << e2.error().message;
  auto e3 = read("{\"fps\": -1, \"frames\": [" + frame + "]}");
  ASSERT_FALSE(e3);
  EXPECT_EQ(e3.error().where, "clip.json: /fps");
  auto e4 = read("{\"frames\": [" + frame + "]} trailing");
  ASSERT_FALSE(e4);
  EXPECT_EQ(e4.error().code, ErrorCode::Parse);
}

// keyrig keypoints JSON: the fast path (default limits) against the general reader (forced by a
// depth limit of 5, which the fast path declines and the format needs exactly).
TEST(KeyrigJsonFastPath, GivesTheGeneralReadersClipBitForBit) {
  demo::SyntheticMotion m;
  m.duration_s = 1.0;
  keypoints::KeypointClip clip = demo::synthesize_mediapipe_clip(m);
  clip.confidence[5] = 0.0f;  // a missing point: written null
  clip.positions[5] = math::Vec3::Zero();
  const std::string written = io::keypoints_to_json(clip);
  auto fast = read(written);
  auto general = read(written, 5);
  ASSERT_TRUE(fast) << fast.error().to_string();
  ASSERT_TRUE(general) << general.error().to_string();
  expect_identical(*fast, *general);

  // Custom layout, units, +z up, no times, duplicate header keys (the last wins), integers.
  const std::string custom = R"({"format": "keyrig.keypoints", "version": 1, "layout": "custom",
    "names": ["a", "b"], "fps": 10, "fps": 25, "units": "cm", "up": "+z", "extra": {"k": [1, 2]},
    "frames": [{"points": [[1, 2, 3], [4, 5, 6, 0.5]]}, {"points": [null, [7e1, -8, 9.25, 1]], "note": 1}]})";
  auto f2 = read(custom);
  auto g2 = read(custom, 5);
  ASSERT_TRUE(f2) << f2.error().to_string();
  ASSERT_TRUE(g2) << g2.error().to_string();
  expect_identical(*f2, *g2);
  EXPECT_EQ(f2->fps, 25.0);
  EXPECT_NEAR(f2->position(1, 1).y(), 0.0925, 1e-15);  // +z up: y = z · 0.01

  // Errors come from the general reader.
  std::string bad = custom;
  bad.replace(bad.find("[4, 5, 6, 0.5]"), 14, "[4, 5, 6, 1.5]");
  auto e = read(bad);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().where, "clip.json: /frames/0/points/1/3");
}
