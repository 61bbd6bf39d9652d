#include <gtest/gtest.h>

#include "keyrig/demo/humanoid_character.hpp"
#include "keyrig/io/bvh.hpp"
#include "keyrig/pipeline/bvh_units.hpp"
#include "support/data_dir.hpp"

namespace keyrig {
namespace {

pipeline::BvhUnitsGuess guess_file(const std::string& rel) {
  io::BvhReadOptions o;
  o.metres_per_unit = 1.0;
  auto b = io::read_bvh(test::require_data_file(rel), o);
  EXPECT_TRUE(b) << b.error().to_string();
  return pipeline::guess_bvh_units(b->skeleton);
}

TEST(BvhUnits, RealFilesGetTheirKnownUnits) {
  // SOURCES.md: CMU files are in 1/0.45 inch, Bandai Namco in cm, video2bvh's solve in mm (z up).
  for (const char* cmu : {"bvh/cmu/02_01.bvh", "bvh/cmu/131_01.bvh"}) {
    const auto g = guess_file(cmu);
    EXPECT_EQ(g.unit, "CMU units") << cmu << ": " << g.reason;
    EXPECT_NEAR(g.metres_per_unit, 0.0564444, 1e-6);
  }
  EXPECT_EQ(guess_file("bvh/bandai_namco/dataset-1_walk_normal_001.bvh").unit, "cm");
  const auto mm = guess_file("keypoints/video2bvh_cxk/cxk.bvh");
  EXPECT_EQ(mm.unit, "mm") << mm.reason;
  EXPECT_NE(mm.reason.find("leg length"), std::string::npos);
}

TEST(BvhUnits, ScaledCharacterInEveryUnit) {
  // The demo character (metres, leg ≈ 0.8 m) rescaled: each unit is recognised.
  const struct {
    double units_per_metre;
    const char* unit;
  } cases[] = {{1.0, "m"}, {100.0, "cm"}, {1000.0, "mm"}, {1.0 / 0.0254, "inches"}, {0.45 / 0.0254, "CMU units"}};
  for (const auto& c : cases) {
    auto desc = demo::build_humanoid_desc();
    for (auto& j : desc.joints) {
      j.rest_local.translation *= c.units_per_metre;
      if (j.tail_local) *j.tail_local *= c.units_per_metre;
    }
    auto skel = skeleton::build_skeleton(desc);
    ASSERT_TRUE(skel) << skel.error().to_string();
    const auto g = pipeline::guess_bvh_units(*skel);
    EXPECT_EQ(g.unit, c.unit) << g.reason;
    EXPECT_NEAR(g.leg_length_units * g.metres_per_unit, g.leg_length_units / c.units_per_metre, 1e-9);
  }
}

TEST(BvhUnits, NonHumanoidKeepsCentimetresAndSaysSo) {
  skeleton::SkeletonDesc d;
  d.joints.resize(2);
  d.joints[0].name = "root";
  d.joints[1].name = "tip";
  d.joints[1].parent = 0;
  d.joints[1].rest_local.translation = math::Vec3(0, 1, 0);
  auto skel = skeleton::build_skeleton(d);
  ASSERT_TRUE(skel);
  const auto g = pipeline::guess_bvh_units(*skel);
  EXPECT_EQ(g.unit, "cm");
  EXPECT_DOUBLE_EQ(g.metres_per_unit, 0.01);
  EXPECT_NE(g.reason.find("assuming centimetres"), std::string::npos);
}

}  // namespace
}  // namespace keyrig
