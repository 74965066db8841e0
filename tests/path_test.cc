// The measure stage's lid-path search (path.h) on evidence whose best path is
// known.
#include <algorithm>
#include <cstdlib>
#include <functional>
#include <limits>
#include <random>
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

TEST(HoldThrough, OpensACorridorFromAPinOutsideTheBand) {
  // A band at rows 20-22 and a pin at rows 5-6 in column 3; 3 rows a column.
  std::vector<int> lo(7, 20), hi(7, 22);
  HoldThrough(3, 3, 5, 6, &lo, &hi);
  EXPECT_EQ(lo, (std::vector<int>{15, 12, 9, 5, 9, 12, 15}));
  EXPECT_EQ(hi, (std::vector<int>{22, 22, 22, 6, 22, 22, 22}));
  // A path through the pin exists, and it passes the pin.
  const std::vector<int> p =
      BestPath(cv::Mat::zeros(30, 7, CV_32F), std::vector<int>(7, 0), lo, hi, 3, 0.1);
  ASSERT_EQ(p.size(), 7u);
  EXPECT_GE(p[3], 5);
  EXPECT_LE(p[3], 6);
  // A pin within reach of the band's rows changes only its own column.
  std::vector<int> lo2(5, 20), hi2(5, 22);
  HoldThrough(3, 2, 17, 18, &lo2, &hi2);
  EXPECT_EQ(lo2, (std::vector<int>{20, 20, 17, 20, 20}));
  EXPECT_EQ(hi2, (std::vector<int>{22, 22, 18, 22, 22}));
}

// Σ score − penalty·|Δrow| − bending·max(0, |Δ²row| − 1) of a path: the
// objective BestSmoothPath maximises.
double Objective(const cv::Mat& s, const std::vector<int>& p, double penalty, double bending) {
  double v = 0;
  for (size_t j = 0; j < p.size(); ++j) {
    v += s.at<float>(p[j], static_cast<int>(j));
    if (j > 0) v -= penalty * std::abs(p[j] - p[j - 1]);
    if (j > 1) {
      const int bend = std::abs((p[j] - p[j - 1]) - (p[j - 1] - p[j - 2]));
      v -= bending * std::max(0, bend - 1);
    }
  }
  return v;
}

TEST(BestSmoothPath, FindsTheBestPathOfAllOnRandomEvidence) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  const int rows = 6, n = 6, max_jump = 2;
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat s(rows, n, CV_32F);
    for (int r = 0; r < rows; ++r)
      for (int j = 0; j < n; ++j) s.at<float>(r, j) = u(rng);
    std::vector<int> lo(n, 0), hi(n, rows - 1);
    lo[2] = 1;  // limits that differ by column
    hi[4] = 3;
    const double penalty = 0.1, bending = 0.3 * (trial % 4);
    // Every path within the limits, by brute force.
    double best = -1e9;
    std::vector<int> p(n);
    const std::function<void(int)> all = [&](int j) {
      if (j == n) {
        best = std::max(best, Objective(s, p, penalty, bending));
        return;
      }
      for (int r = lo[j]; r <= hi[j]; ++r) {
        if (j > 0 && std::abs(r - p[j - 1]) > max_jump) continue;
        p[j] = r;
        all(j + 1);
      }
    };
    all(0);
    const std::vector<int> got =
        BestSmoothPath(s, std::vector<int>(n, 0), lo, hi, max_jump, penalty, bending);
    ASSERT_EQ(got.size(), static_cast<size_t>(n)) << "trial " << trial;
    for (int j = 0; j < n; ++j) {
      EXPECT_GE(got[j], lo[j]);
      EXPECT_LE(got[j], hi[j]);
      if (j > 0) {
        EXPECT_LE(std::abs(got[j] - got[j - 1]), max_jump);
      }
    }
    EXPECT_NEAR(Objective(s, got, penalty, bending), best, 1e-5) << "trial " << trial;
    if (bending == 0) {  // then it is BestPath's objective
      const std::vector<int> first = BestPath(s, std::vector<int>(n, 0), lo, hi, max_jump, penalty);
      EXPECT_NEAR(Objective(s, first, penalty, 0), best, 1e-5) << "trial " << trial;
    }
  }
}

// BestPath's objective by the plain dynamic programme (every allowed step of
// every row), or -inf when no path meets the limits.
double BestObjectiveByEveryStep(const cv::Mat& s, const std::vector<int>& lo,
                                const std::vector<int>& hi, int max_jump, double penalty) {
  const double none = -std::numeric_limits<double>::infinity();
  std::vector<double> v(static_cast<size_t>(s.rows), none);
  for (int r = lo[0]; r <= hi[0]; ++r) v[static_cast<size_t>(r)] = s.at<float>(r, 0);
  for (int j = 1; j < s.cols; ++j) {
    std::vector<double> w(static_cast<size_t>(s.rows), none);
    for (int r = lo[j]; r <= hi[j]; ++r)
      for (int d = -max_jump; d <= max_jump; ++d) {
        const int q = r - d;
        if (q < 0 || q >= s.rows || v[static_cast<size_t>(q)] == none) continue;
        w[static_cast<size_t>(r)] =
            std::max(w[static_cast<size_t>(r)],
                     v[static_cast<size_t>(q)] - penalty * std::abs(d) + s.at<float>(r, j));
      }
    v = w;
  }
  return *std::max_element(v.begin(), v.end());
}

TEST(BestPath, MatchesEveryStepsProgrammeOnRandomBands) {
  // Limits that wander from column to column, sometimes out of a step's reach
  // of the previous column's, and steps of 1 to 8 rows.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 1);
  const int rows = 60, n = 40;
  int reached = 0, unreached = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int max_jump = 1 + trial % 8;
    const double penalty = 0.05 * (trial % 5);
    cv::Mat s(rows, n, CV_32F);
    for (int r = 0; r < rows; ++r)
      for (int j = 0; j < n; ++j) s.at<float>(r, j) = u(rng) < 0.3f ? u(rng) : 0.0f;
    std::vector<int> lo(n), hi(n);
    int mid = rows / 2;
    for (int j = 0; j < n; ++j) {
      mid = std::clamp(mid + static_cast<int>(rng() % 9) - 4, 5, rows - 6);
      const int half = static_cast<int>(rng() % (trial % 3 == 0 ? 3 : 20));
      lo[j] = std::max(0, mid - half);
      hi[j] = std::min(rows - 1, mid + half);
    }
    const double best = BestObjectiveByEveryStep(s, lo, hi, max_jump, penalty);
    const std::vector<int> got = BestPath(s, std::vector<int>(n, 0), lo, hi, max_jump, penalty);
    if (best == -std::numeric_limits<double>::infinity()) {
      EXPECT_TRUE(got.empty()) << "trial " << trial;
      ++unreached;
      continue;
    }
    ASSERT_EQ(got.size(), static_cast<size_t>(n)) << "trial " << trial;
    ++reached;
    for (int j = 0; j < n; ++j) {
      EXPECT_GE(got[j], lo[j]);
      EXPECT_LE(got[j], hi[j]);
      if (j > 0) {
        EXPECT_LE(std::abs(got[j] - got[j - 1]), max_jump);
      }
    }
    EXPECT_NEAR(Objective(s, got, penalty, 0), best, 1e-9) << "trial " << trial;
  }
  // Both kinds of limits were drawn.
  EXPECT_GT(reached, 50);
  EXPECT_GT(unreached, 5);
}

TEST(BestSmoothPath, FollowsASlopedEdgeAtNoBendingCost) {
  // Slope 0.25: the step changes between 0 and 1 rows, which is free.
  const cv::Mat s = SlopedEdge(20);
  const std::vector<int> lo(20, 0), hi(20, 39);
  const std::vector<int> p = BestSmoothPath(s, std::vector<int>(20, 0), lo, hi, 2, 0.1, 5.0);
  ASSERT_EQ(p.size(), 20u);
  for (int j = 0; j < 20; ++j) EXPECT_EQ(p[static_cast<size_t>(j)], 10 + j / 4) << "column " << j;
}

TEST(BestSmoothPath, DoesNotZigzagOntoAOneColumnSpike) {
  // A flat edge along row 10, and at column 6 a stronger spot 2 rows below.
  cv::Mat s(30, 13, CV_32F, cv::Scalar(0));
  for (int j = 0; j < 13; ++j) s.at<float>(10, j) = 1;
  s.at<float>(12, 6) = 1.5;
  const std::vector<int> cols(13, 0), lo(13, 0), hi(13, 29);
  // First order: the detour gains 0.5 and costs 2·2·0.1 = 0.4.
  EXPECT_EQ(BestPath(s, cols, lo, hi, 2, 0.1)[6], 12);
  // Second order: its step changes by +2, −4 and +2 rows, 1 + 3 + 1 beyond the
  // free one.
  const std::vector<int> p = BestSmoothPath(s, cols, lo, hi, 2, 0.1, 0.6);
  ASSERT_EQ(p.size(), 13u);
  for (int j = 0; j < 13; ++j) EXPECT_EQ(p[static_cast<size_t>(j)], 10) << "column " << j;
}

TEST(BestSmoothPath, FindsNoPathThroughLimitsOutOfReach) {
  const cv::Mat s = SlopedEdge(6);
  const std::vector<int> lo{5, 5, 5, 20, 20, 20}, hi{8, 8, 8, 22, 22, 22};
  EXPECT_TRUE(BestSmoothPath(s, std::vector<int>(6, 0), lo, hi, 3, 0.1, 0.6).empty());
}

}  // namespace
}  // namespace lidcal::measure::detail
