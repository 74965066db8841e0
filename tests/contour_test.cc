// The measure stage's contour smoothing (contour.h) on contours whose true
// curve is known exactly.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "contour.h"

namespace lidcal::measure::detail {
namespace {

// A lid-like arc: y = 100 + 0.004 (x − 200)², one point per pixel column.
double Arc(double x) { return 100 + 0.004 * (x - 200) * (x - 200); }

std::vector<cv::Point2d> ArcPoints() {
  std::vector<cv::Point2d> p;
  for (int x = 50; x <= 350; ++x) p.emplace_back(x, Arc(x));
  return p;
}

TEST(SmoothContour, KeepsAQuadraticLidAsItIs) {
  std::vector<cv::Point2d> p = ArcPoints();
  SmoothContour(&p, 40);
  for (const cv::Point2d& q : p) EXPECT_NEAR(q.y, Arc(q.x), 1e-6) << "x " << q.x;
}

TEST(SmoothContour, LevelsAStepTraceAndDropsAPulledColumn) {
  // The trace as a coarse row-by-row path leaves it: steps of 2 px (up to
  // 1 px off the arc); and one column pulled 15 px down to a lash.
  std::vector<cv::Point2d> p = ArcPoints();
  for (cv::Point2d& q : p) q.y = 2 * std::round(q.y / 2);
  p[150].y += 15;
  double raw_worst = 0;
  for (const cv::Point2d& q : p) raw_worst = std::max(raw_worst, std::abs(q.y - Arc(q.x)));
  ASSERT_GT(raw_worst, 14);
  SmoothContour(&p, 40);
  double worst = 0;
  for (const cv::Point2d& q : p) worst = std::max(worst, std::abs(q.y - Arc(q.x)));
  EXPECT_LT(worst, 0.5);
}

TEST(SmoothContour, LeavesTooFewPointsAndAZeroWidthAlone) {
  std::vector<cv::Point2d> few{{0, 1}, {1, 5}, {2, 1}, {3, 5}};
  const std::vector<cv::Point2d> before = few;
  SmoothContour(&few, 10);
  for (size_t i = 0; i < few.size(); ++i) EXPECT_EQ(few[i].y, before[i].y);
  std::vector<cv::Point2d> p = ArcPoints();
  p[10].y += 9;
  SmoothContour(&p, 0);
  EXPECT_EQ(p[10].y, Arc(p[10].x) + 9);
}

}  // namespace
}  // namespace lidcal::measure::detail
