#include "keyrig/filter/running_quantile.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace keyrig::filter {

RunningQuantile::RunningQuantile(double q, std::size_t capacity)
    : q_(std::clamp(q, 0.0, 1.0)), capacity_(capacity == 0 ? 0 : std::max<std::size_t>(capacity, 4)) {}

void RunningQuantile::add(double value) {
  if (!std::isfinite(value)) return;
  if (!lower_.empty() && value <= lower_.front()) {
    lower_.push_back(value);
    std::push_heap(lower_.begin(), lower_.end());
  } else {
    upper_.push_back(value);
    std::push_heap(upper_.begin(), upper_.end(), std::greater<>());
  }
  rebalance();
  if (capacity_ != 0 && lower_.size() + upper_.size() >= capacity_) thin();
}

// lower_ holds exactly floor(q·(n − 1)) + 1 values: its top is the quantile.
void RunningQuantile::rebalance() {
  const std::size_t n = lower_.size() + upper_.size();
  if (n == 0) return;
  const auto want = static_cast<std::size_t>(std::floor(q_ * static_cast<double>(n - 1))) + 1;
  while (lower_.size() > want) {
    std::pop_heap(lower_.begin(), lower_.end());
    upper_.push_back(lower_.back());
    lower_.pop_back();
    std::push_heap(upper_.begin(), upper_.end(), std::greater<>());
  }
  while (lower_.size() < want) {
    std::pop_heap(upper_.begin(), upper_.end(), std::greater<>());
    lower_.push_back(upper_.back());
    upper_.pop_back();
    std::push_heap(lower_.begin(), lower_.end());
  }
}

// Every value of lower_ is ≤ every value of upper_, so lower_ sorted followed by upper_ sorted is
// all values in order; every other one of that sequence is kept, in place, and the heaps rebuilt.
void RunningQuantile::thin() {
  std::sort(lower_.begin(), lower_.end());
  std::sort(upper_.begin(), upper_.end());
  const std::size_t nl = lower_.size(), n = nl + upper_.size();
  std::size_t kept_lower = 0, kept_upper = 0;
  for (std::size_t i = thin_odd_ ? 1 : 0; i < n; i += 2) {
    // Writes never overtake reads: the k-th kept value of a vector comes from index ≥ k.
    if (i < nl) lower_[kept_lower++] = lower_[i];
    else upper_[kept_upper++] = upper_[i - nl];
  }
  lower_.resize(kept_lower);
  upper_.resize(kept_upper);
  thin_odd_ = !thin_odd_;
  std::make_heap(lower_.begin(), lower_.end());
  std::make_heap(upper_.begin(), upper_.end(), std::greater<>());
  rebalance();
}

double RunningQuantile::value() const {
  return lower_.empty() ? std::numeric_limits<double>::quiet_NaN() : lower_.front();
}

}  // namespace keyrig::filter
