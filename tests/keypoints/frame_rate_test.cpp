#include "keyrig/keypoints/frame_rate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "keyrig/filter/cleanup.hpp"

namespace keyrig::keypoints {
namespace {

TEST(FrameRate, SampleFpsIsTheMedianStep) {
  const std::vector<double> t = {0.0, 0.01, 0.02, 0.035, 0.04, 0.05};
  EXPECT_NEAR(sample_fps(t), 100.0, 1e-9);
  // Two dropped frames out of ten steps leave the rate as it is; the mean would say 83 Hz.
  const std::vector<double> dropped = {0.0, 0.01, 0.02, 0.04, 0.05, 0.06, 0.07, 0.09, 0.10, 0.11, 0.12};
  EXPECT_NEAR(sample_fps(dropped), 100.0, 1e-9);
  EXPECT_EQ(sample_fps(std::vector<double>{0.0}, 25.0), 25.0);
  EXPECT_EQ(sample_fps(std::vector<double>{0.0, 0.0, 0.0}, 25.0), 25.0);  // no step
}

TEST(FrameRate, NominalFpsIsTheStatedRateElseTheSampleRate) {
  KeypointClip clip;
  clip.times_s = {0.0, 0.02, 0.04, 0.08, 0.10};  // 50 Hz with a drop
  clip.fps = 48.0;
  EXPECT_EQ(nominal_fps(clip), 48.0);
  clip.fps = 0.0;
  EXPECT_NEAR(nominal_fps(clip), 50.0, 1e-9);
  clip.fps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NEAR(nominal_fps(clip), 50.0, 1e-9);
  // Frames that contradict the stated rate set it (a clip built at 120 Hz in memory with
  // KeypointClip's default 30 left on it); within 0.5–1.5 frame times the stated rate stands.
  clip.fps = 30.0;
  clip.times_s = {0.0, 1 / 120.0, 2 / 120.0, 3 / 120.0};
  EXPECT_NEAR(nominal_fps(clip), 120.0, 1e-9);
  clip.times_s = {0.0, 0.1, 0.2};  // 10 Hz against 30 stated
  EXPECT_NEAR(nominal_fps(clip), 10.0, 1e-9);
  clip.times_s = {0.0, 1 / 25.0, 2 / 25.0};  // 25 Hz: the stated 30 stands
  EXPECT_EQ(nominal_fps(clip), 30.0);
  EXPECT_DOUBLE_EQ(nominal_frame_time_s(clip), 1.0 / 30.0);
  clip.times_s = {0.5};  // no rate known at all
  clip.fps = 0.0;
  EXPECT_EQ(nominal_fps(clip), 0.0);
  EXPECT_EQ(nominal_frame_time_s(clip), 0.0);
}

// The stream's smoothing is designed for the nominal rate whoever runs it (cleanup_clip here,
// open_stream for a live header); offline smoothing follows the frames' own rate.
TEST(FrameRate, StreamCleanupTakesTheNominalRateAndOfflineTheSampleRate) {
  KeypointClip clip;
  clip.names = {"pelvis"};
  for (int f = 0; f < 40; ++f) {
    if (f == 7 || f == 8) continue;  // dropped frames
    clip.times_s.push_back(f / 60.0);
    clip.positions.emplace_back(0.0, 1.0, 0.0);
    clip.confidence.push_back(1.0f);
  }
  clip.fps = 50.0;  // stated, deliberately not the frames' 60 Hz
  KeypointClip offline = clip, stream = clip;
  auto s = filter::cleanup_clip(stream, filter::FilterMode::Stream, {});
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  EXPECT_EQ(s->fps, 50.0);
  auto o = filter::cleanup_clip(offline, filter::FilterMode::Offline, {});
  ASSERT_TRUE(o.ok()) << o.error().to_string();
  EXPECT_NEAR(o->fps, 60.0, 1e-9);
  stream = clip;
  stream.fps = 0.0;  // none stated: the frames' rate for both
  s = filter::cleanup_clip(stream, filter::FilterMode::Stream, {});
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  EXPECT_NEAR(s->fps, 60.0, 1e-9);
}

}  // namespace
}  // namespace keyrig::keypoints
