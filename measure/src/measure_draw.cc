// lidcal::measure: the overlay of what a photo's measurement found
// (DrawMeasurement).
#include "lidcal/measure/measure.h"

#include <algorithm>
#include <string>

#include <opencv2/imgproc.hpp>

namespace lidcal::measure {

cv::Mat DrawMeasurement(const cv::Mat& bgr, const PhotoMeasurement& m) {
  cv::Mat out = bgr.clone();
  const int t = std::max(1, std::min(out.cols, out.rows) / 500);
  const double font = std::max(0.3, std::min(out.cols, out.rows) / 1500.0);
  const int sh = 4;  // sub-pixel drawing: 1/16 px
  const auto P = [](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x) * 16)),
                     static_cast<int>(std::lround((p.y) * 16)));
  };
  for (const EyeMeasurement& eye : m.eyes) {
    if (eye.roi.area() > 0) cv::rectangle(out, eye.roi, {128, 128, 128}, t);
    if (!eye.found) {
      cv::putText(out, eye.reason.substr(0, 60),
                  eye.roi.tl() + cv::Point(4, static_cast<int>(30 * font)),
                  cv::FONT_HERSHEY_SIMPLEX, font, {0, 0, 255}, 1);
      continue;
    }
    cv::circle(out, P(eye.iris.center_px), static_cast<int>(eye.iris.radius_px * 16), {255, 128, 0},
               t, cv::LINE_AA, sh);
    if (eye.iris.pupil_found)
      cv::circle(out, P(eye.iris.pupil_center_px), static_cast<int>(eye.iris.pupil_radius_px * 16),
                 {255, 128, 0}, t, cv::LINE_AA, sh);
    cv::drawMarker(out, cv::Point(eye.iris.pupil_center_px), {255, 128, 0}, cv::MARKER_CROSS, 6 * t,
                   t);
    int row = 0;
    for (const LidMargin* lm : {&eye.lids.upper, &eye.lids.lower}) {
      const cv::Scalar colour =
          lm == &eye.lids.upper ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 220, 220);
      std::vector<cv::Point> poly;
      for (const cv::Point2d& p : lm->contour_px) poly.push_back(P(p));
      if (poly.size() > 1) cv::polylines(out, poly, false, colour, t, cv::LINE_AA, sh);
      if (lm->found) {
        cv::drawMarker(out, cv::Point(lm->tip_px), {0, 0, 255}, cv::MARKER_TILTED_CROSS, 10 * t, t);
        cv::drawMarker(out, cv::Point(lm->pupil_line_px), {255, 255, 255}, cv::MARKER_DIAMOND,
                       6 * t, t);
      } else {
        cv::putText(out, lm->reason.substr(0, 60),
                    eye.roi.tl() + cv::Point(4, static_cast<int>(30 * font * (row + 1))),
                    cv::FONT_HERSHEY_SIMPLEX, font, {0, 0, 255}, 1);
      }
      ++row;
    }
    if (eye.lids.upper.found && eye.lids.lower.found) {
      for (const cv::Point2d& c : {eye.medial_canthus_px, eye.lateral_canthus_px})
        cv::drawMarker(out, cv::Point(c), {255, 0, 255}, cv::MARKER_SQUARE, 6 * t, t);
    }
  }
  return out;
}

}  // namespace lidcal::measure
