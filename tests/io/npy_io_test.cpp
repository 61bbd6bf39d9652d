#include <gtest/gtest.h>

#include <cstring>

#include "keyrig/io/npy_io.hpp"
#include "support/data_dir.hpp"

using namespace keyrig;

namespace {

// A .npy file (format 1.0) in memory.
std::vector<std::byte> npy(const std::string& descr, const std::string& shape, const std::vector<double>& values,
                           bool fortran = false) {
  std::string header = "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") +
                       ", 'shape': (" + shape + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  for (double v : values) {
    if (descr == "<f4") {
      const float f = static_cast<float>(v);
      out.append(reinterpret_cast<const char*>(&f), 4);
    } else {
      out.append(reinterpret_cast<const char*>(&v), 8);
    }
  }
  std::vector<std::byte> b(out.size());
  std::memcpy(b.data(), out.data(), out.size());
  return b;
}

}  // namespace

TEST(Npy, ReadsH36MInMillimetresZUp) {
  std::vector<double> v;
  for (int f = 0; f < 2; ++f)
    for (int p = 0; p < 17; ++p) v.insert(v.end(), {1.0 * p, 2.0 * p + f, 3.0});
  io::NpyKeypointOptions o;
  o.metres_per_unit = 0.001;
  o.up = "+z";
  o.fps = 50;
  for (const char* dt : {"<f4", "<f8"}) {
    auto clip = io::read_npy_keypoints_from_memory(npy(dt, "2, 17, 3", v), "x.npy", o);
    ASSERT_TRUE(clip) << clip.error().to_string();
    EXPECT_EQ(clip->layout, "h36m17");
    EXPECT_EQ(clip->frame_count(), 2);
    EXPECT_EQ(clip->names[13], "left_wrist");
    EXPECT_NEAR(clip->times_s[1], 0.02, 1e-12);
    // (x, y, z) mm z-up → (x, z, −y) m.
    const math::Vec3 p = clip->position(1, 5);
    EXPECT_NEAR(p.x(), 0.005, 1e-9);
    EXPECT_NEAR(p.y(), 0.003, 1e-9);
    EXPECT_NEAR(p.z(), -0.011, 1e-9);
  }
}

TEST(Npy, ReadsTheRealVideo2BvhFile) {
  io::NpyKeypointOptions o;
  o.metres_per_unit = 0.001;
  o.up = "+z";
  auto clip = io::read_npy_keypoints(test::require_data_file("keypoints/video2bvh_cxk/3d_pose.npy"), o);
  ASSERT_TRUE(clip) << clip.error().to_string();
  EXPECT_EQ(clip->frame_count(), 900);
  // The subject's left hip is on +X of its right hip and the head above the pelvis.
  const auto& c = *clip;
  EXPECT_GT(c.position(0, c.find("left_hip")).x(), c.position(0, c.find("right_hip")).x());
  EXPECT_GT(c.position(0, c.find("head_top")).y(), c.position(0, c.find("pelvis")).y() + 0.4);
}

TEST(Npy, BadArraysGiveOneClearError) {
  const std::vector<double> v(2 * 17 * 3, 0.0);
  struct Case {
    std::vector<std::byte> bytes;
    ErrorCode code;
    const char* says;
  };
  std::vector<double> nan = v;
  nan[7] = std::nan("");
  auto trunc = npy("<f8", "2, 17, 3", v);
  trunc.resize(trunc.size() - 8);
  const std::vector<Case> cases = {
      {npy("<f8", "2, 17, 3", v, true), ErrorCode::Format, "Fortran"},
      {npy("<i4", "2, 17, 3", {}), ErrorCode::Format, "dtype"},
      {npy(">f8", "2, 17, 3", v), ErrorCode::Format, "dtype"},
      {npy("<f8", "2, 16, 3", std::vector<double>(2 * 16 * 3, 0.0)), ErrorCode::Format, "17 points"},
      {npy("<f8", "2, 17, 2", std::vector<double>(2 * 17 * 2, 0.0)), ErrorCode::Unsupported, "2D points"},
      {npy("<f8", "2, 17", std::vector<double>(34, 0.0)), ErrorCode::Format, "3-dimensional"},
      {npy("<f8", "2, 17, 3", nan), ErrorCode::Format, "non-finite"},
      {trunc, ErrorCode::Parse, "truncated"},
      {std::vector<std::byte>(5, std::byte{0}), ErrorCode::Parse, "magic"},
      // Shapes that are not tuples of non-negative integers (read as (1, 17, 3) and (900, 5, 17, 3) before).
      {npy("<f8", "-1, 17, 3", v), ErrorCode::Format, "non-negative integers"},
      {npy("<f8", "2.5, 17, 3", v), ErrorCode::Format, "non-negative integers"},
      {npy("<f8", "2, , 3", v), ErrorCode::Format, "non-negative integers"},
      {npy("<f8", "2, 17, 3LL", v), ErrorCode::Format, "non-negative integers"},
      {npy("<f8", ",", v), ErrorCode::Format, "non-negative integers"},
  };
  for (const auto& c : cases) {
    auto r = io::read_npy_keypoints_from_memory(c.bytes, "bad.npy");
    ASSERT_FALSE(r) << c.says;
    EXPECT_EQ(r.error().code, c.code) << r.error().to_string();
    EXPECT_NE(r.error().message.find(c.says), std::string::npos) << r.error().to_string();
    EXPECT_EQ(r.error().where, "bad.npy");
  }
}

TEST(Npy, ShapesWithATrailingCommaSpacesOrPython2LongsAreRead) {
  const std::vector<double> v(2 * 17 * 3, 0.5);
  for (const char* shape : {"2, 17, 3", "2,17,3", " 2 , 17 , 3 ", "2, 17, 3,", "2L, 17L, 3L"}) {  // the last: Python 2
    auto r = io::read_npy_keypoints_from_memory(npy("<f8", shape, v), "ok.npy");
    ASSERT_TRUE(r) << shape << ": " << r.error().to_string();
    EXPECT_EQ(r->frame_count(), 2) << shape;
  }
}

TEST(Npy, ReadsOpenPoseBody25Layout) {
  std::vector<double> v;
  for (int p = 0; p < 25; ++p) v.insert(v.end(), {0.5 * p, 1.0, -0.25 * p});
  io::NpyKeypointOptions o;
  o.layout = keypoints::Layout::Body25;
  auto clip = io::read_npy_keypoints_from_memory(npy("<f8", "1, 25, 3", v), "b.npy", o);
  ASSERT_TRUE(clip) << clip.error().to_string();
  EXPECT_EQ(clip->layout, "body25");
  EXPECT_EQ(clip->names[8], "mid_hip");
  EXPECT_EQ(clip->position(0, 8), math::Vec3(4.0, 1.0, -2.0));
  // A 17-point array is not BODY_25.
  std::vector<double> w(17 * 3, 0.0);
  auto bad = io::read_npy_keypoints_from_memory(npy("<f8", "1, 17, 3", w), "b.npy", o);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::Format);
}
