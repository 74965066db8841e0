#include "gaze.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lidcal::measure::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMinScaleMm = 0.1;

double Scale(const GazeObservation& o) { return std::max(kMinScaleMm, o.sigma_mm); }

// The negative log posterior of radius r (up to a constant).
double Cost(const std::vector<GazeObservation>& obs, double r, double prior, double prior_sigma) {
  double c = 0.5 * ((r - prior) / prior_sigma) * ((r - prior) / prior_sigma);
  for (const GazeObservation& o : obs) {
    const double z = (o.dy_mm - r * std::sin(o.label_deg * kPi / 180)) / Scale(o);
    c += 0.5 * std::log1p(z * z);  // Cauchy
  }
  return c;
}

}  // namespace

GazeFit FitGaze(const std::vector<GazeObservation>& obs, double prior_mm, double prior_sigma_mm) {
  if (obs.empty()) throw std::invalid_argument("FitGaze: no observation");
  if (!(prior_sigma_mm > 0)) throw std::invalid_argument("FitGaze: prior sigma must be positive");
  // Grid, then a parabola through the best cell and its neighbours.
  constexpr double kLo = 5, kHi = 18, kStep = 0.01;
  double best_r = kLo, best_c = Cost(obs, kLo, prior_mm, prior_sigma_mm);
  for (double r = kLo + kStep; r <= kHi + 1e-9; r += kStep) {
    const double c = Cost(obs, r, prior_mm, prior_sigma_mm);
    if (c < best_c) {
      best_c = c;
      best_r = r;
    }
  }
  GazeFit fit;
  fit.radius_mm = best_r;
  const double cm = Cost(obs, best_r - kStep, prior_mm, prior_sigma_mm),
               cp = Cost(obs, best_r + kStep, prior_mm, prior_sigma_mm);
  const double curvature = (cm - 2 * best_c + cp) / (kStep * kStep);
  if (curvature > 0 && best_r > kLo && best_r < kHi)
    fit.radius_mm = best_r + 0.5 * kStep * (cm - cp) / (cm - 2 * best_c + cp);
  // σ of R from the curvature of the cost (never wider than the prior alone).
  fit.radius_sigma_mm =
      curvature > 0 ? std::min(prior_sigma_mm, 1 / std::sqrt(curvature)) : prior_sigma_mm;
  for (const GazeObservation& o : obs) {
    const double s = std::clamp(o.dy_mm / fit.radius_mm, -1.0, 1.0);
    const double theta = std::asin(s);
    const double c = std::max(0.05, std::cos(theta));
    // dθ = dy / (R cos θ) − tan θ · dR / R
    const double from_dy = o.sigma_mm / (fit.radius_mm * c);
    const double from_r = std::abs(s / c) * fit.radius_sigma_mm / fit.radius_mm;
    fit.estimate_deg.push_back(theta * 180 / kPi);
    fit.sigma_deg.push_back(std::hypot(from_dy, from_r) * 180 / kPi);
  }
  return fit;
}

}  // namespace lidcal::measure::detail
