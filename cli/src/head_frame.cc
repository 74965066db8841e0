#include "head_frame.h"

#include <cmath>
#include <optional>

#include "lidcal/measure/measure.h"
#include "measurements_view.h"

namespace lidcal::cli {

HeadFrame HeadFrameOf(const Json& meas, const calib::PlaneMm& plane) {
  HeadFrame f;
  if (!meas.is_object() || !meas.contains("head_roll_deg") || !meas["head_roll_deg"].is_number() ||
      meas["head_roll_deg"].get<double>() == 0 || !meas.contains("images") ||
      !meas["images"].is_array())
    return f;
  for (const Json& im : meas["images"]) {
    if (!im.is_object() || !im.contains("gaze_deg") || !im["gaze_deg"].is_number() ||
        im["gaze_deg"].get<double>() != 0)
      continue;
    const Json* right = EyeOf(im, "right");
    const Json* left = EyeOf(im, "left");
    const std::optional<cv::Point2d> r = right ? PointOf(*right, "pupil_px") : std::nullopt;
    const std::optional<cv::Point2d> l = left ? PointOf(*left, "pupil_px") : std::nullopt;
    cv::Point2d d;
    if (r && l) {
      d = plane.FromPx(*l) - plane.FromPx(*r);
    } else {
      // A one-eye close-up (its roll read from its canthal line), as measure
      // took it.
      const Json* eye = r ? right : l ? left : nullptr;
      if (!eye || !eye->contains("iris_radius_px") || !(*eye)["iris_radius_px"].is_number())
        return f;
      d = measure::CloseUpHeadHorizontalMm(plane, r ? *r : *l,
                                           (*eye)["iris_radius_px"].get<double>(),
                                           meas["head_roll_deg"].get<double>());
    }
    const double n = std::hypot(d.x, d.y);
    if (n > 0) {
      f.cos_roll = d.x / n;
      f.sin_roll = d.y / n;
    }
    return f;
  }
  return f;
}

cv::Point2d HeadShiftPx(const Json& image) {
  return PointOf(image, "head_shift_px").value_or(cv::Point2d(0, 0));
}

}  // namespace lidcal::cli
