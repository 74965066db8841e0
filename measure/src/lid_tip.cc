// One lid's tip, pupil-line point, contour and quality from its trace
// (lid_tip.h).
#include "lid_tip.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "contour.h"
#include "fissure.h"
#include "median.h"

namespace lidcal::measure::detail {

namespace {

// The column the pupil's vertical line passes through: the pupil's centre,
// or the iris centre's when no pupil was seen.
double PupilLineX(const IrisResult& iris) {
  return iris.pupil_found ? iris.pupil_center_px.x : iris.center_px.x;
}

}  // namespace

bool SeenAtPupilLine(const Trace& t, const IrisResult& iris, const LidOptions& options) {
  return KeptOnBothSides(t.samples, PupilLineX(iris), options.tip_window_r * iris.radius_px);
}

void MeasureMargin(bool upper, const Trace& t, const IrisResult& iris, const LidOptions& options,
                   double choice_ratio, int crossings, LidMargin* m) {
  const double r = iris.radius_px;
  const cv::Point2d c = iris.center_px;
  const double window = options.tip_window_r * r;
  std::vector<const Sample*> kept;
  for (const Sample& s : t.samples) {
    if (s.kept) {
      kept.push_back(&s);
      m->contour_px.emplace_back(s.x, s.y);
    }
  }
  if (kept.size() < 8) {
    m->reason = "margin not seen (occluded or out of focus)";
    return;
  }
  SmoothContour(&m->contour_px, (upper ? options.upper_smooth_r : options.lower_smooth_r) * r);
  // The margin's row at kept point i, median-smoothed over its 7 neighbours.
  const auto median_near = [&kept](size_t i) {
    std::vector<double> near;
    for (size_t q = (i >= 3 ? i - 3 : 0); q < std::min(kept.size(), i + 4); ++q)
      near.push_back(kept[q]->y);
    return Median(near);
  };
  // Extreme column from the median-smoothed margin.
  const double sign = upper ? 1.0 : -1.0;  // minimise sign·y
  double best = 1e30, x_ext = c.x;
  for (size_t i = 0; i < kept.size(); ++i) {
    if (std::abs(kept[i]->x - c.x) > options.tip_reach_r * r) continue;
    const double v = sign * median_near(i);
    if (v < best) {
      best = v;
      x_ext = kept[i]->x;
    }
  }
  Quadratic q = FitQuadratic(t.samples, x_ext, window);
  for (int it = 0; it < 2 && q.ok && sign * q.a > 0; ++it) {
    const double u = -q.b / (2 * q.a);
    if (std::abs(u) > window) break;
    q = FitQuadratic(t.samples, q.x0 + u, window);
  }
  if (!q.ok) {
    m->reason = "too few margin points near the tip (occluded?)";
    return;
  }
  double tip_u = 0;
  if (sign * q.a > 0) tip_u = std::clamp(-q.b / (2 * q.a), -window, window);
  m->tip_px = cv::Point2d(q.x0 + tip_u, q.a * tip_u * tip_u + q.b * tip_u + q.c);
  const cv::Vec3d grad_y(tip_u * tip_u, tip_u, 1);  // ∂y/∂(a,b,c) at a fixed u
  // The vertex u = −b / 2a: ∂u/∂a = b / 2a², ∂u/∂b = −1 / 2a.
  const cv::Vec3d grad_x = std::abs(q.a) > 1e-12
                               ? cv::Vec3d(q.b / (2 * q.a * q.a), -1 / (2 * q.a), 0)
                               : cv::Vec3d(0, 0, 0);
  m->tip_sigma_px =
      cv::Point2d(std::min(window, std::sqrt(std::max(0.0, (grad_x.t() * q.cov * grad_x)[0]))),
                  std::sqrt(std::max(0.0, (grad_y.t() * q.cov * grad_y)[0])));
  const double pupil_x = PupilLineX(iris);
  // Evaluated at the pupil's column, the fit must have the margin seen on
  // both sides of it within the window: from one side only its value there
  // is an extrapolation (a glare band or lashes across the pupil hide the
  // rest). A gap of up to the window's width, both sides seen, is common
  // (the lower lid over a dark iris) and the fit bridges it well.
  const Quadratic p =
      SeenAtPupilLine(t, iris, options) ? FitQuadratic(t.samples, pupil_x, window) : Quadratic{};
  if (!p.ok) {
    m->reason = "margin not seen on the pupil's vertical line";
    return;
  }
  m->pupil_line_px = cv::Point2d(pupil_x, p.c);
  // Confidence: share of the tip window's columns that carry a margin point,
  // times the edge strength there, times how well the quadratic fits.
  int cols_in = 0;
  std::vector<double> strength;
  for (const Sample& s : t.samples) {
    if (std::abs(s.x - q.x0) > window) continue;
    ++cols_in;
    if (s.kept) strength.push_back(s.strength);
  }
  LidQuality& f = m->quality;
  f.support = cols_in > 0 ? std::clamp(static_cast<double>(q.used) / cols_in, 0.0, 1.0) : 0;
  f.strength = Median(strength);
  f.fit_rms_r = q.rms / r;
  double rough = 0;
  for (size_t i = 0; i < kept.size(); ++i) rough += std::abs(kept[i]->y - median_near(i));
  f.roughness_r = rough / static_cast<double>(kept.size()) / r;
  f.kept_share = static_cast<double>(kept.size()) / static_cast<double>(t.last - t.first + 1);
  f.span_r = (kept.back()->x - kept.front()->x) / r;
  const double typical = upper ? options.upper_typical_r : options.lower_typical_r;
  const double spread = upper ? options.upper_spread_r : options.lower_spread_r;
  const double y_r = (m->pupil_line_px.y - c.y) / r;
  f.height_z =
      upper ? UpperHeightZ(y_r, typical, options.upper_ptotic_r, spread) : (y_r - typical) / spread;
  f.choice_ratio = choice_ratio;
  f.iris_confidence = iris.confidence;
  f.tip_dx_r = (m->tip_px.x - c.x) / r;
  f.crossings = upper ? crossings : 0;
  f.pupil_found = iris.pupil_found;
  m->found = true;
}

}  // namespace lidcal::measure::detail
