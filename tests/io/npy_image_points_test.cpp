#include <gtest/gtest.h>

#include <cstring>

#include "keyrig/io/image_points_io.hpp"
#include "keyrig/io/npy_io.hpp"
#include "keyrig/keypoints/layouts.hpp"
#include "support/data_dir.hpp"

using namespace keyrig;

namespace {

// A .npy file (format 1.0, '<f4') in memory.
std::vector<std::byte> npy_f4(const std::string& shape, const std::vector<double>& values) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + shape + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  for (double v : values) {
    const float f = static_cast<float>(v);
    out.append(reinterpret_cast<const char*>(&f), 4);
  }
  std::vector<std::byte> b(out.size());
  std::memcpy(b.data(), out.data(), out.size());
  return b;
}

keypoints::KeypointClip h36m_clip(int frames) {
  keypoints::KeypointClip c;
  c.layout = "h36m17";
  c.names = keypoints::layout_name_strings(keypoints::Layout::H36M17);
  c.source = "3d.npy";
  for (int f = 0; f < frames; ++f) {
    c.times_s.push_back(f / 30.0);
    for (size_t p = 0; p < c.names.size(); ++p) {
      c.positions.push_back(math::Vec3::Zero());
      c.confidence.push_back(1.0f);
    }
  }
  return c;
}

}  // namespace

TEST(NpyImagePoints, MapsOpenPoseBody25OntoH36M) {
  // Point k of frame f at (100 f + k, 10 k); BODY_25's right_knee (10) missing in frame 1.
  std::vector<double> v;
  for (int f = 0; f < 2; ++f)
    for (int k = 0; k < 25; ++k) {
      const bool missing = f == 1 && k == 10;
      v.insert(v.end(), {missing ? 0.0 : 100.0 * f + k, missing ? 0.0 : 10.0 * k});
    }
  const keypoints::KeypointClip clip = h36m_clip(2);
  auto img = io::read_npy_image_points_from_memory(npy_f4("2, 25, 2", v), "2d.npy", clip,
                                                   {.width_px = 1920, .height_px = 1080});
  ASSERT_TRUE(img) << img.error().to_string();
  EXPECT_EQ(img->point_count, 17);
  EXPECT_EQ(img->frame_count(), 2);
  auto at = [&](int f, const char* name) { return img->pixel(f, clip.find(name)); };
  EXPECT_EQ(at(0, "pelvis"), math::Vec2(8, 80));           // mid_hip
  EXPECT_EQ(at(0, "thorax"), math::Vec2(1, 10));           // BODY_25 neck
  EXPECT_EQ(at(0, "neck"), math::Vec2(0, 0));              // nose
  EXPECT_EQ(at(1, "left_wrist"), math::Vec2(107, 70));     // same name
  EXPECT_EQ(at(0, "right_knee"), math::Vec2(10, 100));
  EXPECT_EQ(img->conf(0, clip.find("right_knee")), 1.0f);
  EXPECT_EQ(img->conf(1, clip.find("right_knee")), 0.0f);  // (0, 0) = missing
  EXPECT_EQ(img->conf(0, clip.find("neck")), 0.0f);        // the nose of frame 0 is at (0, 0) too
  EXPECT_EQ(img->conf(0, clip.find("spine")), 0.0f);       // no BODY_25 counterpart
  EXPECT_EQ(img->conf(0, clip.find("head_top")), 0.0f);
}

TEST(NpyImagePoints, SameCountWithConfidenceIsTakenInOrder) {
  std::vector<double> v;
  for (int k = 0; k < 17; ++k) v.insert(v.end(), {1.0 + k, 2.0, 0.5});
  auto img = io::read_npy_image_points_from_memory(npy_f4("1, 17, 3", v), "2d.npy", h36m_clip(1),
                                                   {.width_px = 640, .height_px = 480});
  ASSERT_TRUE(img) << img.error().to_string();
  EXPECT_EQ(img->pixel(0, 16), math::Vec2(17, 2));
  EXPECT_EQ(img->conf(0, 16), 0.5f);
}

TEST(NpyImagePoints, BadInputGetsOneErrorNamingTheFile) {
  const std::vector<double> v(2 * 25 * 2, 1.0);
  const io::ImagePointOptions size{.width_px = 1920, .height_px = 1080};
  auto frames = io::read_npy_image_points_from_memory(npy_f4("2, 25, 2", v), "2d.npy", h36m_clip(3), size);
  ASSERT_FALSE(frames);
  EXPECT_EQ(frames.error().where, "2d.npy");
  EXPECT_NE(frames.error().message.find("2 frames"), std::string::npos) << frames.error().message;
  auto count = io::read_npy_image_points_from_memory(npy_f4("2, 20, 2", std::vector<double>(80, 1.0)), "2d.npy",
                                                     h36m_clip(2), size);
  ASSERT_FALSE(count);
  EXPECT_NE(count.error().message.find("BODY_25"), std::string::npos);
  auto truncated = io::read_npy_image_points_from_memory(npy_f4("2, 25, 2", std::vector<double>(60, 1.0)), "2d.npy",
                                                         h36m_clip(2), size);
  ASSERT_FALSE(truncated);
  EXPECT_EQ(truncated.error().code, ErrorCode::Parse);
  auto nosize = io::read_npy_image_points_from_memory(npy_f4("2, 25, 2", v), "2d.npy", h36m_clip(2), {});
  ASSERT_FALSE(nosize);
  EXPECT_NE(nosize.error().message.find("--image-size"), std::string::npos);
  std::vector<double> bad_conf(17 * 3, 2.0);
  EXPECT_FALSE(io::read_npy_image_points_from_memory(npy_f4("1, 17, 3", bad_conf), "2d.npy", h36m_clip(1), size));
}

TEST(NpyImagePoints, ParsesImageSizes) {
  EXPECT_EQ(*io::parse_image_size("1920x1080"), (std::pair<int, int>{1920, 1080}));
  EXPECT_EQ(*io::parse_image_size("640X480"), (std::pair<int, int>{640, 480}));
  EXPECT_EQ(*io::parse_image_size("640\xC3\x97" "480"), (std::pair<int, int>{640, 480}));
  for (const char* bad : {"", "1920", "x1080", "1920x", "0x10", "-5x10", "12ax10", "10x10x"})
    EXPECT_FALSE(io::parse_image_size(bad)) << bad;
}

TEST(NpyImagePoints, ReadsVideo2bvhOpenPoseDetections) {
  io::NpyKeypointOptions o;
  o.metres_per_unit = 0.001;
  o.up = "+z";
  auto clip = io::read_npy_keypoints(test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy"), o);
  ASSERT_TRUE(clip);
  auto img = io::read_npy_image_points(test::require_data_file("keypoints/video2bvh_cxk/2d_pose.npy"), *clip,
                                       {.width_px = 1920, .height_px = 1080});
  ASSERT_TRUE(img) << img.error().to_string();
  EXPECT_EQ(img->frame_count(), 900);
  long missing = 0;
  for (float c : img->confidence) missing += c == 0.0f ? 1 : 0;
  // 2 of the 17 points (spine, head_top) have no BODY_25 counterpart: 1800 of the missing ones.
  EXPECT_GT(missing, 1800);
  EXPECT_LT(missing, 1800 + 925);
}
