// Private to lidcal::measure (FindLids): whether the lids found fit an open
// eye around the iris found.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "lidcal/measure/lids.h"

namespace lidcal::measure::detail {

// The lids found (`out`, on the iris of centre `c` and radius `r` px in the
// 8-bit `grey` photo, smoothed by `sigma` px for the lids' evidence) held
// against an open eye's limits: an upper lid more than max_upper_above_r iris
// radii above the iris centre (retracted_upper_above_r where sclera shows
// between it and the limbus), a fissure taller than max_fissure_r
// (retracted_fissure_r), an upper lid below the iris centre. Beyond them a lid
// is kept but doubted (LidMargin::doubt says why, LidQuality::plausibility
// falls): on a small or blurred real eye the iris found is often too small,
// and the lids right. Returns the reason when the fissure is negative (the
// lids found cross, so one is wrong) or under min_fissure_r (the eye closed):
// the caller fails both lids. Else empty.
std::string DoubtBeyondAnOpenEye(const cv::Mat& grey, cv::Point2d c, double r, double sigma,
                                 const LidOptions& options, EyeLids* out);

}  // namespace lidcal::measure::detail
