// Shared by the tests of the measure stage's private lid rules: the vertical
// gradient of a drawn eye as FindLids takes it.
#pragma once

#include <opencv2/imgproc.hpp>

namespace lidcal::testing {

// The y-gradient: intensity per px, y down (a 3x3 Sobel scaled by 1/8).
inline cv::Mat Gy(const cv::Mat& img) {
  cv::Mat gy;
  cv::Sobel(img, gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  return gy;
}

}  // namespace lidcal::testing
