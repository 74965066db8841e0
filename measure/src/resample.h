// Private to lidcal::measure: pixel positions between an image and a copy of
// it resampled by a factor (cv::resize's convention: pixel centres at
// integers, the copy's pixel edges at the original's scaled).
#pragma once

#include <opencv2/core.hpp>

namespace lidcal::measure::detail {

// A position in the original, in a copy resampled `f` times.
inline cv::Point2d Rescale(const cv::Point2d& p, double f) {
  return (p + cv::Point2d(0.5, 0.5)) * f - cv::Point2d(0.5, 0.5);
}

// A position in a copy resampled `f` times, back in the original.
inline cv::Point2d Unscale(const cv::Point2d& p, double f) {
  return (p + cv::Point2d(0.5, 0.5)) / f - cv::Point2d(0.5, 0.5);
}

}  // namespace lidcal::measure::detail
