#include "limbus.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "bilinear.h"
#include "median.h"

namespace lidcal::measure::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
// How long the contrast must stay under half its side value, degrees, beyond
// the ±3° smoothing: a lash hanging across the seen limbus (0.1 mm, about 1°
// of a 5.85 mm radius) does not end it, and the lash line does (about 1 mm,
// up to 10°, crossing the ring at a slant: often fewer). Above the lash line
// the lid skin is bright against the lashes lying inside the circle, and the
// contrast comes back; asking for 10° walked on past the true crossing to the
// lid's upper part on 1 clinical eye in 4 (median 12.8 -> 10.8 px from the
// graders' crossings, 90th 54 -> 34 px, at 3°).
constexpr int kStayDeg = 3;
// How far below the side the walk may start (limbus.h), degrees.
constexpr int kBelowDeg = 60;
// How much darker than the sclera the outside ring at the side must be, as a
// share of the seen outline's contrast, for a lid to cover the side.
constexpr double kCoveredShare = 0.25;
// The share of the seen outline's contrast under which it is hidden.
constexpr double kLevel = 0.5;

// Index 0..359 of angle a, degrees.
size_t Degree(int a) { return static_cast<size_t>((a % 360 + 360) % 360); }

// Mean of the patch over radii [r0, r1] along angle θ (y up), NAN off the patch.
double RadialMean(const cv::Mat& img, cv::Point2d c, double theta, double r0, double r1) {
  double sum = 0;
  int n = 0;
  for (double rho = r0; rho <= r1 + 1e-9; rho += 0.5) {
    const int x = static_cast<int>(std::lround(c.x + rho * std::cos(theta)));
    const int y = static_cast<int>(std::lround(c.y - rho * std::sin(theta)));
    if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) return NAN;
    sum += img.at<float>(y, x);
    ++n;
  }
  return n > 0 ? sum / n : NAN;
}

// The rings' unit d for an outline of radius r, px.
double RingUnit(double r) { return std::max(2.0, 0.05 * r); }

// The mean grey just outside and just inside a circle of radius r along angle
// θ (y up): over [r + d/2, r + 2d] and [r − 2d, r − d/2], the rings whose
// difference is the outline's contrast. NAN off the patch.
double RingOutside(const cv::Mat& img, cv::Point2d c, double theta, double r, double d) {
  return RadialMean(img, c, theta, r + 0.5 * d, r + 2 * d);
}
double RingInside(const cv::Mat& img, cv::Point2d c, double theta, double r, double d) {
  return RadialMean(img, c, theta, r - 2 * d, r - 0.5 * d);
}

}  // namespace

std::array<bool, 181> LimbusSeenBelow(const cv::Mat& smoothed, cv::Point2d center, double radius) {
  const double h = std::max(1.0, radius / 40);
  const double near = std::max(2.0, 0.04 * radius);
  // The strongest dark-inside step on the ray at angle a (y down), and where.
  const auto step_on = [&](int a, double* where) {
    const double t = a * kPi / 180;
    const cv::Point2d u(std::cos(t), std::sin(t));
    double best_g = 0;
    *where = -1;
    for (double s = 0.75 * radius; s <= 1.25 * radius; s += 0.5) {
      const cv::Point2d q = center + s * u;
      const double g = Bilinear(smoothed, q.x + h * u.x, q.y + h * u.y) -
                       Bilinear(smoothed, q.x - h * u.x, q.y - h * u.y);
      if (std::isnan(g)) break;
      if (g > best_g) {
        best_g = g;
        *where = s;
      }
    }
    return best_g;
  };
  std::vector<double> sides;
  for (int a = -15; a <= 15; ++a) {
    double where;
    for (int side : {0, 180}) {
      const double g = step_on(side + a, &where);
      if (where >= 0) sides.push_back(g);
    }
  }
  std::array<bool, 181> out{};
  if (sides.empty()) return out;
  const double floor = std::max(2.0, 0.3 * Median(sides));
  for (int a = 0; a <= 180; ++a) {
    double where;
    const double g = step_on(a, &where);
    out[static_cast<size_t>(a)] = where >= 0 && g >= floor && std::abs(where - radius) <= near;
  }
  return out;
}

LimbusCrossings FindLimbusCrossings(const cv::Mat& smoothed, cv::Point2d center, double radius,
                                    bool level_from_arc) {
  LimbusCrossings out;
  const double d = RingUnit(radius);
  // At each degree, the contrast across the circle (outside minus inside) and
  // the outside ring's own grey, each smoothed over ±3°.
  std::vector<double> raw(360), raw_out(360), contrast(360), outside(360);
  for (int a = 0; a < 360; ++a) {
    const double t = a * kPi / 180;
    raw_out[static_cast<size_t>(a)] = RingOutside(smoothed, center, t, radius, d);
    raw[static_cast<size_t>(a)] =
        raw_out[static_cast<size_t>(a)] - RingInside(smoothed, center, t, radius, d);
  }
  const auto smooth = [](const std::vector<double>& in, std::vector<double>* res) {
    for (int a = 0; a < 360; ++a) {
      double s = 0;
      int n = 0;
      for (int k = -3; k <= 3; ++k) {
        const double v = in[Degree(a + k)];
        if (std::isnan(v)) continue;
        s += v;
        ++n;
      }
      (*res)[static_cast<size_t>(a)] = n == 7 ? s / n : NAN;
    }
  };
  smooth(raw, &contrast);
  smooth(raw_out, &outside);
  const auto at = [&](int a) { return contrast[Degree(a)]; };
  // Median over ±15° of `v` around a0; NAN when any is.
  const auto median_at = [&](const std::vector<double>& v, int a0) -> double {
    std::vector<double> ref;
    for (int k = -15; k <= 15; ++k) ref.push_back(v[Degree(a0 + k)]);
    if (std::any_of(ref.begin(), ref.end(), [](double x) { return std::isnan(x); })) return NAN;
    std::nth_element(ref.begin(), ref.begin() + 15, ref.end());
    return ref[15];
  };
  // Walk from `side` (0 right, 180 left) by `dir` degrees per step for 90°.
  const auto walk = [&](int side, int dir, size_t index) {
    // The seen limbus's level: the median contrast over ±15° at the side, or
    // below it where a low upper lid covers the side (limbus.h); the walk
    // starts there.
    int start = side;
    double best = median_at(contrast, side);
    const double at_side = best;
    for (int k = -kBelowDeg; k < 0; ++k) {
      const double m = median_at(contrast, side + dir * k);
      if (m > best || (std::isnan(best) && !std::isnan(m))) {
        best = m;
        start = side + dir * k;
      }
    }
    // A lid covers the side when the outside ring there is darker than where
    // the outline is seen best by kCoveredShare of that contrast; otherwise
    // something else lowered the side's contrast (a glare or a highlight on
    // the iris, a shadow), and the walk starts at the side.
    if (start != side &&
        !(median_at(outside, side) < median_at(outside, start) - kCoveredShare * best)) {
      start = side;
      best = at_side;
    }
    // Started below the side, the walk ends at half the contrast typical of
    // the arc it walks up to the side (the median there), not of its start:
    // the start is where the outline is seen best, and half of that ended
    // walks early where the limbus beside a low lid is seen less sharply (on
    // the clinical left eyes whose iris is right, crossings over 8° from the
    // graders' 73 → 66 of 412; bench/measure_clinical).
    const int from = (start - side) * dir;  // degrees past the side, negative below it
    double seen = best;
    if (level_from_arc && start != side) {
      std::vector<double> arc;
      for (int k = from; k <= 0; ++k) {
        const double v = contrast[Degree(side + dir * k)];
        if (!std::isnan(v)) arc.push_back(v);
      }
      if (!arc.empty()) seen = std::min(best, Median(arc));
    }
    // Under a grey level's contrast where the outline is seen best: no sclera
    // to compare with.
    if (!(kLevel * best > 1.0)) return;
    const double level = kLevel * seen;
    for (int k = from; k <= 90; ++k) {
      const int a = side + dir * k;
      const double v = at(a);
      if (std::isnan(v)) return;
      if (v >= level) continue;
      bool stays = true;
      for (int m = 1; m <= kStayDeg && k + m <= 100; ++m) {
        const double w = at(side + dir * (k + m));
        if (std::isnan(w) || w >= level) {
          stays = false;
          break;
        }
      }
      if (!stays) continue;
      // Interpolated to the half-contrast angle between the last seen degree and this one.
      const double prev = at(a - dir);
      const double f = prev > v ? std::clamp((prev - level) / (prev - v), 0.0, 1.0) : 1.0;
      double deg = (a - dir) + dir * f;
      // The lash line crossing the outside ring: where, between the walk's
      // start and here, that ring is darkest, when it is darker than the
      // sclera at the start by kCoveredShare of the seen contrast. Where the
      // lid's skin is brighter than the iris and lashes lie dark inside the
      // circle, the contrast across it stays up past the margin. (The ring's
      // distance hardly matters: rings 0.5-1 to 2-2.5 d outside the circle
      // gave median errors of 3.5-3.7° against the clinical graders'.)
      const double sclera = median_at(outside, start);
      double darkest = sclera;
      int k_dark = k;
      for (int m = from; m < k; ++m) {
        const double o = outside[Degree(side + dir * m)];
        if (o < darkest) {
          darkest = o;
          k_dark = m;
        }
      }
      if (sclera - darkest >= kCoveredShare * best) deg = side + dir * k_dark;
      const double t = deg * kPi / 180;
      out.found[index] = true;
      out.px[index] = cv::Point2d(center.x + radius * std::cos(t), center.y - radius * std::sin(t));
      return;
    }
  };
  walk(180, -1, 0);  // upper, image left: from 9 o'clock up (angles 180 → 90)
  walk(0, 1, 1);     // upper, image right: 0 → 90
  return out;
}

LimbusCrossings FindPupilCrossings(const cv::Mat& smoothed, cv::Point2d center, double radius) {
  LimbusCrossings out = FindLimbusCrossings(smoothed, center, radius, true);
  const double d = RingUnit(radius);
  // The ring outside and the contrast across the circle at angle a (degrees, y up).
  const auto ring = [&](int a) { return RingOutside(smoothed, center, a * kPi / 180, radius, d); };
  const auto across = [&](int a) {
    return ring(a) - RingInside(smoothed, center, a * kPi / 180, radius, d);
  };
  const auto median_over = [](const auto& f, int a0, int half) {
    std::vector<double> v;
    for (int k = -half; k <= half; ++k) {
      const double x = f(a0 + k);
      if (!std::isnan(x)) v.push_back(x);
    }
    return v.empty() ? NAN : Median(v);
  };
  // The iris below the pupil (within 60° of straight down), which no upper lid covers.
  const double below = median_over(ring, 270, 60), seen = median_over(across, 270, 60);
  for (size_t k = 0; k < out.found.size(); ++k) {
    if (!out.found[k]) continue;
    const cv::Point2d u = out.px[k] - center;
    const int at = static_cast<int>(std::lround(std::atan2(-u.y, u.x) * 180 / kPi));
    const int up = k == 0 ? -1 : 1;  // toward 12 o'clock
    double darkest = INFINITY;
    for (int m = 1; m <= 11; ++m) darkest = std::min(darkest, ring(at + up * m));
    if (!(darkest < below - kCoveredShare * seen)) out.found[k] = false;
  }
  return out;
}

}  // namespace lidcal::measure::detail
