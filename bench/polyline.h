// Shared by the real-photo benches: a measured contour read at an annotated
// point's column.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace lidcal::bench {

// y of a polyline at x (linear between its points), if x is within it.
inline std::optional<double> YAt(const std::vector<cv::Point2d>& line, double x) {
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    cv::Point2d a = line[i], b = line[i + 1];
    if (a.x > b.x) std::swap(a, b);
    if (a.x <= x && x <= b.x) return b.x > a.x ? a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x) : a.y;
  }
  return std::nullopt;
}

}  // namespace lidcal::bench
