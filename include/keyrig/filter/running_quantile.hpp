// keyrig/filter/running_quantile.hpp — the exact q-quantile of the values seen so far, updated one
// value at a time (causal calibration for stream mode: bone lengths, floor heights, root scale).
//
// The quantile is the element at index floor(q·(n − 1)) of the sorted values (what
// std::nth_element gives offline), kept with two heaps: O(log n) per value. Unit-free.
#pragma once

#include <functional>
#include <queue>
#include <vector>

namespace keyrig::filter {

class RunningQuantile {
 public:
  // `q` in [0, 1] (clamped).
  explicit RunningQuantile(double q);
  // Adds a value; non-finite values are ignored. Allocates as the heaps grow.
  void add(double value);
  // The current quantile; NaN before the first value.
  double value() const;
  long count() const { return static_cast<long>(lower_.size() + upper_.size()); }

 private:
  double q_;
  std::priority_queue<double> lower_;                                       // the smallest values
  std::priority_queue<double, std::vector<double>, std::greater<>> upper_;  // the rest
};

}  // namespace keyrig::filter
