// lidcal::measure: the measure options' validation and their record in
// measurements.json, and the names and counts measure.h declares.
#include "lidcal/measure/measure.h"

#include <string>

namespace lidcal::measure {

bool HeadMotionOptions::IsValid(std::string* why) const {
  if (!(max_shift_r > 0 && max_shift_r <= 5)) {
    if (why) *why = "max_shift_r must be in (0, 5]";
    return false;
  }
  return true;
}

bool MeasureOptions::IsValid(std::string* why) const {
  std::string w;
  const auto fail = [&](const char* field) {
    if (why) *why = std::string(field) + ": " + w;
    return false;
  };
  if (!finder.IsValid(&w)) return fail("finder");
  if (!iris.IsValid(&w)) return fail("iris");
  if (!lids.IsValid(&w)) return fail("lids");
  if (!head.IsValid(&w)) return fail("head_motion");
  if (!(tip_floor_px >= 0 && tip_floor_px < 100)) {
    w = "must be in [0, 100)";
    return fail("tip_floor_px");
  }
  if (!(gaze_pupil_sigma_px > 0 && gaze_pupil_sigma_px < 100)) {
    w = "must be in (0, 100)";
    return fail("gaze_pupil_sigma_px");
  }
  if (!(gaze_tolerance_deg > 0 && gaze_tolerance_deg < 90)) {
    w = "must be in (0, 90)";
    return fail("gaze_tolerance_deg");
  }
  if (min_eye_width_px < 0 || min_eye_width_px > 2000) {
    w = "must be in [0, 2000]";
    return fail("min_eye_width_px");
  }
  if (!(min_fissure_px >= 0 && min_fissure_px < 1000)) {
    w = "must be in [0, 1000)";
    return fail("min_fissure_px");
  }
  if (!(min_hypotheses_iris_px >= 0 && min_hypotheses_iris_px < 1e4)) {
    w = "must be in [0, 10000)";
    return fail("min_hypotheses_iris_px");
  }
  if (!(max_iris_ratio >= 1 && max_iris_ratio <= 100)) {
    w = "must be in [1, 100]";
    return fail("max_iris_ratio");
  }
  if (!(max_eye_distance_r > 0 && max_eye_distance_r <= 1000)) {
    w = "must be in (0, 1000]";
    return fail("max_eye_distance_r");
  }
  if (!(min_eye_distance_r >= 0 && min_eye_distance_r < max_eye_distance_r)) {
    w = "must be in [0, max_eye_distance_r)";
    return fail("min_eye_distance_r");
  }
  if (!(level_roll_deg >= 0 && level_roll_deg <= 45)) {
    w = "must be in [0, 45]";
    return fail("level_roll_deg");
  }
  if (max_eye_width_px < std::max(1, min_eye_width_px) || max_eye_width_px > 100000) {
    w = "must be in [max(1, min_eye_width_px), 100000]";
    return fail("max_eye_width_px");
  }
  if (!(max_upsample >= 1 && max_upsample <= 16)) {
    w = "must be in [1, 16]";
    return fail("max_upsample");
  }
  if (!(recheck_scale == 0 || (recheck_scale >= 0.3 && recheck_scale <= 0.95))) {
    w = "must be 0 (off) or in [0.3, 0.95]";
    return fail("recheck_scale");
  }
  if (!(low_confidence >= 0 && low_confidence <= 1)) {
    w = "must be in [0, 1]";
    return fail("low_confidence");
  }
  return true;
}

OrderedJson MeasureOptionsToJson(const MeasureOptions& o) {
  return {{"finder",
           {{"locator", o.finder.locator},
            {"cascade_dir", o.finder.cascade_dir},
            {"work_width_px", o.finder.work_width_px},
            {"side", o.finder.side}}},
          {"iris",
           {{"min_radius_frac", o.iris.min_radius_frac},
            {"max_radius_frac", o.iris.max_radius_frac},
            {"side_arc_deg", o.iris.side_arc_deg},
            {"side_arc_center_deg", o.iris.side_arc_center_deg},
            {"min_confidence", o.iris.min_confidence},
            {"alternate_min_confidence", o.iris.alternate_min_confidence},
            {"min_pupil_r", o.iris.min_pupil_r},
            {"max_pupil_r", o.iris.max_pupil_r},
            {"min_pupil_share", o.iris.min_pupil_share}}},
          {"lids",
           {{"half_width_r", o.lids.half_width_r},
            {"upper_from_r", o.lids.upper_from_r},
            {"upper_to_r", o.lids.upper_to_r},
            {"lower_from_r", o.lids.lower_from_r},
            {"lower_to_r", o.lids.lower_to_r},
            {"smooth_sigma_r", o.lids.smooth_sigma_r},
            {"max_slope", o.lids.max_slope},
            {"slope_penalty", o.lids.slope_penalty},
            {"lower_bending", o.lids.lower_bending},
            {"min_edge_share", o.lids.min_edge_share},
            {"hypotheses", o.lids.hypotheses},
            {"inner_support_share", o.lids.inner_support_share},
            {"fissure_edge_cost", o.lids.fissure_edge_cost},
            {"template_band_r", o.lids.template_band_r},
            {"hold_pins_min_iris_confidence", o.lids.hold_pins_min_iris_confidence},
            {"upper_typical_r", o.lids.upper_typical_r},
            {"upper_spread_r", o.lids.upper_spread_r},
            {"upper_ptotic_r", o.lids.upper_ptotic_r},
            {"lower_typical_r", o.lids.lower_typical_r},
            {"lower_spread_r", o.lids.lower_spread_r},
            {"upper_smooth_r", o.lids.upper_smooth_r},
            {"lower_smooth_r", o.lids.lower_smooth_r},
            {"tip_window_r", o.lids.tip_window_r},
            {"tip_reach_r", o.lids.tip_reach_r},
            {"min_fissure_r", o.lids.min_fissure_r},
            {"max_fissure_r", o.lids.max_fissure_r},
            {"max_upper_above_r", o.lids.max_upper_above_r},
            {"retracted_upper_above_r", o.lids.retracted_upper_above_r},
            {"retracted_fissure_r", o.lids.retracted_fissure_r},
            {"margin", o.lids.margin}}},
          {"head_motion", {{"enabled", o.head.enabled}, {"max_shift_r", o.head.max_shift_r}}},
          {"tip_floor_px", o.tip_floor_px},
          {"min_eye_width_px", o.min_eye_width_px},
          {"max_upsample", o.max_upsample},
          {"max_eye_width_px", o.max_eye_width_px},
          {"min_fissure_px", o.min_fissure_px},
          {"min_hypotheses_iris_px", o.min_hypotheses_iris_px},
          {"recheck_scale", o.recheck_scale},
          {"close_up_readings", o.close_up_readings},
          {"max_iris_ratio", o.max_iris_ratio},
          {"min_eye_distance_r", o.min_eye_distance_r},
          {"max_eye_distance_r", o.max_eye_distance_r},
          {"gaze_pupil_sigma_px", o.gaze_pupil_sigma_px},
          {"gaze_tolerance_deg", o.gaze_tolerance_deg},
          {"level_roll_deg", o.level_roll_deg},
          {"low_confidence", o.low_confidence}};
}

int TipsFound(const PhotoMeasurement& p) {
  int n = 0;
  for (const EyeMeasurement& e : p.eyes)
    n += (e.found && e.lids.upper.found) + (e.found && e.lids.lower.found);
  return n;
}

const char* EyeName(EyeSide side) { return side == kRight ? "right" : "left"; }
const char* LidName(LidSide lid) { return lid == kUpper ? "upper" : "lower"; }

}  // namespace lidcal::measure
