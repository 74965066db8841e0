// Private to lidcal::measure: where the lids cut the iris's outline.
//
// Around the limbus circle found by FindIris, the outline is seen where sclera
// lies outside it (bright outside, dark inside) and hidden where a lid covers
// it. Walking from the iris's side (3 or 9 o'clock, where the sclera shows in
// an open eye) toward its top, the first angle at which the contrast across
// the circle falls to half its value at the side, and stays under it for 3°
// more (longer than a hanging lash, shorter than the lash line), is where the
// upper lid crosses the limbus. Clinical graders mark these points (the
// margin's crossings of the limbus); the upper lid's contour must pass
// through them.
//
// Not for the lower lid: the wet line and the tear meniscus along it are as
// bright as the sclera, so the contrast across the circle stays up where the
// lower lid cuts the iris, and the walk ends on wherever the lower limbus
// fades (a soft or shadowed bottom edge) instead. Pinned there, the lower
// path was pulled off its margin: on the clinical left eyes the lower lid's
// median error fell from 7.6 to 5.9 px without those pins.
#pragma once

#include <array>

#include <opencv2/core.hpp>

namespace lidcal::measure::detail {

struct LimbusCrossings {
  // Index: 0 upper lid, image left; 1 upper, image right. Coordinates are
  // those of the patch given.
  std::array<bool, 2> found{};
  std::array<cv::Point2d, 2> px{};
};

// `smoothed` is a CV_32F patch of the photo; `center` the iris centre in its
// coordinates and `radius` the iris radius, px. A crossing is not found when
// the side's own contrast is too weak to compare with (no sclera beside the
// iris), when the outline stays seen all the way to the top (the lid clears
// the iris), or when the circle leaves the patch.
LimbusCrossings FindLimbusCrossings(const cv::Mat& smoothed, cv::Point2d center, double radius);

}  // namespace lidcal::measure::detail
