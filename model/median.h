// Medians: the robust centre and spread of a handful of values (a stop's frames, a
// benchmark's repetitions).
//
// Pure; safe from any thread.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace luxpose {

// The middle value, or the mean of the two middle ones; `v` must not be empty.
inline double Median(std::vector<double> v) {
  size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  double hi = v[mid];
  if (v.size() % 2 == 1) return hi;
  return (*std::max_element(v.begin(), v.begin() + mid) + hi) / 2;
}

// The median of |x - median| over `v`.
inline double MedianAbsoluteDeviation(const std::vector<double>& v, double median) {
  std::vector<double> d;
  d.reserve(v.size());
  for (double x : v) d.push_back(std::abs(x - median));
  return Median(std::move(d));
}

}  // namespace luxpose
