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

}  // namespace
}  // namespace keyrig::filter
