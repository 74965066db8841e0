// Private to lidcal::measure: pixel positions between an image and a copy of
// it resampled by a factor (cv::resize's convention: pixel centres at
// integers, the copy's pixel edges at the original's scaled).
#pragma once

#include <opencv2/core.hpp>

#include "lidcal/measure/iris.h"

namespace lidcal::measure::detail {

// A position in the original, in a copy resampled `f` times.
inline cv::Point2d Rescale(const cv::Point2d& p, double f) {
  return (p + cv::Point2d(0.5, 0.5)) * f - cv::Point2d(0.5, 0.5);
}

// A position in a copy resampled `f` times, back in the original.
inline cv::Point2d Unscale(const cv::Point2d& p, double f) {
  return (p + cv::Point2d(0.5, 0.5)) / f - cv::Point2d(0.5, 0.5);
}

// `iris` in another image: its centres and limbus points through `point`,
// its radii through `length` (a resampled copy and back, MeasureEye's work
// copy, RecheckLids' reduced one).
template <typename PointMap, typename LengthMap>
IrisResult MappedIris(IrisResult iris, PointMap point, LengthMap length) {
  iris.center_px = point(iris.center_px);
  iris.radius_px = length(iris.radius_px);
  iris.pupil_center_px = point(iris.pupil_center_px);
  iris.pupil_radius_px = length(iris.pupil_radius_px);
  for (cv::Point2d& p : iris.limbus_px) p = point(p);
  return iris;
}

}  // namespace lidcal::measure::detail
