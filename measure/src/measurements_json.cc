// lidcal::measure: a session's measurements as measurements.json
// (MeasurementsToJson).
#include "lidcal/measure/measure.h"

#include <cmath>

namespace lidcal::measure {

namespace {

OrderedJson Pt(const cv::Point2d& p, double unit = 1e-3) {
  return OrderedJson::array({RoundTo(p.x, unit), RoundTo(p.y, unit)});
}

OrderedJson LidToJson(const LidMargin& m) {
  OrderedJson j;
  if (m.found) {
    j["tip_px"] = Pt(m.tip_px);
    j["pupil_line_px"] = Pt(m.pupil_line_px);
  } else {
    j["tip_px"] = nullptr;
    j["pupil_line_px"] = nullptr;
    j["reason"] = m.reason;
  }
  OrderedJson contour = OrderedJson::array();
  if (m.found) {
    for (const cv::Point2d& p : m.contour_px) contour.push_back(Pt(p, 1e-2));
  }
  j["contour_px"] = contour;
  j["confidence"] = RoundTo(m.confidence, 1e-3);
  if (m.found) j["tip_sigma_px"] = Pt(m.tip_sigma_px);
  if (!std::isnan(m.band_px)) j["band_px"] = RoundTo(m.band_px, 1e-3);
  return j;
}

}  // namespace

OrderedJson MeasurementsToJson(const SessionMeasurement& m) {
  OrderedJson doc;
  doc["format"] = "lidcal.measurements/1";
  doc["eye_source"] = m.eye_source;
  doc["head_roll_deg"] = RoundTo(m.head_roll_deg, 1e-3);
  OrderedJson images = OrderedJson::array();
  for (const PhotoMeasurement& p : m.photos) {
    OrderedJson im;
    im["file"] = p.file;
    im["gaze_deg"] = p.gaze_deg;
    im["role"] = p.role;
    im["head_shift_px"] = Pt(p.head_shift_px);
    im["head_shift_score"] = RoundTo(p.head_shift_score, 1e-4);
    if (!p.side_source.empty()) im["side_source"] = p.side_source;
    OrderedJson eyes;
    for (size_t e = 0; e < 2; ++e) {
      const EyeMeasurement& eye = p.eyes[e];
      OrderedJson j;
      j["roi"] = {eye.roi.x, eye.roi.y, eye.roi.width, eye.roi.height};
      if (!eye.found) {
        j["pupil_px"] = nullptr;
        j["iris_radius_px"] = nullptr;
        j["reason"] = eye.reason;
        for (const char* lid : {"upper", "lower"})
          j[lid] = {{"tip_px", nullptr}, {"pupil_line_px", nullptr}, {"reason", eye.reason}};
      } else {
        j["pupil_px"] = Pt(eye.iris.pupil_center_px);
        j["iris_radius_px"] = RoundTo(eye.iris.radius_px, 1e-3);
        j["iris_confidence"] = RoundTo(eye.iris.confidence, 1e-3);
        if (!std::isnan(eye.gaze_estimated_deg)) {
          j["gaze_estimated_deg"] = RoundTo(eye.gaze_estimated_deg, 1e-2);
          j["gaze_estimated_sigma_deg"] = RoundTo(eye.gaze_estimated_sigma_deg, 1e-2);
        }
        j["upper"] = LidToJson(eye.lids.upper);
        j["lower"] = LidToJson(eye.lids.lower);
        if (eye.lids.upper.found && eye.lids.lower.found) {
          j["medial_canthus_px"] = Pt(eye.medial_canthus_px);
          j["lateral_canthus_px"] = Pt(eye.lateral_canthus_px);
        }
      }
      eyes[EyeName(static_cast<EyeSide>(e))] = j;
    }
    im["eyes"] = eyes;
    images.push_back(im);
  }
  doc["images"] = images;
  if (!m.displacements.empty()) {
    OrderedJson ds = OrderedJson::array();
    for (const Displacement& d : m.displacements) {
      OrderedJson j;
      j["gaze_deg"] = d.gaze_deg;
      j["role"] = d.role;
      j["photos"] = d.photos;
      for (size_t e = 0; e < 2; ++e) {
        for (size_t l = 0; l < 2; ++l) {
          const std::string key = std::string(EyeName(static_cast<EyeSide>(e))) + "_" +
                                  LidName(static_cast<LidSide>(l));
          if (d.mm[e][l]) {
            j[key + "_mm"] = Pt(*d.mm[e][l], 1e-4);
            j[key + "_sigma_mm"] = Pt(d.sigma_mm[e][l], 1e-4);
            if (d.photos > 1) j[key + "_spread_mm"] = Pt(d.spread_mm[e][l], 1e-4);
          } else {
            j[key + "_mm"] = nullptr;
            j[key + "_reason"] = d.reason[e][l];
          }
        }
      }
      ds.push_back(j);
    }
    doc["displacements"] = ds;
  }
  if (!std::isnan(m.eye_rotation_radius_mm)) {
    doc["gaze_check"] = {
        {"eye_rotation_radius_mm", RoundTo(m.eye_rotation_radius_mm, 1e-3)},
        {"eye_rotation_radius_sigma_mm", RoundTo(m.eye_rotation_radius_sigma_mm, 1e-3)},
        {"model",
         "pupil rise = R sin(gaze), R fitted per session (Cauchy loss, "
         "prior 10 +- 1.5 mm)"}};
  }
  doc["warnings"] = m.warnings;
  return doc;
}

}  // namespace lidcal::measure
