#include "lid_evidence.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "median.h"

namespace lidcal::measure::detail {

bool DarkBandBelow(const cv::Mat& gy, int x, int y, float strength, int reach, int side) {
  const auto below = [&](int xx, int from, int to) {
    xx = std::clamp(xx, 0, gy.cols - 1);
    for (int k = std::max(0, from); k <= std::min(gy.rows - 1, to); ++k)
      if (gy.at<float>(k, xx) >= 0.2f * strength) return true;
    return false;
  };
  return below(x, y + 1, y + reach) && below(x - side, y - 1, y + reach + 2) &&
         below(x + side, y - 1, y + reach + 2);
}

bool BrightEdgeBelow(const cv::Mat& gy, int x, int y, float strength, int reach) {
  bool left = false;  // past the first edge's blur
  for (int k = y + 1; k <= std::min(gy.rows - 1, y + reach); ++k) {
    const float g = gy.at<float>(k, x);
    if (!left) {
      left = g > -0.5f * strength;
      continue;
    }
    if (g <= -0.2f * strength) return true;
  }
  return false;
}

namespace {

// PupilTopHidden, or its mirror for the outline's bottom (`top` false).
std::vector<char> PupilOutlineHidden(const cv::Mat& gy, const std::vector<int>& cols,
                                     cv::Point2d centre, double radius, double sigma, bool top) {
  std::vector<char> hidden(cols.size(), 0);
  const int reach = static_cast<int>(std::ceil(sigma)) + 1;
  // The strongest edge of sign `sign` within reach of row y in column x.
  const auto edge = [&](int x, double y, float sign) {
    float best = 0;
    const int y0 = static_cast<int>(std::lround(y));
    for (int k = std::max(0, y0 - reach); k <= std::min(gy.rows - 1, y0 + reach); ++k)
      best = std::max(best, sign * gy.at<float>(k, x));
    return best;
  };
  // The side read (top: bright iris above the dark pupil, a negative
  // y-gradient) and the other side, the reference (its sign the opposite).
  const double side = top ? -1.0 : 1.0;
  std::vector<double> reference;
  std::vector<float> read(cols.size(), 0);
  for (size_t j = 0; j < cols.size(); ++j) {
    const double dx = cols[j] - centre.x;
    if (std::abs(dx) >= radius || cols[j] < 0 || cols[j] >= gy.cols) continue;
    // The outline's y-gradient there is its contrast times the share h / radius
    // of its normal that points along y: divided out, and not read where the
    // outline is steep (over 60° from the top or bottom).
    const double h = std::sqrt(radius * radius - dx * dx);
    const float along_y = static_cast<float>(h / radius);
    if (along_y >= 0.5f)
      read[j] = edge(cols[j], centre.y + side * h, static_cast<float>(side)) / along_y;
    if (std::abs(dx) < 0.5 * radius)
      reference.push_back(edge(cols[j], centre.y - side * h, static_cast<float>(-side)) / along_y);
  }
  // With no reference edge (none found, or none of its sign: 0) nothing is
  // compared, so nothing is hidden.
  const double ref = Median(reference);  // NAN when there is none
  if (!(ref > 0)) return hidden;
  for (size_t j = 0; j < cols.size(); ++j) {
    const double dx = cols[j] - centre.x;
    hidden[j] = std::abs(dx) < std::sqrt(0.75) * radius &&
                (read[j] < 0.5 * ref || (!top && read[j] > 1.5 * ref));
  }
  return hidden;
}

}  // namespace

std::vector<char> PupilTopHidden(const cv::Mat& gy, const std::vector<int>& cols,
                                 cv::Point2d centre, double radius, double sigma) {
  return PupilOutlineHidden(gy, cols, centre, radius, sigma, true);
}

std::vector<char> PupilBottomHidden(const cv::Mat& gy, const std::vector<int>& cols,
                                    cv::Point2d centre, double radius, double sigma) {
  return PupilOutlineHidden(gy, cols, centre, radius, sigma, false);
}

float LidNotLimbus(float gx, float gy, double dx, double dy) {
  const double radial = std::atan2(std::abs(dx), std::max(1e-9, dy));
  const double edge = std::atan2(std::abs(gx), std::max(1e-9, static_cast<double>(gy)));
  constexpr double kTenDeg = 10 * 3.14159265358979323846 / 180;
  if (radial < kTenDeg) return 1.0f;
  return static_cast<float>(std::clamp((0.8 * radial - edge) / (0.3 * radial), 0.0, 1.0));
}

cv::Mat HighlightMask(const cv::Mat& patch, const cv::Rect& area, const cv::Point2d& centre,
                      double r, double sigma) {
  cv::Mat mask = cv::Mat::zeros(patch.size(), CV_8U);
  const cv::Rect iris_box =
      cv::Rect(static_cast<int>(std::floor(centre.x - r)),
               static_cast<int>(std::floor(centre.y - r)), static_cast<int>(std::ceil(2 * r)) + 2,
               static_cast<int>(std::ceil(2 * r)) + 2) &
      cv::Rect(0, 0, patch.cols, patch.rows);
  std::vector<double> ring;
  for (int y = iris_box.y; y < iris_box.y + iris_box.height; ++y) {
    const float* p = patch.ptr<float>(y);
    for (int x = iris_box.x; x < iris_box.x + iris_box.width; ++x) {
      const double d = std::hypot(x - centre.x, y - centre.y);
      if (d > 0.55 * r && d < 0.85 * r) ring.push_back(p[x]);
    }
  }
  if (ring.size() < 10) return mask;
  double brightest = 0;
  cv::minMaxLoc(patch, nullptr, &brightest);
  const double excess = brightest - Median(ring);
  const int k = std::max(3, static_cast<int>(std::lround(0.3 * r)) | 1);
  const int grow = static_cast<int>(std::ceil(2 * sigma)) + 1;
  // The opening needs the disc's reach around the area, the widening its own.
  const cv::Rect around = cv::Rect(area.x - k - grow, area.y - k - grow,
                                   area.width + 2 * (k + grow), area.height + 2 * (k + grow)) &
                          cv::Rect(0, 0, patch.cols, patch.rows);
  if (around.empty() || !(excess > 0)) return mask;
  const cv::Mat crop = patch(around);
  cv::Mat opened;
  cv::morphologyEx(crop, opened, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  const cv::Mat spot = (crop - opened) >= 0.5 * excess;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(spot, labels, stats, centroids, 8, CV_32S);
  std::vector<unsigned char> keep(static_cast<size_t>(n), 0);
  for (int i = 1; i < n; ++i)
    keep[static_cast<size_t>(i)] = stats.at<int>(i, cv::CC_STAT_WIDTH) <= 0.4 * r &&
                                   stats.at<int>(i, cv::CC_STAT_HEIGHT) <= 0.4 * r;
  cv::Mat local(crop.size(), CV_8U);
  for (int y = 0; y < crop.rows; ++y)
    for (int x = 0; x < crop.cols; ++x)
      local.at<unsigned char>(y, x) = keep[static_cast<size_t>(labels.at<int>(y, x))] ? 255 : 0;
  cv::dilate(local, local,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * grow + 1, 2 * grow + 1)));
  local.copyTo(mask(around));
  return mask;
}

}  // namespace lidcal::measure::detail
