// .npy keypoints carry no unit or up axis: guessed from the leg's length and the spine.
#include <gtest/gtest.h>

#include "keyrig/demo/synthetic_clip.hpp"
#include "keyrig/pipeline/keypoint_guess.hpp"
#include "keyrig/pipeline/keypoint_source.hpp"
#include "support/data_dir.hpp"

using namespace keyrig;

namespace {

// The synthetic MediaPipe clip in another unit and, optionally, Z-up axes (file axes: (x, y, z)
// of keyrig's frame become (x, −z, y), as a Z-up file holds them).
keypoints::KeypointClip in_units(double units_per_metre, bool z_up) {
  keypoints::KeypointClip c = demo::synthesize_mediapipe_clip();
  for (auto& p : c.positions) {
    p *= units_per_metre;
    if (z_up) p = math::Vec3(p.x(), -p.z(), p.y());
  }
  return c;
}

}  // namespace

TEST(KeypointGuess, UnitsFromTheLegAndUpFromTheSpine) {
  const struct {
    double units_per_metre;
    double expected_mpu;
  } units[] = {{1.0, 1.0}, {100.0, 0.01}, {1000.0, 0.001}};
  for (const auto& u : units)
    for (bool z_up : {false, true}) {
      const auto g = pipeline::guess_keypoint_frame(in_units(u.units_per_metre, z_up));
      EXPECT_DOUBLE_EQ(g.metres_per_unit, u.expected_mpu) << g.units_reason;
      EXPECT_EQ(g.up, z_up ? "+z" : "+y") << g.up_reason;
      EXPECT_TRUE(g.up_from_data) << g.up_reason;
    }
  // A leg of 10 m in metres, or 10 mm: no unit fits, metres are kept and said.
  const auto giant = pipeline::guess_keypoint_frame(in_units(12.0, false));
  EXPECT_DOUBLE_EQ(giant.metres_per_unit, 1.0);
  EXPECT_NE(giant.units_reason.find("fits no usual unit"), std::string::npos) << giant.units_reason;
  // No confident point: the defaults, said.
  keypoints::KeypointClip dim = in_units(1000.0, true);
  std::fill(dim.confidence.begin(), dim.confidence.end(), 0.0f);
  const auto none = pipeline::guess_keypoint_frame(dim);
  EXPECT_DOUBLE_EQ(none.metres_per_unit, 1.0);
  EXPECT_EQ(none.up, "+y");
  EXPECT_FALSE(none.up_from_data);
}

TEST(KeypointGuess, Video2bvhsLifterOutputIsMillimetresZUp) {
  // SOURCES.md: 3d_pose.npy is Human3.6M-17, z-up, in millimetres.
  const std::string npy = test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy");
  std::string note;
  auto guessed = pipeline::read_keypoint_source(npy, {.layout = "h36m17"}, skeleton::Skeleton{}, &note);
  ASSERT_TRUE(guessed) << guessed.error().to_string();
  EXPECT_NE(note.find("assuming mm"), std::string::npos) << note;
  EXPECT_NE(note.find("reading as +z up"), std::string::npos) << note;
  auto given = pipeline::read_keypoint_source(npy, {.layout = "h36m17", .units = "mm", .up = "+z"}, skeleton::Skeleton{});
  ASSERT_TRUE(given);
  ASSERT_EQ(guessed->positions.size(), given->positions.size());
  for (size_t i = 0; i < given->positions.size(); ++i)
    ASSERT_EQ(guessed->positions[i], given->positions[i]) << i;
}
