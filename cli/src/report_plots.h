// The report's plots, as inline SVG (no script, no external asset).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "lidcal/core/json_io.h"

namespace lidcal::cli {

// k(θ) of one rig.json muscle: the table's points with ±k_sigma bars and the
// piecewise linear interpolation the deformer applies.
std::string KPlot(const JsonView& muscle);

// One lid's vertical displacement against the gaze.
struct DisplacementPoint {
  double gaze_deg = 0;
  double dy_mm = 0;
  double sigma_mm = 0;  // 1σ; 0 when unknown
  bool validation = false;
};
// Measured points ±σ (filled: fitted; open squares: validation photos) and
// the rig's prediction, `curve` as (gaze_deg, dy_mm) vertices of a polyline.
std::string DisplacementPlot(const std::vector<DisplacementPoint>& points,
                             const std::vector<std::pair<double, double>>& curve);

}  // namespace lidcal::cli
