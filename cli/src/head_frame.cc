#include "head_frame.h"

#include <cmath>
#include <optional>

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
    if (!right || !left) return f;
    const auto r = PointOf(*right, "pupil_px"), l = PointOf(*left, "pupil_px");
    if (!r || !l) return f;
    const cv::Point2d d = plane.FromPx(*l) - plane.FromPx(*r);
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
