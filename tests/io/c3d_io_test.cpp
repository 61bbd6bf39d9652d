#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "keyrig/io/c3d_io.hpp"
#include "keyrig/io/file.hpp"
#include "support/data_dir.hpp"

namespace keyrig {
namespace {

// Expected values below were read by hand while developing with Python's `struct` module
// (header words, the parameter records and the first float frames), independently of this reader.

TEST(C3d, ViconHeaderLabelsFramesAndRate) {
  auto r = io::read_c3d(test::require_data_file("c3d/Vicon.c3d"));
  ASSERT_TRUE(r) << r.error().to_string();
  const auto& clip = r->clip;
  EXPECT_EQ(clip.point_count(), 51);   // header word 2 and POINT:USED
  EXPECT_EQ(clip.frame_count(), 580);  // header words 4-5 (1..580) and POINT:FRAMES
  EXPECT_EQ(r->frames_declared, 580);
  EXPECT_DOUBLE_EQ(clip.fps, 100.0);   // POINT:RATE
  EXPECT_NEAR(clip.times_s[579], 5.79, 1e-12);
  EXPECT_EQ(r->units, "mm");
  EXPECT_TRUE(r->float_data);          // POINT:SCALE = -0.01
  EXPECT_NEAR(r->scale, -0.01, 1e-8);
  EXPECT_EQ(r->first_frame, 1);
  EXPECT_EQ(r->analog_words_per_frame, 760);  // 38 analog channels × 20 samples per frame
  EXPECT_EQ(clip.names[0], "boite:gauche_ext");
  EXPECT_EQ(clip.names[8], "Daphnee:ASISr");
  EXPECT_EQ(clip.names[11], "Daphnee:PSISl");
  EXPECT_EQ(clip.layout, "custom");
}

TEST(C3d, ViconCoordinatesInMetresYUp) {
  auto r = io::read_c3d(test::require_data_file("c3d/Vicon.c3d"));
  ASSERT_TRUE(r) << r.error().to_string();
  const auto& clip = r->clip;
  // Frame 0, point 0 in the file: (44.16278839111328, -276.8619384765625, 675.6968383789062) mm,
  // Z up → keyrig (x, z, −y) in metres.
  const math::Vec3 p = clip.position(0, 0);
  EXPECT_NEAR(p.x(), 0.04416278839111328, 1e-12);
  EXPECT_NEAR(p.y(), 0.6756968383789062, 1e-12);
  EXPECT_NEAR(p.z(), 0.2768619384765625, 1e-12);
  // Frame 579 (the last; analog blocks skipped correctly or this would be garbage), point 0:
  // (99.25963592529297, -259.1709289550781, 903.9808959960938) mm.
  const math::Vec3 q = clip.position(579, 0);
  EXPECT_NEAR(q.x(), 0.09925963592529297, 1e-12);
  EXPECT_NEAR(q.y(), 0.9039808959960938, 1e-12);
  EXPECT_NEAR(q.z(), 0.2591709289550781, 1e-12);
  // Frame 1, point 8 (ASISr): (667.1264038085938, 305.7669982910156, 175.21788024902344) mm.
  const math::Vec3 a = clip.position(1, 8);
  EXPECT_NEAR(a.x(), 0.6671264038085938, 1e-12);
  EXPECT_NEAR(a.y(), 0.17521788024902344, 1e-12);
  EXPECT_NEAR(a.z(), -0.3057669982910156, 1e-12);
  // 305 of the 580 × 51 point samples have a negative residual (not seen).
  int missing = 0;
  for (size_t i = 0; i < clip.confidence.size(); ++i)
    if (clip.confidence[i] == 0.0f) {
      ++missing;
      EXPECT_EQ(clip.positions[i], math::Vec3::Zero());
    } else {
      EXPECT_EQ(clip.confidence[i], 1.0f);
    }
  EXPECT_EQ(missing, 305);
}

TEST(C3d, OptotrakIsCutShortAndReadOnRequest) {
  // The header and POINT:FRAMES declare 1149 frames but the file holds 29 complete frames
  // ((28640 − 7 × 512) / (54 × 4 × 4) = 29).
  const std::string path = test::require_data_file("c3d/Optotrak.c3d");
  auto strict = io::read_c3d(path);
  ASSERT_FALSE(strict);
  EXPECT_EQ(strict.error().code, ErrorCode::Parse);
  EXPECT_EQ(strict.error().where, path + ": data section");
  EXPECT_NE(strict.error().message.find("1149"), std::string::npos) << strict.error().message;
  EXPECT_NE(strict.error().message.find("29 complete frames"), std::string::npos) << strict.error().message;

  io::C3dReadOptions o;
  o.allow_truncated = true;
  auto r = io::read_c3d(path, o);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->frames_declared, 1149);
  EXPECT_EQ(r->clip.frame_count(), 29);
  EXPECT_EQ(r->clip.point_count(), 54);
  EXPECT_DOUBLE_EQ(r->clip.fps, 30.0);
  EXPECT_EQ(r->clip.names[0], "Marker_1");
  EXPECT_EQ(r->clip.names[53], "Marker_54");
  EXPECT_EQ(r->units, "mm");  // POINT:UNITS is one "mm" per marker here ([4, 54])
  // Frame 0, Marker_1: (326.3137512207031, 328.6311340332031, -366.1706237792969) mm; Marker_54
  // is unseen (residual −1).
  const math::Vec3 p = r->clip.position(0, 0);
  EXPECT_NEAR(p.x(), 0.3263137512207031, 1e-12);
  EXPECT_NEAR(p.y(), -0.3661706237792969, 1e-12);
  EXPECT_NEAR(p.z(), -0.3286311340332031, 1e-12);
  EXPECT_EQ(r->clip.conf(0, 53), 0.0f);
  EXPECT_EQ(r->clip.conf(28, 53), 1.0f);
}

TEST(C3d, IntegerDataWithAnalogSamplesAndSplitLabels) {
  // Written by tests/data/bad/c3d/make_c3d_fixtures.py: scale 0.5, centimetres, 4 analog words
  // per frame, labels "A", "B", "" in LABELS and "A" in LABELS2.
  auto r = io::read_c3d(test::fixture("good/c3d/int_cm_analog.c3d"));
  ASSERT_TRUE(r) << r.error().to_string();
  const auto& c = r->clip;
  EXPECT_FALSE(r->float_data);
  EXPECT_EQ(r->analog_words_per_frame, 4);
  EXPECT_EQ(c.names, (std::vector<std::string>{"A", "B", "point3", "A_2"}));
  EXPECT_EQ(c.frame_count(), 2);
  EXPECT_DOUBLE_EQ(c.fps, 50.0);
  // A, frame 0: (10, 20.5, 30) cm stored as int16 (20, 41, 60) × 0.5 → (0.10, 0.30, −0.205) m.
  EXPECT_NEAR(c.position(0, 0).x(), 0.10, 1e-12);
  EXPECT_NEAR(c.position(0, 0).y(), 0.30, 1e-12);
  EXPECT_NEAR(c.position(0, 0).z(), -0.205, 1e-12);
  // Frame 1 comes after frame 0's analog words: A = (11, 21.5, 31) cm.
  EXPECT_NEAR(c.position(1, 0).x(), 0.11, 1e-12);
  EXPECT_NEAR(c.position(1, 0).y(), 0.31, 1e-12);
  EXPECT_NEAR(c.position(1, 0).z(), -0.215, 1e-12);
  // B is unseen in frame 1 (residual word −1); a residual of 0 (B, frame 0) is seen.
  EXPECT_EQ(c.conf(0, 1), 1.0f);
  EXPECT_EQ(c.conf(1, 1), 0.0f);
  EXPECT_EQ(c.position(1, 1), math::Vec3::Zero());
  EXPECT_NEAR(c.position(1, 3).z(), -0.0, 1e-12);
  EXPECT_NEAR(c.position(1, 3).y(), 0.505, 1e-12);
}

TEST(C3d, UpOptionKeepsYUpLabs) {
  io::C3dReadOptions o;
  o.up = "+y";
  auto r = io::read_c3d(test::fixture("good/c3d/float_m.c3d"), o);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->clip.position(2, 0), math::Vec3(0.25, 1.0, 0.125));
  EXPECT_DOUBLE_EQ(r->clip.fps, 120.0);
  o.up = "-y";
  auto bad = io::read_c3d(test::fixture("good/c3d/float_m.c3d"), o);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::InvalidArgument);
}

struct BadCase {
  const char* file;
  ErrorCode code;
  const char* location;  // after "<path>: "
};

// One defect per file (tests/data/bad/c3d/make_c3d_fixtures.py).
constexpr BadCase kBadCases[] = {
    {"not_c3d.c3d", ErrorCode::Parse, "header byte 2"},
    {"short_header.c3d", ErrorCode::Parse, "header"},
    {"dec_processor.c3d", ErrorCode::Unsupported, "parameter section byte 4"},
    {"mips_processor.c3d", ErrorCode::Unsupported, "parameter section byte 4"},
    {"unknown_processor.c3d", ErrorCode::Format, "parameter section byte 4"},
    {"truncated_data.c3d", ErrorCode::Parse, "data section"},
    {"used_mismatch.c3d", ErrorCode::Format, "parameter POINT:USED"},
    {"zero_rate.c3d", ErrorCode::Format, "parameter POINT:RATE"},
    {"nan_point.c3d", ErrorCode::Format, "frame 1, point 0 (A)"},
    {"bad_units.c3d", ErrorCode::Unsupported, "parameter POINT:UNITS"},
    {"zero_frames.c3d", ErrorCode::Format, "parameter POINT:FRAMES"},
    {"bad_param_type.c3d", ErrorCode::Format, "parameter section byte 617"},
    {"param_cut.c3d", ErrorCode::Parse, "parameter section byte 617"},
    {"too_many_points.c3d", ErrorCode::Limit, "header word 2"},
};

TEST(C3dBadFixtures, EachDefectHasItsCodeAndLocation) {
  std::set<std::string> covered;
  for (const BadCase& c : kBadCases) {
    SCOPED_TRACE(c.file);
    covered.insert(c.file);
    const std::string path = test::fixture(std::string("bad/c3d/") + c.file);
    auto r = io::read_c3d(path);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, c.code) << r.error().to_string();
    EXPECT_EQ(r.error().where, path + ": " + c.location) << r.error().to_string();
    EXPECT_FALSE(r.error().message.empty());
  }
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::fixture("bad/c3d"))) {
    if (entry.path().extension() != ".c3d") continue;
    ++files;
    EXPECT_TRUE(covered.count(entry.path().filename().string())) << "no test case for " << entry.path();
  }
  EXPECT_EQ(files, static_cast<int>(std::size(kBadCases)));
}

TEST(C3dBadFixtures, DecAndMipsMessagesSayWhatIsSupported) {
  auto r = io::read_c3d(test::fixture("bad/c3d/dec_processor.c3d"));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("DEC"), std::string::npos);
  EXPECT_NE(r.error().message.find("Intel"), std::string::npos);
  auto m = io::read_c3d(test::fixture("bad/c3d/mips_processor.c3d"));
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("MIPS"), std::string::npos);
}

TEST(C3dBadFixtures, EveryPrefixOfAGoodFileFailsCleanly) {
  auto bytes = io::read_file(test::fixture("good/c3d/int_cm_analog.c3d"));
  ASSERT_TRUE(bytes);
  for (size_t n = 0; n < bytes->size(); ++n) {
    auto r = io::read_c3d_from_memory(std::span<const std::byte>(bytes->data(), n), "cut.c3d");
    EXPECT_FALSE(r) << n;
  }
  EXPECT_TRUE(io::read_c3d_from_memory(*bytes, "whole.c3d"));
}

}  // namespace
}  // namespace keyrig
