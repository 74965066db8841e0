// Private to lidcal::measure: the reported lid contour, smoothed as a lid is.
//
// The traced margin is one row per sampled column, each the edge peak nearest
// a Viterbi path. Where the edge is steep or faint the path moves in steps of
// whole rows, and single columns are pulled to a lash or a highlight. A lid
// is smooth at a fraction of the iris's size, so a locally weighted quadratic
// (LOWESS, Cleveland 1979) replaces each row: tricube weights over ±half_width
// px of the point's column, then twice more with bisquare weights on the
// residuals (zero beyond 6 times their median absolute value). A quadratic
// lid is returned unchanged; steps are levelled and outliers dropped from the
// fit. On the clinical left eyes this brought the lower lid's median from
// 4.40 to 3.52 px and the upper's from 6.18 to 5.86 px (README, "Measure").
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace lidcal::measure::detail {

// The columns within this many iris radii of the iris centre's: the lid over
// the iris and the fissure's middle, where the tip and the pupil line lie.
// Two contours of one lid are compared there (RecheckLids,
// MedianOfCloseUpReadings).
inline constexpr double kCompareR = 1.2;

// Points ordered by x (image left to right). A point with fewer than 5
// neighbours in reach keeps its row. half_width_px ≤ 0 leaves the contour as
// it is.
void SmoothContour(std::vector<cv::Point2d>* contour, double half_width_px);

// The contour's height at column x, by linear interpolation between its
// points (image left to right); NAN outside it.
double HeightAt(const std::vector<cv::Point2d>& contour, double x);

}  // namespace lidcal::measure::detail
