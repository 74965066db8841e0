// Private to lidcal::measure (MeasureEye): the lids found again on a reduced
// copy of the eye, and how far each found lid's contour moves there.
#pragma once

#include <opencv2/core.hpp>

#include "lidcal/measure/iris.h"
#include "lidcal/measure/lids.h"

namespace lidcal::measure::detail {

// Finds the lids of `iris` in `grey` (the image FindLids ran on, with the
// same `options`) again on a copy of the search's region reduced `max_scale`
// times (area-averaged; more, to an iris radius of 100 px, on a larger iris),
// and sets each lid of `lids` that was found there too
// its quality.rescale_shift_r: the median vertical distance, in iris radii,
// between its contour and the one found again (mapped back), over the
// contour's points within 1.2 radii of the iris centre's column. A lid not
// found again, or with no such points, keeps rescale_shift_r at -1: that is
// no evidence either way.
void RecheckLids(const cv::Mat& grey, const IrisResult& iris, const LidOptions& options,
                 double max_scale, EyeLids* lids);

}  // namespace lidcal::measure::detail
