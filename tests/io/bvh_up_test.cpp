// BvhReadOptions::up: a z-up BVH (video2bvh writes one) is turned upright at the root.
#include <gtest/gtest.h>

#include <cstring>

#include "keyrig/io/bvh.hpp"
#include "keyrig/skeleton/fk.hpp"

using namespace keyrig;
using math::Vec3;

namespace {

std::vector<std::byte> bytes(const char* text) {
  std::vector<std::byte> b(std::strlen(text));
  std::memcpy(b.data(), text, b.size());
  return b;
}

// Root at (1, 2, 3) cm in the file; a child 10 cm along the file's +Z (its "up").
constexpr const char* kZUp =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation "
    "Xrotation Yrotation\n"
    " JOINT Head\n {\n  OFFSET 0 0 10\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  "
    "{\n   OFFSET 0 0 5\n  }\n }\n}\n"
    "MOTION\nFrames: 1\nFrame Time: 0.0333333\n1 2 3 0 0 0 0 0 0\n";

}  // namespace

TEST(BvhUp, ZUpFileIsTurnedUprightAtTheRoot) {
  io::BvhReadOptions o;
  o.up = "+z";
  auto clip = io::read_bvh_from_memory(bytes(kZUp), "zup.bvh", o);
  ASSERT_TRUE(clip) << clip.error().to_string();
  const auto poses = io::bvh_frame_poses(*clip);
  const auto p = skeleton::joint_positions(clip->skeleton, poses[0]);
  // (x, y, z) → (x, z, −y), in metres.
  EXPECT_TRUE(p[0].isApprox(Vec3(0.01, 0.03, -0.02), 1e-9)) << p[0].transpose();
  EXPECT_TRUE((p[1] - p[0]).isApprox(Vec3(0, 0.10, 0), 1e-9)) << (p[1] - p[0]).transpose();
  // The default keeps the file's axes: the head is 10 cm along +Z.
  auto plain = io::read_bvh_from_memory(bytes(kZUp), "zup.bvh");
  ASSERT_TRUE(plain);
  const auto q = skeleton::joint_positions(plain->skeleton, io::bvh_frame_poses(*plain)[0]);
  EXPECT_TRUE((q[1] - q[0]).isApprox(Vec3(0, 0, 0.10), 1e-9));
}

TEST(BvhUp, UnknownUpAxisIsRejected) {
  io::BvhReadOptions o;
  o.up = "-y";
  auto clip = io::read_bvh_from_memory(bytes(kZUp), "zup.bvh", o);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(clip.error().where, "BvhReadOptions.up");
}
