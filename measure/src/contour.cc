#include "contour.h"

#include <algorithm>
#include <cmath>

#include "median.h"

namespace lidcal::measure::detail {

void SmoothContour(std::vector<cv::Point2d>* contour, double half_width_px) {
  if (!(half_width_px > 0)) return;
  std::vector<cv::Point2d>& p = *contour;
  const size_t n = p.size();
  std::vector<double> robust(n, 1.0), fit(n);
  for (int round = 0; round < 3; ++round) {
    for (size_t i = 0; i < n; ++i) {
      cv::Matx33d a = cv::Matx33d::zeros();
      cv::Vec3d b(0, 0, 0);
      int used = 0;
      // The points are ordered by x: walk out from i until out of reach.
      for (int dir : {-1, 1}) {
        for (long k = static_cast<long>(i) + (dir > 0 ? 1 : 0); k >= 0 && k < static_cast<long>(n);
             k += dir) {
          const cv::Point2d& q = p[static_cast<size_t>(k)];
          const double u = (q.x - p[i].x) / half_width_px;
          if (std::abs(u) >= 1) break;
          const double t = 1 - std::abs(u) * u * u;
          const double w = t * t * t * robust[static_cast<size_t>(k)];
          if (w <= 0) continue;
          const cv::Vec3d f(1, u, u * u);
          a += w * f * f.t();
          b += w * q.y * f;
          ++used;
        }
      }
      cv::Vec3d x;
      fit[i] = used >= 5 && cv::solve(a, b, x, cv::DECOMP_CHOLESKY) ? x[0] : p[i].y;
    }
    std::vector<double> res(n);
    for (size_t i = 0; i < n; ++i) res[i] = std::abs(p[i].y - fit[i]);
    const double s = std::max(1e-6, 6 * Median(res));
    for (size_t i = 0; i < n; ++i) {
      const double u = res[i] / s;
      robust[i] = u < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
    }
  }
  for (size_t i = 0; i < n; ++i) p[i].y = fit[i];
}

double HeightAt(const std::vector<cv::Point2d>& contour, double x) {
  for (size_t i = 0; i + 1 < contour.size(); ++i) {
    const cv::Point2d &a = contour[i], &b = contour[i + 1];
    if (x < std::min(a.x, b.x) || x > std::max(a.x, b.x)) continue;
    if (b.x == a.x) return 0.5 * (a.y + b.y);
    return a.y + (x - a.x) / (b.x - a.x) * (b.y - a.y);
  }
  return NAN;
}

}  // namespace lidcal::measure::detail
