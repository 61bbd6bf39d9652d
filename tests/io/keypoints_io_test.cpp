// Keypoint readers and writer: good fixtures with known values, conversions, limits and one bad
// fixture per defect (tests/data/bad/keypoints/).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "keyrig/io/file.hpp"
#include "keyrig/io/keypoints_io.hpp"
#include "keyrig/keypoints/layouts.hpp"
#include "support/data_dir.hpp"

namespace keyrig {
namespace {

using io::KeypointFormat;
using io::KeypointReadOptions;
using keypoints::KeypointClip;

constexpr double kTol = 1e-12;

KeypointClip read_good(const std::string& relative, const KeypointReadOptions& options = {}) {
  Result<KeypointClip> r = io::read_keypoints(test::fixture("good/keypoints/" + relative), options);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().to_string());
  if (!r.ok()) return {};
  return std::move(r).value();
}

Error read_bad(const std::string& path, const KeypointReadOptions& options = {}) {
  Result<KeypointClip> r = io::read_keypoints(path, options);
  EXPECT_FALSE(r.ok()) << path << " was accepted";
  if (r.ok()) return {};
  return r.error();
}

void expect_point(const KeypointClip& clip, int f, int p, double x, double y, double z, float c) {
  SCOPED_TRACE("frame " + std::to_string(f) + ", point " + std::to_string(p));
  const math::Vec3& v = clip.position(f, p);
  EXPECT_NEAR(v.x(), x, kTol);
  EXPECT_NEAR(v.y(), y, kTol);
  EXPECT_NEAR(v.z(), z, kTol);
  EXPECT_FLOAT_EQ(clip.conf(f, p), c);
}

Result<KeypointClip> read_text(const std::string& text, const std::string& name,
                               const KeypointReadOptions& options = {}) {
  return io::read_keypoints_from_memory(std::as_bytes(std::span(text.data(), text.size())), name,
                                        options);
}

// ---------------------------------------------------------------- keyrig keypoints JSON

TEST(KeypointJson, ConvertsMillimetresAndZUp) {
  const KeypointClip clip = read_good("custom_mm_zup.json");
  ASSERT_EQ(clip.frame_count(), 2);
  EXPECT_EQ(clip.layout, "custom");
  EXPECT_EQ(clip.names, (std::vector<std::string>{"head", "hand", "foot"}));
  EXPECT_DOUBLE_EQ(clip.fps, 10.0);
  EXPECT_EQ(clip.times_s, (std::vector<double>{0.0, 0.25}));
  EXPECT_NE(clip.source.find("custom_mm_zup.json"), std::string::npos);
  // (x, y, z) mm, +Z up → (x, z, −y) m.
  expect_point(clip, 0, 0, 0.001, 0.003, -0.002, 1.0f);
  expect_point(clip, 0, 1, 0.010, 0.030, 0.020, 0.5f);
  expect_point(clip, 0, 2, 0.0, 0.0, 0.0, 0.0f);  // null: missing
  expect_point(clip, 1, 0, 0.004, 0.006, -0.005, 1.0f);
  expect_point(clip, 1, 1, 0.0, 0.0, 0.0, 0.0f);
  // Confidence 0 with a position keeps the position (only null means "missing").
  expect_point(clip, 1, 2, 0.0, -1.0, 0.0, 0.0f);
}

TEST(KeypointJson, NamedLayoutWithoutTimesUsesFpsAndNumericUnits) {
  const KeypointClip clip = read_good("coco17_cm_no_time.json");
  EXPECT_EQ(clip.layout, "coco17");
  EXPECT_EQ(clip.names, keypoints::layout_name_strings(keypoints::Layout::Coco17));
  ASSERT_EQ(clip.frame_count(), 3);
  EXPECT_DOUBLE_EQ(clip.fps, 50.0);
  EXPECT_NEAR(clip.times_s[1], 0.02, kTol);
  EXPECT_NEAR(clip.times_s[2], 0.04, kTol);
  for (int i = 0; i < 17; ++i) {
    expect_point(clip, 0, i, 0.01 * i, 0.01 * (100 + i), -0.01 * i, 1.0f);
    expect_point(clip, 1, i, 0.01 * i, 0.01 * (101 + i), -0.01 * i, 1.0f);
  }
  for (int i = 0; i < 16; ++i) expect_point(clip, 2, i, 0.0, 0.0, 0.0, 0.0f);
  expect_point(clip, 2, 16, 0.005, 0.0025, 0.00125, 0.75f);
}

TEST(KeypointJson, FpsOptionOverridesRateAndTimes) {
  const KeypointClip clip = read_good("custom_mm_zup.json", {.fps = 2.0});
  EXPECT_DOUBLE_EQ(clip.fps, 2.0);
  EXPECT_EQ(clip.times_s, (std::vector<double>{0.0, 0.5}));
}

TEST(KeypointJson, RejectsInvalidFpsOption) {
  for (double fps : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
    const Error e = read_bad(test::fixture("good/keypoints/custom_mm_zup.json"), {.fps = fps});
    EXPECT_EQ(e.code, ErrorCode::InvalidArgument) << fps;
  }
}

TEST(KeypointJson, FormatIsFixedByOption) {
  // A keyrig JSON file read as CSV fails in the CSV reader, not in the JSON one.
  const Error e = read_bad(test::fixture("good/keypoints/custom_mm_zup.json"),
                           {.format = KeypointFormat::Csv});
  EXPECT_EQ(e.code, ErrorCode::Format);
  EXPECT_NE(e.where.find("custom_mm_zup.json:1:1"), std::string::npos) << e.where;
  // A MediaPipe file read as keyrig JSON reports the missing "format".
  const Error m = read_bad(test::fixture("good/keypoints/mediapipe_timestamps.json"),
                           {.format = KeypointFormat::KeyrigJson});
  EXPECT_EQ(m.code, ErrorCode::Format);
  EXPECT_NE(m.where.find(": /format"), std::string::npos) << m.where;
}

// ---------------------------------------------------------------- MediaPipe

// Fixture: a subject facing the camera; MediaPipe y is down, so its head has negative y, and its
// own left side has positive x. The lowest confident foot point (right/left heel of frame 1,
// MediaPipe y = 1.4375) defines the floor; the foot_index points are lower but have visibility
// 0.25.
TEST(KeypointMediaPipe, ConvertsAxesAndStandsOnFloor) {
  const KeypointClip clip = read_good("mediapipe_world.json");
  EXPECT_EQ(clip.layout, "mediapipe33");
  EXPECT_EQ(clip.names, keypoints::layout_name_strings(keypoints::Layout::MediaPipe33));
  ASSERT_EQ(clip.frame_count(), 2);
  EXPECT_DOUBLE_EQ(clip.fps, 30.0);
  EXPECT_NEAR(clip.times_s[1], 1.0 / 30.0, kTol);

  const int ls = clip.find("left_shoulder"), rs = clip.find("right_shoulder");
  const int nose = clip.find("nose"), lh = clip.find("left_hip");
  const int heel = clip.find("left_heel"), toe = clip.find("left_foot_index");
  // Subject's left at +X, head above hips, (x, −y, −z), shifted up by 1.4375.
  EXPECT_GT(clip.position(0, ls).x(), 0.0);
  EXPECT_LT(clip.position(0, rs).x(), 0.0);
  EXPECT_GT(clip.position(0, nose).y(), clip.position(0, lh).y());
  expect_point(clip, 0, ls, 0.25, 0.5 + 1.4375, -0.0625, 0.99f);
  expect_point(clip, 0, nose, 0.0, 0.625 + 1.4375, 0.125, 0.4f);  // visibility 0.8 × presence 0.5
  expect_point(clip, 0, lh, 0.1, 1.4375, 0.0, 0.99f);
  EXPECT_FLOAT_EQ(clip.conf(0, clip.find("left_wrist")), 1.0f);  // visibility 1.25 clamped
  expect_point(clip, 1, heel, 0.1, 0.0, -0.0625, 0.99f);      // the floor
  EXPECT_NEAR(clip.position(1, toe).y(), -0.0625, kTol);       // unconfident, below the floor
}

TEST(KeypointMediaPipe, ReadsJsonLines) {
  const KeypointClip clip = read_good("mediapipe_world.jsonl");
  ASSERT_EQ(clip.frame_count(), 3);  // the blank line is skipped
  EXPECT_EQ(clip.layout, "mediapipe33");
  EXPECT_NEAR(clip.times_s[2], 2.0 / 30.0, kTol);
  const int ls = clip.find("left_shoulder"), heel = clip.find("right_heel");
  expect_point(clip, 1, heel, -0.1, 0.0, -0.0625, 0.99f);
  expect_point(clip, 2, ls, 0.25, 0.5 + 0.25 + 1.4375, -0.0625, 0.99f);
}

TEST(KeypointMediaPipe, ReadsTimestampsFpsAndEmptyFrames) {
  const KeypointClip clip = read_good("mediapipe_timestamps.json");
  ASSERT_EQ(clip.frame_count(), 3);
  EXPECT_DOUBLE_EQ(clip.fps, 25.0);
  EXPECT_NEAR(clip.times_s[0], 1.0, kTol);
  EXPECT_NEAR(clip.times_s[1], 1.04, kTol);
  EXPECT_NEAR(clip.times_s[2], 1.08, kTol);
  for (int i = 0; i < 33; ++i) expect_point(clip, 1, i, 0.0, 0.0, 0.0, 0.0f);  // no detection
  expect_point(clip, 2, clip.find("left_heel"), 0.1, 0.0, -0.0625, 0.99f);
}

TEST(KeypointMediaPipe, NoConfidentFootMeansNoShift) {
  std::string frame = "[";
  for (int i = 0; i < 33; ++i)
    frame += std::string(i ? "," : "") + "{\"x\":0.5,\"y\":0.25,\"z\":0,\"visibility\":0.1}";
  frame += "]";
  const Result<KeypointClip> r =
      read_text(frame, "one.json", {.format = KeypointFormat::MediaPipeJson});
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  ASSERT_EQ(r->frame_count(), 1);  // a single frame given as one landmark array
  expect_point(*r, 0, 0, 0.5, -0.25, 0.0, 0.1f);
}

// ---------------------------------------------------------------- CSV

TEST(KeypointCsv, ReadsMissingCellsAndConfidence) {
  const KeypointClip clip = read_good("custom_missing.csv");
  EXPECT_EQ(clip.layout, "custom");
  EXPECT_EQ(clip.names, (std::vector<std::string>{"head", "hand"}));
  EXPECT_EQ(clip.times_s, (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_DOUBLE_EQ(clip.fps, 2.0);  // estimated from the time column
  expect_point(clip, 0, 0, 1, 2, 3, 0.5f);
  expect_point(clip, 0, 1, 4, 5, 6, 1.0f);  // no _c column: confidence 1
  expect_point(clip, 1, 0, 0, 0, 0, 0.0f);  // blank cells: missing
  expect_point(clip, 1, 1, 7, 8, 9, 1.0f);
  expect_point(clip, 2, 0, -1.5, 2.5, 0.001, 1.0f);
  expect_point(clip, 2, 1, 0, 0, 0, 0.0f);
}

TEST(KeypointCsv, ARateFromTimesIgnoresADroppedFrame) {
  // 30 fps with frame 2 missing: the rate is the frames' own (1 / median step), not the mean over
  // the span (5 steps in 6/30 s would give 25 fps and design a stream's smoothing for it).
  std::string text = "frame,time,a_x,a_y,a_z\n";
  for (int f : {0, 1, 3, 4, 5, 6}) text += std::to_string(f) + "," + std::to_string(f / 30.0) + ",0,0,0\n";
  const Result<KeypointClip> r = read_text(text, "drop.csv");
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  ASSERT_EQ(r->frame_count(), 6);
  EXPECT_NEAR(r->fps, 30.0, 1e-3);
}

TEST(KeypointCsv, DetectsLayoutAndAppliesUnitOptions) {
  const KeypointClip clip =
      read_good("h36m17_mm_zup.csv", {.csv_metres_per_unit = 0.001, .csv_up = "+z"});
  EXPECT_EQ(clip.layout, "h36m17");
  ASSERT_EQ(clip.frame_count(), 3);
  EXPECT_NEAR(clip.fps, 50.0, 1e-9);
  for (int f = 0; f < 3; ++f)
    for (int i = 0; i < 17; ++i)
      expect_point(clip, f, i, 0.001 * i, -0.001 * i, -0.001 * (i + f), 1.0f);
}

TEST(KeypointCsv, RejectsInvalidUnitOptions) {
  const std::string path = test::fixture("good/keypoints/custom_missing.csv");
  EXPECT_EQ(read_bad(path, {.csv_up = "+x"}).code, ErrorCode::InvalidArgument);
  EXPECT_EQ(read_bad(path, {.csv_metres_per_unit = 0.0}).code, ErrorCode::InvalidArgument);
  EXPECT_EQ(read_bad(path, {.csv_metres_per_unit = std::nan("")}).code, ErrorCode::InvalidArgument);
}

TEST(KeypointCsv, RejectsInfinityAndOverflow) {
  for (const char* cell : {"inf", "-Infinity", "1e999"}) {
    const Result<KeypointClip> r =
        read_text(std::string("frame,time,a_x,a_y,a_z\n0,0,1,2,") + cell + "\n", "x.csv");
    ASSERT_FALSE(r.ok()) << cell;
    EXPECT_EQ(r.error().code, ErrorCode::Format) << cell;
    EXPECT_EQ(r.error().where, "x.csv:2:9") << cell;
  }
}

// ---------------------------------------------------------------- writer

KeypointClip awkward_clip(const std::string& layout, std::vector<std::string> names) {
  KeypointClip clip;
  clip.layout = layout;
  clip.names = std::move(names);
  clip.fps = 29.97;
  const std::size_t n = clip.names.size();
  const double values[] = {0.1 + 0.2, 1.0 / 3.0, -1e-300, 12345.678901234567, -0.0, 5e-324};
  for (int f = 0; f < 3; ++f) {
    clip.times_s.push_back(f / 29.97 + 1e-9);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = values[(i + static_cast<std::size_t>(f)) % 6];
      const double b = values[(i + 2) % 6] * (f + 1);
      clip.positions.emplace_back(a, b, -a / 7.0);
      clip.confidence.push_back(static_cast<float>(i % 5) / 4.1f);
    }
  }
  clip.positions[1] = math::Vec3::Zero();  // confidence 0 at the origin: written as null
  clip.confidence[1] = 0.0f;
  clip.confidence[2] = 0.0f;               // confidence 0 away from the origin: kept
  return clip;
}

void expect_same_clip(const KeypointClip& a, const KeypointClip& b) {
  EXPECT_EQ(a.layout, b.layout);
  EXPECT_EQ(a.names, b.names);
  EXPECT_EQ(a.fps, b.fps);
  EXPECT_EQ(a.times_s, b.times_s);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  for (std::size_t k = 0; k < a.positions.size(); ++k) {
    EXPECT_EQ(a.positions[k], b.positions[k]) << k;  // exact, not near
    EXPECT_EQ(a.confidence[k], b.confidence[k]) << k;
  }
}

TEST(KeypointWriter, RoundTripIsExact) {
  const std::string dir = test::scratch_dir("keypoints_io");
  for (const KeypointClip& clip :
       {awkward_clip("custom", {"a", "b/c", "d~e", "f\"g"}),
        awkward_clip("h36m17", keypoints::layout_name_strings(keypoints::Layout::H36M17))}) {
    const std::string path = dir + "/round_trip_" + clip.layout + ".json";
    ASSERT_TRUE(io::write_keypoints_json(clip, path).ok());
    const Result<KeypointClip> back = io::read_keypoints(path);
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    expect_same_clip(clip, *back);
    EXPECT_EQ(back->conf(0, 2), 0.0f);
    EXPECT_FALSE(back->position(0, 2).isZero(0.0));
  }
}

TEST(KeypointWriter, WritesNullForMissingPointsAndCustomForMismatchedLayout) {
  KeypointClip clip = awkward_clip("coco17", {"x", "y"});  // names are not coco17's
  const std::string text = io::keypoints_to_json(clip);
  EXPECT_NE(text.find("\"layout\":\"custom\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"points\":[[0.30000000000000004,"), std::string::npos) << text;
  EXPECT_NE(text.find(",null]"), std::string::npos) << text;
  EXPECT_NE(text.find("\"units\":\"m\",\"up\":\"+y\""), std::string::npos) << text;
}

TEST(KeypointWriter, RejectsInconsistentClipAndUnwritablePath) {
  KeypointClip clip = awkward_clip("custom", {"a", "b"});
  const std::string dir = test::scratch_dir("keypoints_io");
  EXPECT_EQ(io::write_keypoints_json(clip, dir + "/no/such/dir/x.json").error().code, ErrorCode::Io);
  clip.positions[3].y() = std::nan("");
  EXPECT_EQ(io::write_keypoints_json(clip, dir + "/nan.json").error().code,
            ErrorCode::InvalidArgument);
  clip.positions.pop_back();
  EXPECT_EQ(io::write_keypoints_json(clip, dir + "/short.json").error().code,
            ErrorCode::InvalidArgument);
}

// ---------------------------------------------------------------- limits and detection

TEST(KeypointLimits, EachLimitReturnsLimit) {
  const std::string json = test::fixture("good/keypoints/coco17_cm_no_time.json");
  const std::string csv = test::fixture("good/keypoints/custom_missing.csv");
  const std::string mp = test::fixture("good/keypoints/mediapipe_world.json");
  const std::string jsonl = test::fixture("good/keypoints/mediapipe_world.jsonl");
  struct Case {
    std::string path;
    io::Limits limits;
  };
  const Case cases[] = {
      {json, {.max_file_bytes = 100}},  {json, {.max_frames = 2}},
      {json, {.max_points = 16}},       {json, {.max_json_depth = 4}},
      {csv, {.max_frames = 2}},         {csv, {.max_points = 1}},
      {mp, {.max_frames = 1}},          {jsonl, {.max_frames = 2}},
      {mp, {.max_json_depth = 2}},      {jsonl, {.max_json_depth = 1}},
      {mp, {.max_points = 32}},         {jsonl, {.max_points = 32}},
  };
  for (const Case& c : cases) {
    const Error e = read_bad(c.path, {.limits = c.limits});
    EXPECT_EQ(e.code, ErrorCode::Limit) << c.path << ": " << e.to_string();
    EXPECT_NE(e.where.find(std::filesystem::path(c.path).filename().string()), std::string::npos);
  }
  // The defaults accept the same files.
  for (const Case& c : cases) EXPECT_TRUE(io::read_keypoints(c.path).ok()) << c.path;
}

TEST(KeypointDetect, UnknownContentAndMissingFile) {
  const Result<KeypointClip> r = read_text("hello", "notes.txt");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::Unsupported);
  EXPECT_EQ(r.error().where, "notes.txt");
  const Result<KeypointClip> empty = read_text("", "");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().where, "<memory>");
  EXPECT_EQ(read_bad(test::fixture("good/keypoints/no_such_file.json")).code, ErrorCode::Io);
  // The extension is a hint when the content does not decide.
  const Result<KeypointClip> csv = read_text("time,a_x,a_y,a_z\n", "x.csv");
  ASSERT_FALSE(csv.ok());
  EXPECT_EQ(csv.error().where, "x.csv:1:1");
}

TEST(KeypointDetect, ByteOrderMarkIsSkipped) {
  const Result<KeypointClip> r = read_text("\xEF\xBB\xBF" "frame,time,a_x,a_y,a_z\n0,0,1,2,3\n", "bom");
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  expect_point(*r, 0, 0, 1, 2, 3, 1.0f);
}

// ---------------------------------------------------------------- bad fixtures

struct BadCase {
  const char* file;
  ErrorCode code;
  const char* location;  // what must follow the file name in Error::where
};

const BadCase kBadCases[] = {
    {"truncated.json", ErrorCode::Parse, ":1:"},
    {"nan_string.json", ErrorCode::Format, ": /frames/0/points/1/2"},
    {"overflow_inf.json", ErrorCode::Format, ": /frames/1/points/0/1"},
    {"wrong_point_count.json", ErrorCode::Format, ": /frames/1/points"},
    {"unknown_layout.json", ErrorCode::Format, ": /layout"},
    {"custom_without_names.json", ErrorCode::Format, ": /names"},
    {"layout_names_count.json", ErrorCode::Format, ": /names"},
    {"non_increasing_time.json", ErrorCode::Format, ": /frames/2/t"},
    {"bad_units.json", ErrorCode::Format, ": /units"},
    {"bad_up.json", ErrorCode::Format, ": /up"},
    {"zero_frames.json", ErrorCode::Format, ": /frames"},
    {"wrong_format.json", ErrorCode::Format, ": /format"},
    {"unsupported_version.json", ErrorCode::Unsupported, ": /version"},
    {"confidence_out_of_range.json", ErrorCode::Format, ": /frames/0/points/0/3"},
    {"too_deep.json", ErrorCode::Limit, ": /frames/0/0/0"},
    {"csv_non_number.csv", ErrorCode::Parse, ":3:9"},
    {"csv_nan.csv", ErrorCode::Format, ":3:7"},
    {"csv_wrong_column_count.csv", ErrorCode::Format, ":3"},
    {"csv_bad_header.csv", ErrorCode::Format, ":1:16"},
    {"csv_partial_point.csv", ErrorCode::Format, ":2:9"},
    {"csv_non_increasing_time.csv", ErrorCode::Format, ":3:3"},
    {"csv_confidence_out_of_range.csv", ErrorCode::Format, ":2:13"},
    {"mediapipe_32_landmarks.json", ErrorCode::Format, ": /1"},
    {"mediapipe_string_coordinate.json", ErrorCode::Format, ": /frames/0/5/x"},
    {"mediapipe_jsonl_truncated.jsonl", ErrorCode::Parse, ":3:"},
    {"mediapipe_jsonl_32_landmarks.jsonl", ErrorCode::Format, ":2"},
    {"mediapipe_timestamps_decreasing.json", ErrorCode::Format, ": /1"},
};

TEST(KeypointBadFixtures, EachDefectHasItsCodeAndLocation) {
  std::set<std::string> covered;
  for (const BadCase& c : kBadCases) {
    SCOPED_TRACE(c.file);
    covered.insert(c.file);
    const std::string path = test::fixture(std::string("bad/keypoints/") + c.file);
    const Error e = read_bad(path);
    EXPECT_EQ(e.code, c.code) << to_string(e.code) << ": " << e.to_string();
    EXPECT_FALSE(e.message.empty());
    // `where` is the path as given, then the location.
    const std::string expected = path + c.location;
    EXPECT_EQ(e.where.substr(0, expected.size()), expected) << e.to_string();
    if (std::string(c.location).back() != ':' && std::string(c.file) != "too_deep.json") {
      EXPECT_EQ(e.where, expected) << e.to_string();
    }
  }
  // Guard: every file in the folder has a case, and the folder is not empty.
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(test::fixture("bad/keypoints"))) {
    ++files;
    EXPECT_TRUE(covered.count(entry.path().filename().string()))
        << "no test case for " << entry.path();
  }
  EXPECT_EQ(files, static_cast<int>(std::size(kBadCases)));
}

TEST(KeypointBadFixtures, ParseErrorsGiveBytePosition) {
  const Error e = read_bad(test::fixture("bad/keypoints/truncated.json"));
  EXPECT_NE(e.message.find("at byte "), std::string::npos) << e.message;
  const Error n = read_bad(test::fixture("bad/keypoints/nan_string.json"));
  EXPECT_NE(n.message.find("\"NaN\""), std::string::npos) << n.message;
  const Error w = read_bad(test::fixture("bad/keypoints/mediapipe_32_landmarks.json"));
  EXPECT_NE(w.message.find("expected 33 landmarks"), std::string::npos) << w.message;
  EXPECT_NE(w.message.find("found 32"), std::string::npos) << w.message;
}

}  // namespace
}  // namespace keyrig
