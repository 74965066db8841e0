// Private to lidcal::measure: the median the lid finders share.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace lidcal::measure::detail {

// The upper median (element n/2 in order); NAN for no values.
inline double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The median proper: the mean of the middle two for an even count; NAN for
// no values.
inline double MiddleMedian(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace lidcal::measure::detail
