// Private to lidcal::measure (MeasureSession): a one-eye close-up's lids read
// again on the photo mirrored left to right and on a copy reduced
// kCloseUpReadingScale times, the eye found anew in each, and every contour
// point, tip and pupil-line point taken as the median of the three readings;
// their spread counts in the lid's confidence.
#pragma once

#include <functional>

#include <opencv2/core.hpp>

#include "lidcal/measure/measure.h"

namespace lidcal::measure::detail {

// The reduced copy's scale.
inline constexpr double kCloseUpReadingScale = 0.8;

// `measure_once` measures a photo alone (as MeasureSession does, without these
// readings). `m` is its result on `grey`; its found eyes' lids become the
// median of its own reading and the two others', and each lid's confidence
// counts how far the readings disagree (LidQuality::readings_spread_r). The
// iris, the other quality figures and the reasons stay the photo's own
// reading's.
void MedianOfCloseUpReadings(const cv::Mat& grey,
                             const std::function<PhotoMeasurement(const cv::Mat&)>& measure_once,
                             PhotoMeasurement* m);

}  // namespace lidcal::measure::detail
