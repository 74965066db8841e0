// The measure stage's lid-path search (path.h) on evidence whose best path is
// known.
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "path.h"

namespace lidcal::measure::detail {
namespace {

// Evidence 1 along row 10 + column / 4 (a slope of 0.25), 0 elsewhere.
cv::Mat SlopedEdge(int cols) {
  cv::Mat s(40, cols, CV_32F, cv::Scalar(0));
  for (int j = 0; j < cols; ++j) s.at<float>(10 + j / 4, j) = 1;
  return s;
}

TEST(BestPath, FollowsTheEdgeWithinItsLimits) {
  const cv::Mat s = SlopedEdge(20);
  const std::vector<int> cols(20, 0);
  const std::vector<int> lo(20, 0), hi(20, 39);
  const std::vector<int> p = BestPath(s, cols, lo, hi, 2, 0.1);
  ASSERT_EQ(p.size(), 20u);
  for (int j = 0; j < 20; ++j) EXPECT_EQ(p[static_cast<size_t>(j)], 10 + j / 4) << "column " << j;
}

TEST(BestPath, FindsNoPathThroughLimitsOutOfReach) {
  const cv::Mat s = SlopedEdge(6);
  const std::vector<int> cols(6, 0);
  // Columns 0-2 held to rows 5-8, columns 3-5 to rows 20-22: a step of 12
  // rows, against max_jump 3.
  const std::vector<int> lo{5, 5, 5, 20, 20, 20}, hi{8, 8, 8, 22, 22, 22};
  EXPECT_TRUE(BestPath(s, cols, lo, hi, 3, 0.1).empty());
}

TEST(LetAPathThrough, WidensTheFewestRowsForAPath) {
  std::vector<int> lo{5, 5, 5, 20, 20, 20}, hi{8, 8, 8, 22, 22, 22};
  LetAPathThrough(3, &lo, &hi);
  // The path can step 3 rows a column: column 3 reaches down to row 8 + 3,
  // column 4 to 14, column 5 to 17; their lower limits are as they were.
  EXPECT_EQ(lo, (std::vector<int>{5, 5, 5, 11, 14, 17}));
  EXPECT_EQ(hi, (std::vector<int>{8, 8, 8, 22, 22, 22}));
  // ...and a path exists.
  const cv::Mat s = SlopedEdge(6);
  EXPECT_EQ(BestPath(s, std::vector<int>(6, 0), lo, hi, 3, 0.1).size(), 6u);
}

TEST(LetAPathThrough, LeavesLimitsAPathCanMeetAlone) {
  std::vector<int> lo{5, 7, 9, 11}, hi{8, 10, 12, 14};
  const std::vector<int> lo0 = lo, hi0 = hi;
  LetAPathThrough(2, &lo, &hi);
  EXPECT_EQ(lo, lo0);
  EXPECT_EQ(hi, hi0);
  // Upwards too: a column whose rows all lie above the previous reach.
  std::vector<int> up_lo{30, 30, 5}, up_hi{35, 35, 6};
  LetAPathThrough(4, &up_lo, &up_hi);
  EXPECT_EQ(up_hi[2], 26);
  EXPECT_EQ(up_lo[2], 5);
}

}  // namespace
}  // namespace lidcal::measure::detail
