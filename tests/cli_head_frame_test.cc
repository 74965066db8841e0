// The head's frame the commands that compare with measure's displacements
// (validate, report) read from measurements.json: the pupils' line in a
// rolled two-eye session, the line at head_roll_deg through the pupil in a
// rolled one-eye close-up (as measure turns its displacements), the plane's
// own axes when level.
#include <cmath>

#include <gtest/gtest.h>

#include "head_frame.h"

namespace lidcal::cli {
namespace {

// A plane of 0.05 mm per px, y up.
calib::PlaneMm ScalePlane() {
  return calib::PlaneMm(cv::Matx33d(0.05, 0, 0, 0, 0.05, 0, 0, 0, 1), cv::Point2d(200, 150));
}

Json Measurements(double roll_deg, bool both_eyes) {
  Json right = {{"pupil_px", {100.0, 120.0}}, {"iris_radius_px", 40.0}};
  // The left pupil on the line at roll_deg (y down) from the right one.
  const double t = roll_deg * CV_PI / 180;
  Json left = both_eyes ? Json{{"pupil_px", {100.0 + 300 * std::cos(t), 120.0 + 300 * std::sin(t)}},
                               {"iris_radius_px", 40.0}}
                        : Json{{"pupil_px", nullptr}, {"reason", "not in the photo"}};
  return {{"head_roll_deg", roll_deg},
          {"images", {{{"gaze_deg", 0.0}, {"eyes", {{"right", right}, {"left", left}}}}}}};
}

TEST(HeadFrame, FollowsTheRollInATwoEyeSessionAndInAOneEyeCloseUp) {
  const calib::PlaneMm plane = ScalePlane();
  for (bool both : {true, false}) {
    SCOPED_TRACE(both);
    // The photo's y is down, the plane's up: a roll of -15° in the photo
    // turns the head's x axis 15° counter-clockwise on the plane.
    const HeadFrame f = HeadFrameOf(Measurements(-15, both), plane);
    EXPECT_NEAR(f.cos_roll, std::cos(15 * CV_PI / 180), 1e-9);
    EXPECT_NEAR(f.sin_roll, std::sin(15 * CV_PI / 180), 1e-9);
    // The head's x axis maps onto that line and back.
    const cv::Point2d x = f.ToPlane({1, 0});
    EXPECT_NEAR(std::atan2(x.y, x.x) * 180 / CV_PI, 15, 1e-9);
    const cv::Point2d back = f.ToHead(x);
    EXPECT_NEAR(back.x, 1, 1e-12);
    EXPECT_NEAR(back.y, 0, 1e-12);
    // Level: the plane's own axes.
    const HeadFrame level = HeadFrameOf(Measurements(0, both), plane);
    EXPECT_EQ(level.cos_roll, 1);
    EXPECT_EQ(level.sin_roll, 0);
  }
}

}  // namespace
}  // namespace lidcal::cli
