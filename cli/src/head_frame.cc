#include "head_frame.h"

#include <cmath>
#include <optional>

namespace lidcal::cli {
namespace {

std::optional<cv::Point2d> Pt(const Json& object, const char* key) {
  if (!object.is_object() || !object.contains(key)) return std::nullopt;
  const Json& j = object[key];
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number()) return std::nullopt;
  return cv::Point2d(j[0].get<double>(), j[1].get<double>());
}

const Json& Eye(const Json& image, const char* side) {
  static const Json kNull;
  if (!image.is_object() || !image.contains("eyes") || !image["eyes"].is_object() ||
      !image["eyes"].contains(side))
    return kNull;
  return image["eyes"][side];
}

}  // namespace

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
    const auto r = Pt(Eye(im, "right"), "pupil_px"), l = Pt(Eye(im, "left"), "pupil_px");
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
  return Pt(image, "head_shift_px").value_or(cv::Point2d(0, 0));
}

}  // namespace lidcal::cli
