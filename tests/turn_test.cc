#include "lidcal/core/turn.h"

#include <cmath>

#include <gtest/gtest.h>

namespace lidcal {
namespace {

TEST(Turn, APixelLandsWhereTheMapSaysAndTheCanvasHoldsTheWholeImage) {
  // One bright pixel off centre in a 120x80 image: turned by 30 degrees, the
  // brightest pixel of the turned image lies within a pixel of where the map
  // puts it, and the canvas is the turned image's bounding box.
  cv::Mat img(80, 120, CV_8UC1, cv::Scalar(0));
  const cv::Point2d p(100, 20);
  img.at<unsigned char>(static_cast<int>(p.y), static_cast<int>(p.x)) = 255;
  const TurnedImage t = TurnOnWidenedCanvas(img, 30);
  const double c = std::cos(30 * CV_PI / 180), s = std::sin(30 * CV_PI / 180);
  EXPECT_EQ(t.image.cols, static_cast<int>(std::ceil(120 * c + 80 * s)));
  EXPECT_EQ(t.image.rows, static_cast<int>(std::ceil(120 * s + 80 * c)));
  cv::Point brightest;
  cv::minMaxLoc(t.image, nullptr, nullptr, nullptr, &brightest);
  EXPECT_LT(cv::norm(cv::Point2d(brightest) - t(p)), 1.0) << t(p);
  // Counter-clockwise on screen (y down): a point right of the centre moves up.
  EXPECT_LT(t(cv::Point2d(110, 39.5)).y, t(cv::Point2d(59.5, 39.5)).y);
}

TEST(Turn, NoTurnIsTheImageItself) {
  cv::Mat img(10, 20, CV_8UC1, cv::Scalar(7));
  const TurnedImage t = TurnOnWidenedCanvas(img, 0);
  EXPECT_EQ(t.image.data, img.data);
  EXPECT_EQ(t(cv::Point2d(3, 4)), cv::Point2d(3, 4));
}

}  // namespace
}  // namespace lidcal
