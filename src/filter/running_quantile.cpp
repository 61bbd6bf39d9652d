#include "keyrig/filter/running_quantile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace keyrig::filter {

RunningQuantile::RunningQuantile(double q) : q_(std::clamp(q, 0.0, 1.0)) {}

void RunningQuantile::add(double value) {
  if (!std::isfinite(value)) return;
  if (!lower_.empty() && value <= lower_.top()) {
    lower_.push(value);
  } else {
    upper_.push(value);
  }
  // lower_ holds exactly floor(q·(n − 1)) + 1 values: its top is the quantile.
  const size_t n = lower_.size() + upper_.size();
  const auto want = static_cast<size_t>(std::floor(q_ * static_cast<double>(n - 1))) + 1;
  while (lower_.size() > want) {
    upper_.push(lower_.top());
    lower_.pop();
  }
  while (lower_.size() < want) {
    lower_.push(upper_.top());
    upper_.pop();
  }
}

double RunningQuantile::value() const {
  return lower_.empty() ? std::numeric_limits<double>::quiet_NaN() : lower_.top();
}

}  // namespace keyrig::filter
