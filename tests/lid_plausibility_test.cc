// The measure stage's private rules for lids found beyond an open eye's
// limits (lid_plausibility.h): which fail the eye, and with what reason.
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "lid_plausibility.h"

namespace lidcal::measure::detail {
namespace {

const cv::Point2d kCentre(200, 150);
constexpr double kRadius = 40;

// Both lids found at the pupil line, at rows upper_y and lower_y, on a flat
// grey photo (no sclera shows anywhere).
EyeLids LidsAt(double upper_y, double lower_y) {
  EyeLids lids;
  lids.upper.found = lids.lower.found = true;
  lids.upper.pupil_line_px = {kCentre.x, upper_y};
  lids.lower.pupil_line_px = {kCentre.x, lower_y};
  return lids;
}

std::string Reason(EyeLids* lids) {
  const cv::Mat grey(300, 400, CV_32F, cv::Scalar(120));
  return DoubtBeyondAnOpenEye(grey, kCentre, kRadius, 1.0, LidOptions{}, lids);
}

TEST(DoubtBeyondAnOpenEye, LidsThatCrossAreReportedAsCrossingNotAsAClosedEye) {
  EyeLids lids = LidsAt(160, 140);  // the upper 20 px below the lower
  const std::string reason = Reason(&lids);
  EXPECT_NE(reason.find("the lids found cross"), std::string::npos) << reason;
  EXPECT_NE(reason.find("20.0 px"), std::string::npos) << reason;
}

TEST(DoubtBeyondAnOpenEye, AShortFissureIsAClosedEye) {
  EyeLids lids = LidsAt(150, 155);  // 5 px = 0.125 R, under min_fissure_r
  const std::string reason = Reason(&lids);
  EXPECT_NE(reason.find("eye closed or nearly closed"), std::string::npos) << reason;
}

TEST(DoubtBeyondAnOpenEye, AnOpenEyePasses) {
  EyeLids lids = LidsAt(120, 180);  // 1.5 R tall, both lids on the limbus
  EXPECT_EQ(Reason(&lids), "");
}

}  // namespace
}  // namespace lidcal::measure::detail
