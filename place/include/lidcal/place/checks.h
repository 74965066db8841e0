// lidcal::place: what a placed and fitted rig must do on its mesh (issue 16's
// bars), checked by driving the mesh across the fitted gaze range.
#pragma once

#include <string>
#include <vector>

#include "lidcal/fit/fit.h"
#include "lidcal/fit/rig.h"
#include "lidcal/place/place.h"

namespace lidcal::place {

struct LidCheck {
  std::string muscle;              // "right_upper", ...
  bool feature_on_margin = false;  // the feature point is one of the lid's margin vertices
  double dy_error_mm = 0;          // largest |deformed − measured| tip dy at the table's angles
  int against_tip = 0;             // margin vertex-angles moving against the tip (vertically)
  double largest_spike_mm = 0;     // largest |d_i − (d_{i−1} + d_{i+1}) / 2| along the margin
  int largest_spike_vertex = -1;   // where (vertex index), and at which angle
  double largest_spike_gaze_deg = 0;
};

struct EyeCheck {
  std::string side;        // "right", "left"
  int inside_eyeball = 0;  // lid vertex-angles that go inside the eyeball (from outside it)
  int inverted = 0;        // angles at which the upper margin dips under the lower somewhere
};

struct PlacementCheck {
  std::vector<LidCheck> lids;
  std::vector<EyeCheck> eyes;
  double gaze_lo_deg = 0, gaze_hi_deg = 0;
};

// Measured tip dy per muscle name: (gaze deg, dy mm) rows.
using MeasuredDy = std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>>;

// The fit's observations of `measured`: dy only (no dx measured).
std::vector<fit::Observation> DyObservations(const MeasuredDy& measured);

// Drives `mesh` with `rig` (no eyeball projection) from the table's lowest to
// highest angle in 1° steps. `measured_dy_mm` gives, per muscle name, the
// measured dy at each table angle (gaze → dy) the fit was given.
PlacementCheck CheckPlacement(const fit::Rig& rig, const MeshTopology& mesh,
                              const PlaceResult& placed, const MeasuredDy& measured_dy_mm);

}  // namespace lidcal::place
