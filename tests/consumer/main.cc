// Links the installed stage libraries and uses one function of each: the
// calibration and measure options' validation, and a Ceres fit of one muscle.
#include <cstdio>
#include <string>

#include "lidcal/calib/calib.h"
#include "lidcal/core/version.h"
#include "lidcal/fit/fit.h"
#include "lidcal/measure/measure.h"

int main() {
  std::string why;
  if (!lidcal::calib::CalibOptions{}.IsValid(&why))
    return std::printf("calib: %s\n", why.c_str()), 1;
  if (!lidcal::measure::MeasureOptions{}.IsValid(&why))
    return std::printf("measure: %s\n", why.c_str()), 1;
  lidcal::fit::RigDefinition def;
  lidcal::fit::MuscleDef m;
  m.name = "right_upper";
  m.geometry.center = m.geometry.v0 = {0, 5, 10};
  m.geometry.v1 = {0, 15, 4};
  m.geometry.inner_radii = {10, 3, 6};
  m.geometry.outer_radii = {16, 7, 10};
  m.feature_point = {0, 4, 10.5};
  def.muscles.push_back(m);
  lidcal::fit::Observation o;
  o.muscle = "right_upper";
  o.gaze_deg = 15;
  o.d_mm = {0, 2.1};
  o.has_x = false;
  const lidcal::fit::FitResult r = lidcal::fit::FitRig(def, {o});
  if (!r.ok) return std::printf("fit: %s\n", r.reason.c_str()), 1;
  std::printf("lidcal %s: k(+15 deg) = %.4f, dy residual %.2e mm\n", lidcal::kVersion,
              r.rig.muscles[0].table.back().k, r.residual_dy_rms_mm);
  return r.residual_dy_rms_mm < 1e-6 ? 0 : 1;
}
