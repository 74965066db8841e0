// The head's frame on the board plane, as measure took it: x along the pupils'
// line in the 0° photo when the session was measured rolled
// (measurements.json "head_roll_deg" not 0; in a one-eye close-up, the line at
// head_roll_deg through its pupil), else the plane's own axes; y up.
// Displacements ([dx, dy], measurements.json) are in it.
#pragma once

#include <opencv2/core.hpp>

#include "lidcal/calib/calib.h"
#include "lidcal/core/json_io.h"

namespace lidcal::cli {

struct HeadFrame {
  double cos_roll = 1, sin_roll = 0;
  // Head-frame mm to board-plane mm, and back.
  cv::Point2d ToPlane(const cv::Point2d& head) const {
    return {cos_roll * head.x - sin_roll * head.y, sin_roll * head.x + cos_roll * head.y};
  }
  cv::Point2d ToHead(const cv::Point2d& plane) const {
    return {cos_roll * plane.x + sin_roll * plane.y, -sin_roll * plane.x + cos_roll * plane.y};
  }
};

// From measurements.json: its head_roll_deg and the 0° photo's pupils.
HeadFrame HeadFrameOf(const Json& measurements, const calib::PlaneMm& plane);

// images[i].head_shift_px of measurements.json, (0, 0) when absent: the
// head's shift in that photo from the 0° photo, px (px_i = px_0 + shift).
cv::Point2d HeadShiftPx(const Json& image);

}  // namespace lidcal::cli
