#include "keyrig/filter/fir_smoother.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

namespace keyrig::filter {
namespace {

using math::Vec3;

struct Outputs {
  std::vector<Vec3> fir, kalman;
};

// One point named `name` through a FirSmoother and a KalmanFilter alone; `x(f)` gives frame f.
template <class Signal>
Outputs run(const std::string& name, double fps, int frames, Signal x, double frame_time_s = -1.0,
        const std::vector<float>& conf = {}) {
  FirSmoother fir({name}, frame_time_s < 0.0 ? 1.0 / fps : frame_time_s);
  KalmanFilter kalman(std::vector<std::string>{name});
  Outputs r;
  for (int f = 0; f < frames; ++f) {
    Vec3 a[1] = {x(f)}, b[1] = {x(f)};
    const float c[1] = {conf.empty() ? 1.0f : conf[static_cast<size_t>(f)]};
    fir.filter(f / fps, a, c);
    kalman.filter(f / fps, b, c);
    r.fir.push_back(a[0]);
    r.kalman.push_back(b[0]);
  }
  return r;
}

double jitter(const std::vector<Vec3>& p, int from) {
  double sum = 0.0;
  for (size_t f = static_cast<size_t>(from) + 1; f + 1 < p.size(); ++f) sum += (p[f + 1] - 2.0 * p[f] + p[f - 1]).norm();
  return sum / static_cast<double>(p.size() - static_cast<size_t>(from) - 2);
}

double rms_error(const std::vector<Vec3>& p, const std::vector<Vec3>& truth, int from) {
  double sum = 0.0;
  for (size_t f = static_cast<size_t>(from); f < p.size(); ++f) sum += (p[f] - truth[f]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(p.size() - static_cast<size_t>(from)));
}

// A hand swinging 10 cm at 1 Hz with 1 cm of noise, 120 fps: 5× less jitter, and closer to the
// motion than the raw samples. (On this smooth sine the Kalman filter does about as well; on mocap
// the FIR does better, FilterMeasure.)
TEST(FirSmoother, SmoothsNoiseAndStaysCloseToTheMotion) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 0.01);
  std::vector<Vec3> truth, noisy;
  for (int f = 0; f < 2400; ++f) {
    const double t = f / 120.0;
    truth.emplace_back(0.1 * std::sin(2.0 * std::numbers::pi * t), 1.0 + 0.05 * std::cos(2.0 * std::numbers::pi * t), 0.0);
    noisy.push_back(truth.back() + Vec3(n(rng), n(rng), n(rng)));
  }
  const Outputs r = run("left_wrist", 120.0, 2400, [&](int f) { return noisy[static_cast<size_t>(f)]; });
  const double raw = jitter(noisy, 60), fir = jitter(r.fir, 60), kalman = jitter(r.kalman, 60);
  EXPECT_LT(fir, raw / 5.0);
  EXPECT_LT(fir, 1.2 * kalman);
  EXPECT_LT(rms_error(r.fir, truth, 60), 0.8 * rms_error(noisy, truth, 60));
}

// A 10 cm step (no noise) is followed within two frames: the Kalman filter sees the sudden move,
// the window restarts there.
TEST(FirSmoother, FollowsASuddenMove) {
  const Outputs r = run("pelvis", 120.0, 120, [](int f) { return Vec3(f >= 60 ? 0.1 : 0.0, 1.0, 0.0); });
  EXPECT_NEAR(r.fir[59].x(), 0.0, 1e-12);
  EXPECT_GT(r.fir[61].x(), 0.09);
  EXPECT_NEAR(r.fir[119].x(), 0.1, 1e-3);
}

// Without a nominal frame time there is nothing to design for: the Kalman filter's output, bit for
// bit. Leg and foot points keep it too (legs_by_kalman: the foot lock was tuned on it).
TEST(FirSmoother, KalmanOutputWithoutAFrameTimeAndOnLegs) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 0.01);
  std::vector<Vec3> noisy;
  for (int f = 0; f < 300; ++f) noisy.emplace_back(n(rng), 1.0 + n(rng), n(rng));
  auto at = [&](int f) { return noisy[static_cast<size_t>(f)]; };
  const Outputs untimed = run("left_wrist", 120.0, 300, at, 0.0);
  const Outputs knee = run("left_knee", 120.0, 300, at);
  const Outputs wrist = run("left_wrist", 120.0, 300, at);
  int differ = 0;
  for (size_t f = 0; f < noisy.size(); ++f) {
    EXPECT_EQ(untimed.fir[f], untimed.kalman[f]) << f;
    EXPECT_EQ(knee.fir[f], knee.kalman[f]) << f;
    differ += wrist.fir[f] != wrist.kalman[f];
  }
  EXPECT_GT(differ, 250);
}

// Unconfident samples do not count (the window renormalises over the rest), a long gap hands over
// to the Kalman filter's hold, dropped frames and pauses are handled as below.
TEST(FirSmoother, GapsAndDroppedFrames) {
  std::vector<float> conf(400, 1.0f);
  for (int f = 100; f < 104; ++f) conf[static_cast<size_t>(f)] = 0.0f;   // 4 frames: inside one window
  for (int f = 200; f < 260; ++f) conf[static_cast<size_t>(f)] = 0.0f;   // 0.5 s: longer than the window
  // Unconfident samples are garbage: they must not show.
  auto x = [&](int f) { return conf[static_cast<size_t>(f)] > 0.0f ? Vec3(0.001 * f, 1.0, 0.0) : Vec3(5.0, -3.0, 9.0); };
  const Outputs r = run("left_wrist", 120.0, 400, x, -1.0, conf);
  for (int f = 30; f < 400; ++f) {
    ASSERT_TRUE(r.fir[static_cast<size_t>(f)].allFinite()) << f;
    EXPECT_LT(std::abs(r.fir[static_cast<size_t>(f)].y() - 1.0), 0.01) << f;
  }
  for (int f = 230; f < 260; ++f) EXPECT_EQ(r.fir[static_cast<size_t>(f)], r.kalman[static_cast<size_t>(f)]) << f;

  // One dropped frame (a step of two frame times) enters the window as an unconfident sample: the
  // smoothing goes on (no frame equals the Kalman output) and a 0.5 m/s ramp stays within 3.1 mm
  // (0.65 mm before the drop; the renormalised window has a different centroid; taking the drop
  // as the next frame gave 3.8 mm; one frame of motion is 4.2 mm). A long pause (ten frame times)
  // restarts the window: the Kalman output while it refills.
  for (const double pause : {2.0, 10.0}) {
    FirSmoother fir({"left_wrist"}, 1.0 / 120.0);
    KalmanFilter kalman(std::vector<std::string>{"left_wrist"});
    double t = 0.0, worst = 0.0, before = 0.0;
    int same = 0;
    for (int f = 0; f < 200; ++f) {
      t += f == 100 ? pause / 120.0 : 1.0 / 120.0;
      const Vec3 ramp(0.5 * t, 1.0, 0.0);
      Vec3 a[1] = {ramp}, b[1] = {ramp};
      const float c[1] = {1.0f};
      fir.filter(t, a, c);
      kalman.filter(t, b, c);
      ASSERT_TRUE(a[0].allFinite());
      if (f >= 100 && f < 100 + fir.taps() - 1) same += a[0] == b[0];
      if (f >= 100) worst = std::max(worst, (a[0] - ramp).norm());
      if (f >= 60 && f < 100) before = std::max(before, (a[0] - ramp).norm());
    }
    if (pause == 2.0) {
      EXPECT_EQ(same, 0);
      std::printf("[fir] 0.5 m/s ramp, one dropped frame: largest error %.2f mm after it, %.2f mm before\n", 1e3 * worst, 1e3 * before);
      EXPECT_LT(worst, 0.0035);
      EXPECT_LT(before, 0.001);
    } else {
      EXPECT_EQ(same, fir.taps() - 1);
    }
  }

  // Unconfident samples on the positive taps must not amplify the rest through the negative ones
  // (a 0.5 m/s ramp with five samples at confidence 0.19 went 5 m astray with a coverage-only guard).
  {
    FirSmoother fir({"left_wrist"}, 1.0 / 120.0);
    std::mt19937 rng(6);
    std::normal_distribution<double> n(0.0, 0.01);
    double worst = 0.0;
    for (int f = 0; f < 400; ++f) {
      const Vec3 ramp(0.5 * f / 120.0, 1.0, 0.0);
      Vec3 a[1] = {ramp + Vec3(n(rng), n(rng), n(rng))};
      const float c[1] = {f >= 200 && f < 205 ? 0.19f : 1.0f};
      fir.filter(f / 120.0, a, c);
      if (f > 60) worst = std::max(worst, (a[0] - ramp).norm());
    }
    EXPECT_LT(worst, 0.04);
  }
}

// A repeated time returns the last output (not the Kalman filter's held state); a NaN sample
// with confidence 1 is no measurement and does not end the smoothing (it used to turn the Kalman
// state into NaN for good); a stream whose confidence is uniformly low (0.3) is still smoothed by
// the FIR (the window's coverage counts confident samples, not their weight).
TEST(FirSmoother, RepeatedTimesNaNAndLowConfidence) {
  std::mt19937 rng(8);
  std::normal_distribution<double> n(0.0, 0.01);
  FirSmoother fir({"left_wrist"}, 1.0 / 120.0), dim({"left_wrist"}, 1.0 / 120.0);
  KalmanFilter kalman(std::vector<std::string>{"left_wrist"}), dim_kalman(std::vector<std::string>{"left_wrist"});
  Vec3 last = Vec3::Zero();
  int smoothed_after_nan = 0, dim_differs = 0;
  for (int f = 0; f < 300; ++f) {
    const Vec3 x(n(rng), 1.0 + n(rng), n(rng));
    Vec3 a[1] = {f == 150 ? Vec3(std::nan(""), 0.0, 0.0) : x};
    const float one[1] = {1.0f}, low[1] = {0.3f};
    Vec3 plain[1] = {a[0]};
    fir.filter(f / 120.0, a, one);
    kalman.filter(f / 120.0, plain, one);
    ASSERT_TRUE(a[0].allFinite()) << f;
    if (f > 170) smoothed_after_nan += a[0] != plain[0];  // the FIR's output, not the Kalman filter's
    if (f == 200) {
      last = a[0];
      Vec3 again[1] = {Vec3(0.5, 0.5, 0.5)};
      fir.filter(f / 120.0, again, one);
      EXPECT_EQ(again[0], last);
    }
    Vec3 d[1] = {x}, k[1] = {x};
    dim.filter(f / 120.0, d, low);
    dim_kalman.filter(f / 120.0, k, low);
    if (f > 60) dim_differs += d[0] != k[0];
  }
  EXPECT_EQ(smoothed_after_nan, 129);
  EXPECT_GT(dim_differs, 200);
}

// Faster motion, less smoothing: a hand swinging 0.3 m at 2 Hz (up to 3.8 m/s) follows the motion
// more closely with the speed-picked banks than with the slow-motion bank alone at 30 and 60 fps
// (at 120 fps the two are close). At 30 and 60 fps a causal FIR designed for mocap still lags
// this fast a motion: without the model-mismatch hand-over to the Kalman filter the RMS error was
// 21.6 and 19.5 mm against 17.3 raw; with it 17.8 mm (3 % above raw) at 30 fps and 16.6 at 60.
TEST(FirSmoother, FastMotionPicksLessSmoothing) {
  for (double FPS : {30.0, 60.0, 120.0}) {
  const int N = static_cast<int>(10 * FPS);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.01);
  std::vector<Vec3> truth, noisy;
  for (int f = 0; f < N; ++f) {
    truth.emplace_back(0.3 * std::sin(4.0 * std::numbers::pi * f / FPS), 1.0, 0.0);
    noisy.push_back(truth.back() + Vec3(n(rng), n(rng), n(rng)));
  }
  FirSmootherParams slow_only, no_mismatch;
  slow_only.speed_ref_mps = 1e6;  // m stays 1
  slow_only.mismatch_from = no_mismatch.mismatch_from = 1e12;  // never hands over
  slow_only.mismatch_to = no_mismatch.mismatch_to = 2e12;
  FirSmoother adaptive({"left_wrist"}, 1.0 / FPS), fixed({"left_wrist"}, 1.0 / FPS, {}, slow_only),
      unguarded({"left_wrist"}, 1.0 / FPS, {}, no_mismatch);
  std::vector<Vec3> a_out, f_out, u_out;
  for (int f = 0; f < N; ++f) {
    Vec3 a[1] = {noisy[static_cast<size_t>(f)]}, b[1] = {noisy[static_cast<size_t>(f)]}, u[1] = {noisy[static_cast<size_t>(f)]};
    const float c[1] = {1.0f};
    adaptive.filter(f / FPS, a, c);
    fixed.filter(f / FPS, b, c);
    unguarded.filter(f / FPS, u, c);
    a_out.push_back(a[0]);
    f_out.push_back(b[0]);
    u_out.push_back(u[0]);
  }
  const int from = static_cast<int>(FPS);
  const double adaptive_error = rms_error(a_out, truth, from), fixed_error = rms_error(f_out, truth, from),
               unguarded_error = rms_error(u_out, truth, from), raw_error = rms_error(noisy, truth, from);
  std::printf("[fir] 0.3 m sine at 2 Hz, %.0f fps: RMS error %.4f m (without the mismatch hand-over %.4f, "
              "and with bank 1 alone %.4f), raw %.4f\n",
              FPS, adaptive_error, unguarded_error, fixed_error, raw_error);
  if (FPS <= 60.0) {
    EXPECT_LT(unguarded_error, 0.9 * fixed_error) << FPS;  // the speed-picked banks
    EXPECT_LT(adaptive_error, 0.9 * unguarded_error) << FPS;  // the hand-over
  }
  EXPECT_LT(adaptive_error, (FPS < 60.0 ? 1.05 : 1.0) * raw_error) << FPS;
  }
}

TEST(FirSmoother, NeverSeenPointsAreLeftAsGiven) {
  FirSmoother fir({"left_wrist"}, 1.0 / 30.0);
  for (int f = 0; f < 40; ++f) {
    Vec3 p[1] = {Vec3(std::nan(""), 0.0, 0.0)};
    const float c[1] = {0.0f};
    fir.filter(f / 30.0, p, c);
    EXPECT_TRUE(std::isnan(p[0].x()));
  }
}

TEST(FirSmoother, ValidateNamesTheField) {
  FirSmootherParams p;
  EXPECT_TRUE(p.validate());
  p.window_s = 0.0;
  ASSERT_FALSE(p.validate());
  EXPECT_NE(p.validate().error().message.find("window_s"), std::string::npos);
  p = {};
  p.model.length_s[1] = -1.0;
  ASSERT_FALSE(p.validate());
  EXPECT_NE(p.validate().error().message.find("model"), std::string::npos);
  p = {};
  p.max_velocity_lag_frames = std::nan("");
  EXPECT_FALSE(p.validate());
  p = {};
  p.restart_residual = -1.0;
  EXPECT_FALSE(p.validate());
}

}  // namespace
}  // namespace keyrig::filter
