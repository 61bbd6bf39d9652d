#include "keyrig/filter/fir_design.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

namespace keyrig::filter {
namespace {

double noise_gain(const std::vector<double>& h) { return std::inner_product(h.begin(), h.end(), h.begin(), 0.0); }

TEST(FirDesign, MocapModelIsAStructureFunction) {
  const MotionModel m = MotionModel::mocap();
  EXPECT_EQ(m.structure(0.0), 0.0);
  EXPECT_DOUBLE_EQ(m.structure(-0.3), m.structure(0.3));
  double last = 0.0;
  for (double tau = 1.0 / 240.0; tau < 2.0; tau *= 1.5) {
    EXPECT_GT(m.structure(tau), last) << tau;
    last = m.structure(tau);
  }
  // Orders of magnitude of body motion: a body point moves about 1.5 cm in 1/120 s and 1 m in 1 s
  // (D(τ) is the mean square distance).
  EXPECT_NEAR(std::sqrt(m.structure(1.0 / 120.0)), 0.0146, 0.002);
  EXPECT_NEAR(std::sqrt(m.structure(1.0)), 1.0, 0.05);
}

// A valid model gives a well-posed design at every rate. (A log-log interpolated table of the
// same structure function does not: at 30 fps it gave taps of +1.7 and −1.2.)
TEST(FirDesign, TapsSumToOneAndStayBoundedAtEveryRate) {
  for (double fps : {10.0, 24.0, 25.0, 30.0, 50.0, 60.0, 90.0, 120.0, 240.0}) {
    const int taps = std::max(8, static_cast<int>(std::lround(0.15 * fps)));
    const std::vector<double> h = design_smoothing_fir(MotionModel::mocap(), fps, 0.01, taps, fps / 15.0);
    ASSERT_EQ(h.size(), static_cast<size_t>(taps));
    EXPECT_NEAR(std::accumulate(h.begin(), h.end(), 0.0), 1.0, 1e-12) << fps;
    for (double v : h) EXPECT_LT(std::abs(v), 1.0) << fps;
    EXPECT_LT(noise_gain(h), 0.75) << fps;  // it smooths (less at low rates, where samples are far apart)
    if (fps >= 60.0) {
      EXPECT_LT(noise_gain(h), 0.45) << fps;
    }
  }
}

TEST(FirDesign, MoreNoiseSmoothsMoreAndFasterMotionLess) {
  const MotionModel m = MotionModel::mocap();
  const std::vector<double> base = design_smoothing_fir(m, 120.0, 0.01, 18, 4.0);
  const std::vector<double> noisier = design_smoothing_fir(m, 120.0, 0.03, 18, 4.0);
  const std::vector<double> faster = design_smoothing_fir(m, 120.0, 0.01, 18, 4.0, 16.0);
  EXPECT_LT(noise_gain(noisier), noise_gain(base));
  EXPECT_GT(noise_gain(faster), noise_gain(base));
  EXPECT_GT(faster[0], base[0]);  // weight moves to the newest samples
  // With little noise the best estimate of x(t) is nearly the sample itself.
  const std::vector<double> exact = design_smoothing_fir(m, 120.0, 1e-4, 18, 0.0);
  EXPECT_GT(exact[0], 0.8);
}

TEST(FirDesign, VelocityLagOfADelayIsTheDelay) {
  const MotionModel m = MotionModel::mocap();
  EXPECT_NEAR(velocity_lag_frames(m, 120.0, std::vector<double>{1.0}), 0.0, 1e-9);
  EXPECT_NEAR(velocity_lag_frames(m, 120.0, std::vector<double>{0.0, 1.0}), 1.0, 1e-9);
  EXPECT_NEAR(velocity_lag_frames(m, 30.0, std::vector<double>{0.0, 0.0, 1.0}), 2.0, 1e-9);
  // Half of the sample and half of the one before: half a frame.
  EXPECT_NEAR(velocity_lag_frames(m, 120.0, std::vector<double>{0.5, 0.5}), 0.5, 0.05);
  // More jitter weight, more smoothing, more lag.
  const double light = velocity_lag_frames(m, 120.0, design_smoothing_fir(m, 120.0, 0.01, 18, 0.5));
  const double heavy = velocity_lag_frames(m, 120.0, design_smoothing_fir(m, 120.0, 0.01, 18, 8.0));
  EXPECT_GT(light, 0.0);
  EXPECT_GT(heavy, light);
}

}  // namespace
}  // namespace keyrig::filter
