#include "lid_evidence.h"

#include <algorithm>
#include <cmath>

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

float LidNotLimbus(float gx, float gy, double dx, double dy) {
  const double radial = std::atan2(std::abs(dx), std::max(1e-9, dy));
  const double edge = std::atan2(std::abs(gx), std::max(1e-9, static_cast<double>(gy)));
  constexpr double kTenDeg = 10 * 3.14159265358979323846 / 180;
  if (radial < kTenDeg) return 1.0f;
  return static_cast<float>(std::clamp((0.8 * radial - edge) / (0.3 * radial), 0.0, 1.0));
}

}  // namespace lidcal::measure::detail
