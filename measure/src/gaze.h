// Private to lidcal::measure: each photo's vertical gaze, estimated from how
// far its pupils moved from the 0° photo (the gaze check of measurements.json).
//
// The eye turns about a centre behind the iris plane, so a pupil at gaze θ
// lies R·sin θ above its 0° place on the image plane (head motion removed),
// R about 10 mm. R is fitted per session to the labelled photos: a Cauchy
// loss on dy − R·sin θ (scale: the observation's σ, at least 0.1 mm) and a
// prior R ~ 10 ± 1.5 mm, searched on a grid over 5-18 mm (a plain least-squares
// fit of a session with +15° and −15° swapped gives a negative R; here the
// photos that disagree with their labels stop pulling once they are a few σ
// off). Each observation's gaze is then asin(dy / R), with a σ from its dy and
// from R's own σ.
#pragma once

#include <vector>

namespace lidcal::measure::detail {

struct GazeObservation {
  double label_deg = 0;  // the manifest's gaze_deg
  double dy_mm = 0;      // the pupil's rise from the 0° photo, board-plane mm (up positive)
  double sigma_mm = 0;   // 1σ of dy_mm
};

struct GazeFit {
  double radius_mm = 0, radius_sigma_mm = 0;
  std::vector<double> estimate_deg, sigma_deg;  // one per observation
};

// Throws std::invalid_argument for an empty `obs` or a non-positive prior σ.
GazeFit FitGaze(const std::vector<GazeObservation>& obs, double prior_mm = 10,
                double prior_sigma_mm = 1.5);

}  // namespace lidcal::measure::detail
