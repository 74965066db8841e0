// Private to lidcal::measure: one eye's iris and lids measured in its ROI,
// which MeasurePhoto and MeasureSession (measuring an eye again with another
// photo's band) share.
#pragma once

#include <opencv2/core.hpp>

#include "lidcal/measure/measure.h"

namespace lidcal::measure::detail {

// The size an eye's iris is expected at, px (MeasureEye): a close-up's as the
// locator found it, with its centre and share of rays, or the other eye's.
struct IrisHint {
  double radius_px = 0;
  bool has_center = false;
  cv::Point2d center_px;
  double confidence = 0;
};

// Iris and lids of one eye in its ROI. An eye whose ROI is narrower than
// options.min_eye_width_px is measured on an upsampled (bicubic) copy of the
// region around it, so that the finders' pixel-sized limits (1 px smoothing,
// 2 px peak search, a few columns per tip fit) stay small against the eye;
// one wider than options.max_eye_width_px on a reduced (area-averaged) copy,
// at the scale the finders were validated at. Every result is mapped back to
// photo pixels. `hint_in` (or null) is the iris's
// expected size: a close-up's as the locator found it (with its centre and
// share of rays, EyeLocation::close_up_*), or the other eye's.
void MeasureEye(const cv::Mat& grey, size_t e, const MeasureOptions& options, BandHint band_hint,
                EyeMeasurement* eye, const IrisHint* hint_in = nullptr);

// The lids of an eye MeasureEye found, traced again with `options` (a close-up
// in the frame of its head's roll, MeasureSession): the eye's ROI, work copy
// and iris stay as they were, only the lids and canthi are new. An eye not
// found is left as it is.
void RemeasureLids(const cv::Mat& grey, size_t e, const MeasureOptions& options, BandHint band_hint,
                   EyeMeasurement* eye);

// A close-up of one eye (MeasurePhoto's reading with side_source set) whose
// lids are traced again with `options`, its eye named as before.
void RemeasureCloseUp(const cv::Mat& grey, const MeasureOptions& options, PhotoMeasurement* m);

}  // namespace lidcal::measure::detail
