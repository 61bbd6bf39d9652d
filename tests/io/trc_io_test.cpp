#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "keyrig/io/file.hpp"
#include "keyrig/io/keypoints_io.hpp"
#include "support/data_dir.hpp"

namespace keyrig {
namespace {

// tests/data/good/trc/walk_opensim.trc (made by tests/data/bad/trc/make_trc_fixtures.py):
// 6 markers, 5 frames at 60 Hz, millimetres, OpenSim axes (X forward, Y up, Z right).
TEST(Trc, ReadsOpenSimMarkersInMetresYUp) {
  auto clip = io::read_keypoints(test::fixture("good/trc/walk_opensim.trc"));
  ASSERT_TRUE(clip) << clip.error().to_string();
  EXPECT_EQ(clip->layout, "custom");
  EXPECT_EQ(clip->names, (std::vector<std::string>{"RASI", "LASI", "RPSI", "LPSI", "RHEE", "LHEE"}));
  EXPECT_EQ(clip->frame_count(), 5);
  EXPECT_DOUBLE_EQ(clip->fps, 60.0);
  EXPECT_DOUBLE_EQ(clip->times_s[4], 0.066667);  // the Time column as written
  // RASI, frame 2 (index 1): (132.5, 942, 125) mm, Y up: no axis change.
  EXPECT_LT((clip->position(1, 0) - math::Vec3(0.1325, 0.942, 0.125)).norm(), 1e-12);
  // LHEE is empty in frame 4 (index 3): missing.
  EXPECT_EQ(clip->conf(3, 5), 0.0f);
  EXPECT_EQ(clip->position(3, 5), math::Vec3::Zero());
  EXPECT_EQ(clip->conf(3, 4), 1.0f);
  EXPECT_LT((clip->position(3, 4) - math::Vec3(0.0075, 0.0645, 0.1)).norm(), 1e-12);
}

TEST(Trc, ZUpOptionRotatesToYUp) {
  io::KeypointReadOptions o;
  o.marker_up = "+z";
  auto clip = io::read_keypoints(test::fixture("good/trc/walk_opensim.trc"), o);
  ASSERT_TRUE(clip) << clip.error().to_string();
  // (x, y, z) → (x, z, −y).
  EXPECT_LT((clip->position(1, 0) - math::Vec3(0.1325, 0.125, -0.942)).norm(), 1e-12);
  o.marker_up = "up";
  auto bad = io::read_keypoints(test::fixture("good/trc/walk_opensim.trc"), o);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::InvalidArgument);
}

TEST(Trc, DetectedByContentWhateverTheExtension) {
  auto bytes = io::read_file(test::fixture("good/trc/walk_opensim.trc"));
  ASSERT_TRUE(bytes);
  auto clip = io::read_keypoints_from_memory(*bytes, "markers.txt");
  ASSERT_TRUE(clip) << clip.error().to_string();
  EXPECT_EQ(clip->point_count(), 6);
}

TEST(Trc, C3dThroughReadKeypoints) {
  // The generic entry point dispatches .c3d files to the C3D reader (marker_up default: +z).
  auto clip = io::read_keypoints(test::fixture("good/c3d/int_cm_analog.c3d"));
  ASSERT_TRUE(clip) << clip.error().to_string();
  EXPECT_EQ(clip->point_count(), 4);
  EXPECT_NEAR(clip->position(0, 0).y(), 0.30, 1e-12);
  io::KeypointReadOptions o;
  o.marker_up = "+y";
  o.fps = 10.0;
  auto y = io::read_keypoints(test::fixture("good/c3d/int_cm_analog.c3d"), o);
  ASSERT_TRUE(y) << y.error().to_string();
  EXPECT_NEAR(y->position(0, 0).y(), 0.205, 1e-12);
  EXPECT_DOUBLE_EQ(y->times_s[1], 0.1);
}

struct BadCase {
  const char* file;
  ErrorCode code;
  const char* location;  // after the path
};

// One defect per file (tests/data/bad/trc/make_trc_fixtures.py). Line 6 is the blank line after
// the coordinate row, so data row k is on line 6 + k.
constexpr BadCase kBadCases[] = {
    {"not_trc.trc", ErrorCode::Parse, ":1:1"},
    {"header_cut.trc", ErrorCode::Parse, ":4"},
    {"missing_datarate.trc", ErrorCode::Format, ":2"},
    {"bad_units.trc", ErrorCode::Format, ":3:17"},
    {"num_markers_mismatch.trc", ErrorCode::Format, ":4"},
    {"duplicate_marker.trc", ErrorCode::Format, ":4:48"},
    {"bad_axis_row.trc", ErrorCode::Format, ":5:9"},
    {"wrong_cell_count.trc", ErrorCode::Format, ":9"},
    {"partial_marker.trc", ErrorCode::Format, ":8:12"},
    {"non_number.trc", ErrorCode::Parse, ":11:24"},
    {"nan_coordinate.trc", ErrorCode::Format, ":7:12"},
    {"time_not_increasing.trc", ErrorCode::Format, ":9:3"},
    {"num_frames_mismatch.trc", ErrorCode::Format, ":11"},
};

TEST(TrcBadFixtures, EachDefectHasItsCodeAndLocation) {
  std::set<std::string> covered;
  for (const BadCase& c : kBadCases) {
    SCOPED_TRACE(c.file);
    covered.insert(c.file);
    const std::string path = test::fixture(std::string("bad/trc/") + c.file);
    auto r = io::read_keypoints(path);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, c.code) << r.error().to_string();
    EXPECT_EQ(r.error().where, path + c.location) << r.error().to_string();
    EXPECT_FALSE(r.error().message.empty());
  }
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::fixture("bad/trc"))) {
    if (entry.path().extension() != ".trc") continue;
    ++files;
    EXPECT_TRUE(covered.count(entry.path().filename().string())) << "no test case for " << entry.path();
  }
  EXPECT_EQ(files, static_cast<int>(std::size(kBadCases)));
}

}  // namespace
}  // namespace keyrig
