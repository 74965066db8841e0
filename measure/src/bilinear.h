// Private to lidcal::measure: the bilinear sample the iris and limbus readers share.
#pragma once

#include <cmath>

#include <opencv2/core.hpp>

namespace lidcal::measure::detail {

// Bilinear sample of a CV_32F image at (x, y), pixel centres on integers; NAN
// off it.
inline float Bilinear(const cv::Mat& img, double x, double y) {
  if (x < 0 || y < 0 || x > img.cols - 1.001 || y > img.rows - 1.001) return NAN;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y0 + 1);
  return (r0[x0] * (1 - fx) + r0[x0 + 1] * fx) * (1 - fy) +
         (r1[x0] * (1 - fx) + r1[x0 + 1] * fx) * fy;
}

}  // namespace lidcal::measure::detail
