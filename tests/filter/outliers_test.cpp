#include "keyrig/filter/outliers.hpp"

#include <gtest/gtest.h>

#include "keyrig/filter/cleanup.hpp"

namespace keyrig::filter {
namespace {

using keypoints::KeypointClip;
using math::Vec3;

// A subject walking along +Z at 1 m/s: pelvis, left and right wrists, at `fps`.
KeypointClip walking(int frames, double fps = 30.0) {
  KeypointClip c;
  c.names = {"pelvis", "left_wrist", "right_wrist"};
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    c.times_s.push_back(t);
    for (const Vec3& p : {Vec3(0, 1, t), Vec3(0.4, 1, t), Vec3(-0.4, 1, t)}) {
      c.positions.push_back(p);
      c.confidence.push_back(1.0f);
    }
  }
  return c;
}

size_t at(int f, int p) { return size_t(f) * 3 + size_t(p); }

TEST(Outliers, SwapsAreRepaired) {
  const KeypointClip clean = walking(60);
  KeypointClip c = clean;
  for (int f = 20; f < 25; ++f) std::swap(c.positions[at(f, 1)], c.positions[at(f, 2)]);
  auto r = clean_outliers(c, {});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->swaps_repaired, 5);
  EXPECT_EQ(c.positions, clean.positions);
  // With repair off, the swap stays (the gate then rejects the jumped points instead).
  KeypointClip off = clean;
  for (int f = 20; f < 25; ++f) std::swap(off.positions[at(f, 1)], off.positions[at(f, 2)]);
  OutlierParams p;
  p.repair_swaps = false;
  p.gate = false;
  ASSERT_TRUE(clean_outliers(off, p));
  EXPECT_NE(off.positions, clean.positions);
}

TEST(Outliers, TeleportsAreGatedAndShortGapsInterpolated) {
  const KeypointClip clean = walking(60);
  KeypointClip c = clean;
  c.positions[at(30, 1)] += Vec3(0.0, 0.6, 0.0);
  for (int f = 40; f < 44; ++f) { c.positions[at(f, 2)] = Vec3::Zero(); c.confidence[at(f, 2)] = 0.0f; }
  auto r = clean_outliers(c, {});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->gated, 1);
  EXPECT_EQ(r->filled, 1 + 4);
  EXPECT_EQ(r->held, 0);
  for (size_t i = 0; i < c.positions.size(); ++i) EXPECT_NEAR((c.positions[i] - clean.positions[i]).norm(), 0.0, 1e-9) << i;
  EXPECT_EQ(c.confidence[at(30, 1)], OutlierParams{}.filled_confidence);
}

TEST(Outliers, LongGapsHoldWithTheBodyAndBlendBack) {
  const KeypointClip clean = walking(90);
  KeypointClip c = clean;
  // The left wrist is lost for 1 s (30 frames) while the body walks on; no gating needed.
  for (int f = 30; f < 60; ++f) { c.positions[at(f, 1)] = Vec3::Zero(); c.confidence[at(f, 1)] = 0.0f; }
  auto r = clean_outliers(c, {});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->held, 30);
  // Held relative to the walking body: the wrist stays at the right place (the body moves rigidly).
  for (int f = 30; f < 60; ++f) EXPECT_NEAR((c.positions[at(f, 1)] - clean.positions[at(f, 1)]).norm(), 0.0, 1e-9);
  EXPECT_EQ(c.confidence[at(45, 1)], OutlierParams{}.held_confidence);
}

TEST(Outliers, StreamingHoldsThenBlendsBack) {
  const KeypointClip clean = walking(60);
  KeypointClip c = clean;
  // A wrist that is lost and comes back displaced by 5 cm: the return is blended, not a jump.
  for (int f = 20; f < 30; ++f) c.confidence[at(f, 1)] = 0.0f;
  for (int f = 30; f < 60; ++f) c.positions[at(f, 1)] += Vec3(0.05, 0, 0);
  OutlierFilter filter(c.names, {}, /*hold_gaps=*/true);
  std::vector<double> x;
  for (int f = 0; f < 60; ++f) {
    filter.process(c.times_s[size_t(f)], std::span(c.positions).subspan(at(f, 0), 3),
                   std::span(c.confidence).subspan(at(f, 0), 3));
    x.push_back(c.positions[at(f, 1)].x());
  }
  EXPECT_EQ(filter.report().held, 10);
  EXPECT_NEAR(x[25], 0.4, 1e-9);                 // held
  EXPECT_GT(x[30], 0.4); EXPECT_LT(x[30], 0.45);  // blending
  EXPECT_NEAR(x[40], 0.45, 1e-9);                // back on the measurement
  for (int f = 31; f < 40; ++f) EXPECT_GE(x[size_t(f)], x[size_t(f - 1)]);
}

TEST(Cleanup, StreamIsCausal) {
  KeypointClip a = walking(40);
  for (size_t i = 0; i < a.positions.size(); ++i) a.positions[i] += Vec3(0.001 * double(i % 7), 0, 0);
  KeypointClip b = a;
  for (int f = 25; f < 40; ++f) b.positions[at(f, 1)] += Vec3(0.3, 0.2, 0.0);  // change the future
  ASSERT_TRUE(cleanup_clip(a, FilterMode::Stream));
  ASSERT_TRUE(cleanup_clip(b, FilterMode::Stream));
  for (int f = 0; f < 25; ++f)
    for (int p = 0; p < 3; ++p) EXPECT_EQ(a.positions[at(f, p)], b.positions[at(f, p)]) << f;
  EXPECT_NE(a.positions[at(30, 1)], b.positions[at(30, 1)]);
}

TEST(Cleanup, ModesAndSummary) {
  EXPECT_EQ(filter_mode_from_id("stream"), FilterMode::Stream);
  EXPECT_EQ(filter_mode_from_id("offline"), FilterMode::Offline);
  EXPECT_EQ(filter_mode_from_id("none"), FilterMode::None);
  EXPECT_FALSE(filter_mode_from_id("fast"));
  KeypointClip c = walking(60);
  std::swap(c.positions[at(10, 1)], c.positions[at(10, 2)]);
  const KeypointClip before = c;
  auto none = cleanup_clip(c, FilterMode::None);
  ASSERT_TRUE(none);
  EXPECT_EQ(c.positions, before.positions);
  auto off = cleanup_clip(c, FilterMode::Offline);
  ASSERT_TRUE(off);
  EXPECT_NE(off->summary().find("1 left/right swaps repaired"), std::string::npos) << off->summary();
  EXPECT_NE(off->summary().find("30 fps"), std::string::npos) << off->summary();
}

TEST(Outliers, ValidateNamesTheField) {
  OutlierParams p;
  p.max_speed_mps = 0.0;
  Status s = p.validate();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("max_speed_mps"), std::string::npos);
  for (auto edit : std::initializer_list<void (*)(OutlierParams&)>{
           [](OutlierParams& q) { q.min_confidence = -0.1; }, [](OutlierParams& q) { q.swap_ratio = 0.0; },
           [](OutlierParams& q) { q.swap_margin_m = -1; }, [](OutlierParams& q) { q.gate_margin_m = NAN; },
           [](OutlierParams& q) { q.short_gap_s = -1; }, [](OutlierParams& q) { q.blend_s = INFINITY; },
           [](OutlierParams& q) { q.filled_confidence = 2.0f; }, [](OutlierParams& q) { q.held_confidence = -1.0f; }}) {
    OutlierParams q;
    edit(q);
    EXPECT_FALSE(q.validate());
  }
}

}  // namespace
}  // namespace keyrig::filter
