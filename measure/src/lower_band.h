// Private to lidcal::measure (FindLids): the lower margin placed on the lower
// lid's bright band.
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "lidcal/measure/lids.h"
#include "margin_fit.h"

namespace lidcal::measure::detail {

// What PlaceLowerMargin reads of the lids' search.
struct LowerBandSearch {
  const cv::Mat& gy;               // vertical derivative of the smoothed patch (CV_32F, y down)
  const std::vector<int>& cols;    // the sampled patch columns
  cv::Point2d origin;              // photo px of the patch's (0, 0)
  cv::Point2d c;                   // iris centre, photo px
  double r = 0;                    // iris radius, px
  double sigma = 0;                // the patch's smoothing, px
  double pupil_r = 0;              // the pupil's mask radius, px
  double inside_limbus = 0;        // px from c inside which a lower edge cuts the iris
  int max_jump = 1, suppress = 3;  // the paths' step limit and hypothesis suppression, rows
  // Per side (image left, right): the lid rises across the iris to that
  // side's canthus, off the template's arc (lids.cc); the offset is then
  // fitted on the other side only.
  std::array<bool, 2> lower_rises{false, false};
};

// The lower lid's bright band: the wet line, and often the rim, are as bright
// as the sclera, so the bright-above edge traced (`lo`) is the band's lower
// side. Where the iris lies above the lid, the band's upper side (dark iris
// above, bright band below) is the margin itself (with `allow_direct`, a
// sample inside `inside_limbus` is taken as that side); elsewhere the margin
// is the lower side moved up by the offset ScleraOffset fits where the lid
// leaves the iris (or, when too few columns allow that fit, the band's median
// width over the iris; with too few iris columns, options.lower_band_px, then
// the band's top seen over the sclera). The band's top over the iris is the
// deepest of up to options.hypotheses smooth paths through the dark-above
// edges within max(0.12 R, 2.5 σ + 2) px above the lower side whose support
// reaches options.inner_support_share of the best (the pupil's lower edge can
// be stronger, but it lies higher). With margin "lash" the band's lower side
// stays the margin everywhere. Sets *band_px to the band measured in this
// photo (NAN when none was). Returns false, changing nothing, when the points
// found inside the limbus cannot be the lid: their offset from the band's
// lower side is over 0.12 R (0.7 mm), far more than a wet line's width, so
// they were the limbus's own blur over sclera that shows below the iris.
bool PlaceLowerMargin(const LowerBandSearch& search, const LidOptions& options, bool allow_direct,
                      Trace* lo, double* band_px);

}  // namespace lidcal::measure::detail
