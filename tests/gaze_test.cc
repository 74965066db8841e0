// The gaze check's fit (measure/src/gaze.h) on exact pupil rises: the eye's
// rotation radius and each photo's gaze come back, and labels that disagree do
// not pull the radius (a plain least-squares fit of a session with +15° and
// -15° swapped gives a negative radius).
#include <cmath>

#include <gtest/gtest.h>

#include "gaze.h"

namespace lidcal::measure::detail {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180;

std::vector<GazeObservation> Session(double radius_mm, const std::vector<double>& true_deg,
                                     const std::vector<double>& label_deg) {
  std::vector<GazeObservation> obs;
  for (int eye = 0; eye < 2; ++eye)
    for (size_t i = 0; i < true_deg.size(); ++i)
      obs.push_back({label_deg[i], radius_mm * std::sin(true_deg[i] * kDeg), 0.02});
  return obs;
}

TEST(GazeFit, RadiusAndAnglesOfATrueSessionComeBack) {
  const std::vector<double> angles = {15, -15, 7.5, -7.5};
  const GazeFit fit = FitGaze(Session(12.5, angles, angles));
  EXPECT_NEAR(fit.radius_mm, 12.5, 0.05);
  EXPECT_GT(fit.radius_sigma_mm, 0);
  EXPECT_LT(fit.radius_sigma_mm, 0.5);
  for (size_t k = 0; k < fit.estimate_deg.size(); ++k) {
    EXPECT_NEAR(fit.estimate_deg[k], angles[k % 4], 0.1);
    EXPECT_GT(fit.sigma_deg[k], 0);
    EXPECT_LT(fit.sigma_deg[k], 1);
  }
}

TEST(GazeFit, SwappedLabelsDoNotPullTheRadius) {
  // ±15° swapped, ±7.5° right: the radius comes from the photos that agree.
  const GazeFit fit = FitGaze(Session(10.5, {15, -15, 7.5, -7.5}, {-15, 15, 7.5, -7.5}));
  EXPECT_NEAR(fit.radius_mm, 10.5, 0.2);
  EXPECT_NEAR(fit.estimate_deg[0], 15, 0.5);  // labelled -15°
  EXPECT_NEAR(fit.estimate_deg[1], -15, 0.5);
  // Only ±15°, both swapped: nothing agrees, the prior keeps the radius near
  // 10 mm and positive, and each estimate has the sign the pupils show.
  const GazeFit alone = FitGaze(Session(10, {15, -15}, {-15, 15}));
  EXPECT_GT(alone.radius_mm, 8);
  EXPECT_LT(alone.radius_mm, 12);
  EXPECT_GT(alone.estimate_deg[0], 10);
  EXPECT_LT(alone.estimate_deg[1], -10);
}

TEST(GazeFit, BadInput) {
  EXPECT_THROW(FitGaze({}), std::invalid_argument);
  EXPECT_THROW(FitGaze({{15, 2.6, 0.02}}, 10, 0), std::invalid_argument);
}

}  // namespace
}  // namespace lidcal::measure::detail
