// Private to lidcal::measure: where the lids cut the iris's outline.
//
// Around the limbus circle found by FindIris, the outline is seen where sclera
// lies outside it (bright outside, dark inside) and hidden where a lid covers
// it. Walking from the iris's side (3 or 9 o'clock, where the sclera shows in
// an open eye) toward its top or bottom, the first angle at which the contrast
// across the circle falls to half its value at the side, and stays under it
// for 10°, is where that lid crosses the limbus. Clinical graders mark these
// points (the margin's crossings of the limbus); the lid's contour must pass
// through them.
#pragma once

#include <array>

#include <opencv2/core.hpp>

namespace lidcal::measure::detail {

struct LimbusCrossings {
  // Index: 0 upper lid, image left; 1 upper, image right; 2 lower, image left;
  // 3 lower, image right. Coordinates are those of the patch given.
  std::array<bool, 4> found{};
  std::array<cv::Point2d, 4> px{};
};

// `smoothed` is a CV_32F patch of the photo; `center` the iris centre in its
// coordinates and `radius` the iris radius, px. A crossing is not found when
// the side's own contrast is too weak to compare with (no sclera beside the
// iris), when the outline stays seen all the way to the top or bottom (the lid
// clears the iris), or when the circle leaves the patch.
LimbusCrossings FindLimbusCrossings(const cv::Mat& smoothed, cv::Point2d center, double radius);

}  // namespace lidcal::measure::detail
