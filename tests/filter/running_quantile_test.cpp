#include "keyrig/filter/running_quantile.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace keyrig::filter {
namespace {

// After every value, the running quantile equals the offline one: element floor(q·(n − 1)) of
// the sorted values so far (std::nth_element), for several q, on seeded random data with ties.
TEST(RunningQuantile, MatchesNthElementOnEveryPrefix) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> d(-50, 50);
  for (double q : {0.0, 0.05, 0.5, 0.6, 1.0}) {
    RunningQuantile rq(q);
    std::vector<double> seen;
    EXPECT_TRUE(std::isnan(rq.value()));
    for (int i = 0; i < 400; ++i) {
      const double v = 0.1 * d(rng);
      rq.add(v);
      seen.push_back(v);
      std::vector<double> s = seen;
      const auto k = static_cast<size_t>(std::floor(q * static_cast<double>(s.size() - 1)));
      std::nth_element(s.begin(), s.begin() + static_cast<long>(k), s.end());
      ASSERT_EQ(rq.value(), s[k]) << "q " << q << " after " << i + 1 << " values";
    }
    EXPECT_EQ(rq.count(), 400);
  }
}

TEST(RunningQuantile, IgnoresNonFiniteValues) {
  RunningQuantile rq(0.5);
  rq.add(std::numeric_limits<double>::quiet_NaN());
  rq.add(std::numeric_limits<double>::infinity());
  EXPECT_EQ(rq.count(), 0);
  rq.add(2.0);
  EXPECT_EQ(rq.value(), 2.0);
}

// Below its capacity a bounded quantile is the exact one.
TEST(RunningQuantile, BoundedIsExactBelowItsCapacity) {
  std::mt19937 rng(5);
  std::normal_distribution<double> d(0.0, 1.0);
  RunningQuantile exact(0.1), bounded(0.1, 1000);
  for (int i = 0; i < 999; ++i) {
    const double v = d(rng);
    exact.add(v);
    bounded.add(v);
    ASSERT_EQ(bounded.value(), exact.value()) << i;
  }
}

// With a capacity the count stays bounded, the distribution is kept through the thinnings, and a
// change is followed after a fraction of the capacity: 2000 values after 20,000 at N(0, 1) move the
// 0.1 quantile to the new level (+10) with a capacity of 1000, while the exact quantile over all
// 22,000 (9% new) stays in the old distribution.
TEST(RunningQuantile, BoundedForgetsAndStaysBounded) {
  std::mt19937 rng(9);
  std::normal_distribution<double> d(0.0, 1.0);
  RunningQuantile exact(0.1), bounded(0.1, 1000), median(0.5, 1000);
  for (int i = 0; i < 20000; ++i) {
    const double v = d(rng);
    exact.add(v);
    bounded.add(v);
    median.add(v);
    ASSERT_LE(bounded.count(), 1000);
    ASSERT_GE(bounded.count(), std::min(i + 1, 500));
  }
  // N(0, 1): 0.1 quantile −1.28, median 0; thinning keeps them within sampling noise.
  EXPECT_NEAR(bounded.value(), -1.2816, 0.15);
  EXPECT_NEAR(median.value(), 0.0, 0.1);
  for (int i = 0; i < 2000; ++i) {
    const double v = 10.0 + d(rng);
    exact.add(v);
    bounded.add(v);
  }
  EXPECT_LT(exact.value(), -1.0);
  EXPECT_GT(bounded.value(), 8.0);
  EXPECT_LE(bounded.count(), 1000);
}

}  // namespace
}  // namespace keyrig::filter
