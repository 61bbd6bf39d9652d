// keyrig/filter/running_quantile.hpp — the q-quantile of the values seen so far, updated one value
// at a time (causal calibration for stream mode: bone lengths, floor heights, root scale).
//
// Below `capacity` values it is exact: the element at index floor(q·(n − 1)) of the sorted values
// (what std::nth_element gives offline), kept with two heaps, O(log n) per value. With a capacity,
// memory is bounded and old values are forgotten: whenever the values fill it, they are thinned to
// every other one in sorted order (capacity / 2 values with the same distribution), so each value
// then counts half as much as the ones added after it. A quantile over a live stream thus follows a
// change (another floor, another person) after a fraction of `capacity` new values instead of that
// fraction of everything seen since the start, and holds at most `capacity` values however long the
// stream runs. Unit-free.
#pragma once

#include <cstddef>
#include <vector>

namespace keyrig::filter {

class RunningQuantile {
 public:
  // `q` in [0, 1] (clamped). `capacity` 0: unbounded and exact; otherwise at least 4 (raised).
  explicit RunningQuantile(double q, std::size_t capacity = 0);
  // Adds a value; non-finite values are ignored. Allocates as the heaps grow (with a capacity,
  // until they have held `capacity` values; their storage is then reused).
  void add(double value);
  // The current quantile; NaN before the first value.
  double value() const;
  // Values held (≤ capacity when there is one).
  long count() const { return static_cast<long>(lower_.size() + upper_.size()); }

 private:
  void rebalance();
  void thin();

  double q_;
  std::size_t capacity_;
  bool thin_odd_ = false;      // which half a thinning keeps; alternates, so no side is favoured
  std::vector<double> lower_;  // max-heap: the smallest values; its top is the quantile
  std::vector<double> upper_;  // min-heap: the rest
};

}  // namespace keyrig::filter
