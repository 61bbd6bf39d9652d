#include "keyrig/filter/kalman.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "keyrig/eval/step_response.hpp"

namespace keyrig::filter {
namespace {

using math::Vec3;

// Runs one point through the filter; returns the x coordinate of every output.
std::vector<double> run_1d(const KalmanParams& params, const std::vector<double>& xs, double fps,
                           const std::vector<float>& conf = {}) {
  KalmanFilter f(std::vector<KalmanParams>{params});
  std::vector<double> out;
  for (size_t i = 0; i < xs.size(); ++i) {
    Vec3 p[1] = {Vec3(xs[i], 0.0, 0.0)};
    const float c[1] = {conf.empty() ? 1.0f : conf[i]};
    f.filter(static_cast<double>(i) / fps, p, c);
    out.push_back(p[0].x());
  }
  return out;
}

TEST(Kalman, ConstantSignalIsUnchanged) {
  KalmanFilter f(std::vector<std::string>{"left_wrist", "pelvis"});
  for (int i = 0; i < 100; ++i) {
    Vec3 p[2] = {Vec3(0.3, 1.2, -0.4), Vec3(0.0, 0.9, 0.1)};
    const float c[2] = {1.0f, 1.0f};
    f.filter(i / 30.0, p, c);
    EXPECT_NEAR((p[0] - Vec3(0.3, 1.2, -0.4)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((p[1] - Vec3(0.0, 0.9, 0.1)).norm(), 0.0, 1e-12);
  }
}

TEST(Kalman, ParametersComeFromTheBodyPart) {
  KalmanPartParams parts;
  parts.hand.process_noise = 7.0;
  parts.torso.process_noise = 0.5;
  KalmanFilter f(std::vector<std::string>{"LeftHand", "Spine", "left_foot_index"}, parts);
  EXPECT_EQ(f.params(0).process_noise, 7.0);
  EXPECT_EQ(f.params(1).process_noise, 0.5);
  EXPECT_EQ(f.params(2).process_noise, parts.foot.process_noise);
}

// The constant-acceleration model follows a ramp and a parabola without lag once settled; the
// constant-velocity model follows the ramp but trails the parabola.
TEST(Kalman, NoSteadyStateLagOnRampsAndParabolas) {
  const double fps = 60.0;
  std::vector<double> ramp, parabola;
  for (int i = 0; i < 600; ++i) {
    const double t = i / fps;
    ramp.push_back(1.5 * t);
    parabola.push_back(0.5 * 2.0 * t * t);  // 2 m/s²
  }
  KalmanParams ca;
  ca.speed_ref_mps = 0.0;  // the linear filter
  KalmanParams cv = ca;
  cv.model = KalmanParams::Model::ConstantVelocity;
  cv.process_noise = 0.3;
  EXPECT_NEAR(run_1d(ca, ramp, fps).back(), ramp.back(), 1e-6);
  EXPECT_NEAR(run_1d(cv, ramp, fps).back(), ramp.back(), 1e-6);
  EXPECT_NEAR(run_1d(ca, parabola, fps).back(), parabola.back(), 1e-6);
  EXPECT_GT(parabola.back() - run_1d(cv, parabola, fps).back(), 0.002);  // trails by > 2 mm
}

// White noise at rest: the output's second differences (the jitter measure) are ≥ 5× smaller.
TEST(Kalman, ReducesNoiseAtRest) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<double> xs;
  for (int i = 0; i < 2000; ++i) xs.push_back(noise(rng));
  const std::vector<double> ys = run_1d(KalmanParams{}, xs, 120.0);
  auto accel = [](const std::vector<double>& v) {
    double s = 0.0;
    for (size_t i = 200; i + 1 < v.size(); ++i) s += std::abs(v[i + 1] - 2.0 * v[i] + v[i - 1]);
    return s;
  };
  EXPECT_GT(accel(xs) / accel(ys), 5.0);
}

// A step well outside the noise (≥ 5 σ) is followed within a frame thanks to the innovation
// inflation; without it the delay is about two and a half frames at 120 fps.
TEST(Kalman, FollowsALargeStepWithinOneFrame) {
  for (double fps : {120.0, 30.0})
    for (double size : {0.05, 0.1, 0.3}) {
      std::vector<double> xs(120, 0.0);
      for (size_t i = 60; i < xs.size(); ++i) xs[i] = size;
      auto r = eval::step_response(run_1d(KalmanParams{}, xs, fps), 60, 0.0, size);
      ASSERT_TRUE(r) << r.error().to_string();
      EXPECT_LE(r->delay_frames, 1.0) << fps << " fps, " << size << " m";
      EXPECT_GE(r->delay_frames, 0.0);
      EXPECT_LT(r->overshoot, 0.3) << fps << " fps, " << size << " m";
      if (fps == 120.0 && size == 0.05) {
        KalmanParams no_inflation;
        no_inflation.innovation_gain = 0.0;
        auto slow = eval::step_response(run_1d(no_inflation, xs, fps), 60, 0.0, size);
        ASSERT_TRUE(slow);
        EXPECT_GT(slow->delay_frames, 2.0);
      }
    }
}

TEST(Kalman, ConfidenceLowersInfluenceAndMissingHolds) {
  auto second = [](float conf) {
    return run_1d(KalmanParams{}, {0.0, 0.0, 0.0, 0.01}, 30.0, {1.0f, 1.0f, 1.0f, conf}).back();
  };
  const double full = second(1.0f), half = second(0.5f);
  EXPECT_GT(full, 0.0);
  EXPECT_GT(half, 0.0);
  EXPECT_LT(half, full);
  EXPECT_EQ(second(0.0f), run_1d(KalmanParams{}, {0.0, 0.0, 0.0}, 30.0).back());  // held
}

TEST(Kalman, UnconfidentSamplesDoNotStartTheFilter) {
  auto run = [](double min_confidence) {
    KalmanFilter f(std::vector<std::string>{"left_wrist"});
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
  // Without the threshold the bogus start is weighted by its confidence (variance σ²/0.05), so it
  // pulls only a little — but it does.
  EXPECT_GT((run(0.0) - Vec3(0.4, 1.0, 0.0)).norm(), 1e-6);
}

// A point that comes back after a long gap restarts where it is seen, with no memory of before.
TEST(Kalman, LongGapRestarts) {
  std::vector<double> xs(40, 0.0);
  std::vector<float> conf(40, 1.0f);
  for (size_t i = 10; i < 30; ++i) conf[i] = 0.0f;  // 20 frames = 0.67 s at 30 fps
  for (size_t i = 30; i < 40; ++i) xs[i] = 0.5;
  const std::vector<double> ys = run_1d(KalmanParams{}, xs, 30.0, conf);
  EXPECT_EQ(ys[20], 0.0);
  EXPECT_EQ(ys[30], 0.5);
}

TEST(Kalman, ValidateNamesTheField) {
  KalmanPartParams p;
  p.hand.process_noise = -1.0;
  Status s = p.validate();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("hand"), std::string::npos);
  EXPECT_NE(s.error().message.find("process_noise"), std::string::npos);
  auto bad = [](auto change) {
    KalmanParams k;
    change(k);
    return !k.validate();
  };
  EXPECT_TRUE(bad([](KalmanParams& k) { k.measurement_sigma_m = 0.0; }));
  EXPECT_TRUE(bad([](KalmanParams& k) { k.speed_ref_mps = -1.0; }));
  EXPECT_TRUE(bad([](KalmanParams& k) { k.innovation_threshold = NAN; }));
  EXPECT_TRUE(bad([](KalmanParams& k) { k.innovation_gain = -0.1; }));
  EXPECT_TRUE(bad([](KalmanParams& k) { k.reset_after_s = 0.0; }));
  EXPECT_TRUE(bad([](KalmanParams& k) { k.model = static_cast<KalmanParams::Model>(7); }));
  EXPECT_TRUE(KalmanParams{}.validate());
}

// innovation(): +inf where the point (re)starts, about 3 (χ² with three degrees of freedom) on
// noise the model fits, large on a sudden move, 0 where the sample is no measurement.
TEST(Kalman, InnovationReportsHowFarTheSampleWasFromThePrediction) {
  KalmanFilter f(std::vector<std::string>{"pelvis"});
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 0.01);
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3 p[1] = {Vec3(n(rng), 1.0 + n(rng), n(rng))};
    const float c[1] = {1.0f};
    f.filter(i / 120.0, p, c);
    if (i == 0) {
      EXPECT_TRUE(std::isinf(f.innovation(0)));
    }
    if (i >= 200) sum += f.innovation(0), ++count;
  }
  EXPECT_NEAR(sum / count, 3.0, 0.5);
  Vec3 moved[1] = {Vec3(0.2, 1.0, 0.0)};
  const float seen[1] = {1.0f}, unseen[1] = {0.0f};
  f.filter(2000 / 120.0, moved, seen);
  EXPECT_GT(f.innovation(0), 100.0);
  f.filter(2001 / 120.0, moved, unseen);
  EXPECT_EQ(f.innovation(0), 0.0);
}

}  // namespace
}  // namespace keyrig::filter
