// The measure stage's private rules for lids found beyond an open eye's
// limits (lid_plausibility.h): which fail the eye, and with what reason.
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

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

// A wide-open eye (sclera between the upper lid and the limbus, a fissure
// 2.55 R tall) behind glasses whose reflection, a bright band, crosses the
// pupil: the pupil's darkest part stays dark, so the ring of iris is still
// brighter than the pupil and the sclera is seen. (Compared with the
// median of the centre, which the band makes as bright as the ring, the
// sclera would be missed and both lids doubted.)
TEST(DoubtBeyondAnOpenEye, AReflectionAcrossThePupilDoesNotHideTheSclera) {
  cv::Mat grey(300, 400, CV_8U, cv::Scalar(120));                         // skin
  cv::rectangle(grey, cv::Rect(100, 80, 200, 140), cv::Scalar(220), -1);  // sclera
  cv::circle(grey, cv::Point(200, 150), 40, cv::Scalar(90), -1);          // iris
  cv::circle(grey, cv::Point(200, 150), 12, cv::Scalar(20), -1);          // pupil
  cv::rectangle(grey, cv::Rect(100, 148, 200, 23), cv::Scalar(200), -1);  // reflection
  EyeLids lids = LidsAt(150 - 1.45 * kRadius, 150 + 1.1 * kRadius);
  EXPECT_EQ(DoubtBeyondAnOpenEye(grey, kCentre, kRadius, 1.0, LidOptions{}, &lids), "");
  EXPECT_TRUE(lids.upper.doubt.empty()) << lids.upper.doubt;
  EXPECT_TRUE(lids.lower.doubt.empty()) << lids.lower.doubt;
  EXPECT_EQ(lids.upper.quality.plausibility, 1.0);
}

}  // namespace
}  // namespace lidcal::measure::detail
