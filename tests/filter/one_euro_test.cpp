#include "keyrig/filter/one_euro.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace keyrig::filter {
namespace {

using math::Vec3;

TEST(OneEuro, ConstantSignalIsUnchanged) {
  OneEuroFilter f(std::vector<std::string>{"left_wrist", "pelvis"});
  for (int i = 0; i < 100; ++i) {
    Vec3 p[2] = {Vec3(0.3, 1.2, -0.4), Vec3(0.0, 0.9, 0.1)};
    const float c[2] = {1.0f, 1.0f};
    f.filter(i / 30.0, p, c);
    EXPECT_EQ(p[0], Vec3(0.3, 1.2, -0.4));
    EXPECT_EQ(p[1], Vec3(0.0, 0.9, 0.1));
  }
}

TEST(OneEuro, ParametersComeFromTheBodyPart) {
  OneEuroPartParams parts;
  parts.hand.min_cutoff_hz = 7.0;
  parts.torso.min_cutoff_hz = 0.5;
  OneEuroFilter f(std::vector<std::string>{"LeftHand", "Spine", "left_foot_index"}, parts);
  EXPECT_EQ(f.params(0).min_cutoff_hz, 7.0);
  EXPECT_EQ(f.params(1).min_cutoff_hz, 0.5);
  EXPECT_EQ(f.params(2).min_cutoff_hz, parts.foot.min_cutoff_hz);
}

// At rest the filter is a first-order low-pass with α = 1 / (1 + 1/(2π fc Te)): check one step.
TEST(OneEuro, FirstStepFollowsTheDocumentedFormula) {
  OneEuroFilter f(std::vector<OneEuroParams>{{1.0, 0.0, 1.0, 0.0}});
  Vec3 p[1] = {Vec3::Zero()};
  float c[1] = {1.0f};
  f.filter(0.0, p, c);
  p[0] = Vec3(1.0, 0.0, 0.0);
  f.filter(0.1, p, c);
  const double alpha = 1.0 / (1.0 + 1.0 / (2.0 * 3.14159265358979 * 1.0 * 0.1));
  EXPECT_NEAR(p[0].x(), alpha, 1e-12);
  EXPECT_NEAR(smoothing_alpha(1.0, 0.1), alpha, 1e-12);
}

TEST(OneEuro, ConfidenceLowersInfluenceAndZeroHolds) {
  auto step = [](float conf) {
    OneEuroFilter f(std::vector<OneEuroParams>{{1.0, 0.0, 1.0, 0.0}});
    Vec3 p[1] = {Vec3::Zero()};
    float c[1] = {1.0f};
    f.filter(0.0, p, c);
    p[0] = Vec3(1.0, 0.0, 0.0);
    c[0] = conf;
    f.filter(0.1, p, c);
    return p[0].x();
  };
  EXPECT_NEAR(step(0.5f), 0.5 * step(1.0f), 1e-12);
  EXPECT_EQ(step(0.0f), 0.0);
}

// Noise is reduced at rest and a moving point is followed with little lag thanks to beta.
TEST(OneEuro, BetaCutsLagOnFastMotion) {
  auto lag_of = [](double beta) {
    OneEuroFilter f(std::vector<OneEuroParams>{{1.0, beta, 1.0, 0.0}});
    const double fps = 60.0, v = 2.0;  // 2 m/s ramp
    double x = 0.0;
    for (int i = 0; i < 120; ++i) {
      Vec3 p[1] = {Vec3(v * i / fps, 0, 0)};
      const float c[1] = {1.0f};
      f.filter(i / fps, p, c);
      x = p[0].x();
    }
    return (v * 119 / fps - x) / v * fps;  // frames behind
  };
  EXPECT_GT(lag_of(0.0), 5.0);
  EXPECT_LT(lag_of(5.0), 1.0);
}

// Lag compensation adds back the ramp delay: a point moving at constant speed is followed exactly.
TEST(OneEuro, LagCompensationRemovesRampDelay) {
  auto lag_of = [](double lead) {
    OneEuroFilter f(std::vector<OneEuroParams>{{1.0, 0.0, 1.0, lead}});
    const double fps = 60.0, v = 1.0;
    double x = 0.0;
    for (int i = 0; i < 600; ++i) {
      Vec3 p[1] = {Vec3(v * i / fps, 0, 0)};
      const float c[1] = {1.0f};
      f.filter(i / fps, p, c);
      x = p[0].x();
    }
    return (v * 599 / fps - x) / v * fps;
  };
  EXPECT_GT(lag_of(0.0), 5.0);
  EXPECT_NEAR(lag_of(1.0), 0.0, 0.01);
  EXPECT_FALSE((OneEuroParams{1.0, 1.0, 1.0, 1.5}.validate()));
}

TEST(OneEuro, UnconfidentSamplesDoNotStartTheFilter) {
  // An off-screen wrist: the tracker reports a made-up position at visibility 0.05, then sees it.
  auto run = [](double min_confidence) {
    OneEuroFilter f(std::vector<std::string>{"left_wrist"});
    f.set_min_confidence(min_confidence);
    Vec3 out = Vec3::Zero();
    for (int i = 0; i < 4; ++i) {
      const bool seen = i >= 2;
      Vec3 p[1] = {seen ? Vec3(0.4, 1.0, 0.0) : Vec3(3.0, -2.0, 5.0)};
      const float c[1] = {seen ? 1.0f : 0.05f};
      f.filter(i / 30.0, p, c);
      out = p[0];
    }
    return out;
  };
  EXPECT_LT((run(0.5) - Vec3(0.4, 1.0, 0.0)).norm(), 1e-12);  // started on the first seen sample
  EXPECT_GT((run(0.0) - Vec3(0.4, 1.0, 0.0)).norm(), 0.005);  // the bogus start pulls it ~1 cm away
}

TEST(OneEuro, ValidateNamesTheField) {
  OneEuroPartParams p;
  p.hand.beta = -1.0;
  Status s = p.validate();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("hand"), std::string::npos);
  EXPECT_NE(s.error().message.find("beta"), std::string::npos);
  EXPECT_FALSE((OneEuroParams{0.0, 1.0, 1.0}.validate()));
  EXPECT_FALSE((OneEuroParams{1.0, 1.0, NAN}.validate()));
  EXPECT_TRUE((OneEuroParams{}.validate()));
}

}  // namespace
}  // namespace keyrig::filter
