#include "lidcal/measure/measure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "gaze.h"

namespace lidcal::measure {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

OrderedJson Pt(const cv::Point2d& p, double unit = 1e-3) {
  return OrderedJson::array({RoundTo(p.x, unit), RoundTo(p.y, unit)});
}

// The part of the face that moves with the gaze, per found eye: lids, lashes
// and fissure (photo pixels).
cv::Rect MovingBox(const EyeMeasurement& e) {
  const double r = e.iris.radius_px;
  const cv::Point2d c = e.iris.center_px;
  return cv::Rect(cv::Point(static_cast<int>(c.x - 3.4 * r), static_cast<int>(c.y - 2.6 * r)),
                  cv::Point(static_cast<int>(c.x + 3.4 * r), static_cast<int>(c.y + 1.9 * r)));
}

struct Shift {
  bool ok = false;
  cv::Point2d px;
  double score = 0;
  std::string why;
};

// ECC translation of `photo` against `ref` on the skin (the eyes' moving boxes
// masked out), on a copy where the iris radius is about 40 px.
Shift HeadShift(const cv::Mat& ref, const cv::Mat& photo, const std::array<EyeMeasurement, 2>& eyes,
                const HeadMotionOptions& options) {
  Shift s;
  double r = 0;
  int n = 0;
  for (const EyeMeasurement& e : eyes) {
    if (e.found) {
      r += e.iris.radius_px;
      ++n;
    }
  }
  if (n == 0) {
    s.why = "no eye found in the 0° photo to register on";
    return s;
  }
  r /= n;
  const double scale = std::min(1.0, 40.0 / r);
  cv::Mat a, b;
  cv::resize(ref, a, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::resize(photo, b, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat mask(a.size(), CV_8U, cv::Scalar(255));
  for (const EyeMeasurement& e : eyes) {
    const cv::Rect box = e.found ? MovingBox(e) : e.roi;
    const cv::Rect small(
        cv::Point(static_cast<int>(box.x * scale), static_cast<int>(box.y * scale)),
        cv::Point(static_cast<int>(std::ceil(box.br().x * scale)),
                  static_cast<int>(std::ceil(box.br().y * scale))));
    mask(small & cv::Rect(0, 0, a.cols, a.rows)).setTo(0);
  }
  if (cv::countNonZero(mask) < 0.05 * static_cast<double>(mask.total())) {
    s.why = "too little skin outside the eyes to register on";
    return s;
  }
  cv::Mat warp = cv::Mat::eye(2, 3, CV_32F);
  try {
    s.score = cv::findTransformECC(
        a, b, warp, cv::MOTION_TRANSLATION,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5), mask, 5);
  } catch (const cv::Exception&) {
    s.why = "registration on the skin did not converge";
    return s;
  }
  s.px = cv::Point2d(warp.at<float>(0, 2), warp.at<float>(1, 2)) / scale;
  if (!(cv::norm(s.px) <= options.max_shift_r * r)) {
    s.why = "head shift beyond the limit (head_motion.max_shift_r)";
    return s;
  }
  s.ok = true;
  return s;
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

namespace {

// The size an eye's iris is expected at, px (MeasureEye): a close-up's as the
// locator found it, with its centre and share of rays, or the other eye's.
struct IrisHint {
  double radius_px = 0;
  bool has_center = false;
  cv::Point2d center_px;
  double confidence = 0;
};

// The disc of radius `radius_px` whose mean grey is the lowest within `roi` of
// `grey`, its centre at least `radius_px` inside the region (pixels brighter
// than the region's median count as the median: a catchlight does not push
// the disc off the iris). Not found when the region is smaller than the disc.
IrisResult DarkestDisc(const cv::Mat& grey, const cv::Rect& roi, double radius_px) {
  IrisResult out;
  const int rad = static_cast<int>(std::lround(radius_px));
  if (rad < 1 || roi.width < 2 * rad + 1 || roi.height < 2 * rad + 1) return out;
  cv::Mat region;
  grey(roi).convertTo(region, CV_32F);
  std::vector<float> values(region.begin<float>(), region.end<float>());
  std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2),
                   values.end());
  cv::min(region, values[values.size() / 2], region);
  cv::Mat disc = cv::Mat::zeros(2 * rad + 1, 2 * rad + 1, CV_32F);
  cv::circle(disc, cv::Point(rad, rad), rad, cv::Scalar(1), cv::FILLED);
  disc /= cv::sum(disc)[0];
  cv::Mat mean;
  cv::filter2D(region, mean, CV_32F, disc, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  const cv::Rect inner(rad, rad, region.cols - 2 * rad, region.rows - 2 * rad);
  cv::Point at;
  cv::minMaxLoc(mean(inner), nullptr, nullptr, &at, nullptr);
  out.found = true;
  out.center_px = cv::Point2d(at.x + inner.x + roi.x, at.y + inner.y + roi.y);
  out.radius_px = radius_px;
  out.pupil_center_px = out.center_px;
  out.confidence = 0;
  return out;
}

// Width of the reduced copy FindIris is tried on again when the full-resolution
// limbus gives no circle, px.
constexpr double kCoarseIrisWidthPx = 240;

// Iris and lids of one eye in its ROI. An eye whose ROI is narrower than
// options.min_eye_width_px is measured on an upsampled (bicubic) copy of the
// region around it, so that the finders' pixel-sized limits (1 px smoothing,
// 2 px peak search, a few columns per tip fit) stay small against the eye;
// one wider than options.max_eye_width_px on a reduced (area-averaged) copy,
// at the scale the finders were validated at. Every result is mapped back to
// photo pixels. `hint_in` (or null) is the iris's
// expected size: a close-up's as the locator found it (with its centre and
// share of rays, EyeLocation::close_up_*), or the other eye's.
void MeasureEye(const cv::Mat& grey, size_t e, const MeasureOptions& options, BandHint band_hint,
                EyeMeasurement* eye, const IrisHint* hint_in = nullptr) {
  const double radius_hint_px = hint_in ? hint_in->radius_px : 0;
  const cv::Rect roi = eye->roi;
  double f = 1;
  cv::Mat work = grey;
  cv::Rect work_roi = roi;
  cv::Point2d offset(0, 0);
  if (roi.width < options.min_eye_width_px || roi.width > options.max_eye_width_px) {
    f = roi.width < options.min_eye_width_px
            ? std::min(options.max_upsample,
                       static_cast<double>(options.min_eye_width_px) / roi.width)
            : static_cast<double>(options.max_eye_width_px) / roi.width;
    const cv::Rect crop =
        cv::Rect(roi.x - roi.width / 2, roi.y - roi.height, 2 * roi.width, 3 * roi.height) &
        cv::Rect(0, 0, grey.cols, grey.rows);
    cv::resize(grey(crop), work, cv::Size(), f, f, f > 1 ? cv::INTER_CUBIC : cv::INTER_AREA);
    offset = crop.tl();
    work_roi =
        cv::Rect(static_cast<int>((roi.x - crop.x) * f), static_cast<int>((roi.y - crop.y) * f),
                 static_cast<int>(roi.width * f), static_cast<int>(roi.height * f)) &
        cv::Rect(0, 0, work.cols, work.rows);
  }
  const auto back = [&](const cv::Point2d& p) {
    return f == 1 ? p : (p + cv::Point2d(0.5, 0.5)) / f - cv::Point2d(0.5, 0.5) + offset;
  };
  eye->found = false;
  eye->reason.clear();
  eye->iris_source.clear();
  eye->lids = EyeLids{};
  // A soft limbus, lashes over it, skin texture: at full resolution too few
  // rays may agree on one circle where a reduced copy (the ROI 240 px wide)
  // still shows it. That coarse iris places the lids' search; the pupil is
  // then taken concentric with it.
  const auto coarse_iris = [&](const IrisOptions& iris_options) {
    const double g = kCoarseIrisWidthPx / work_roi.width;
    cv::Mat small;
    cv::resize(work(work_roi), small, cv::Size(), g, g, cv::INTER_AREA);
    IrisResult coarse = FindIris(small, cv::Rect(0, 0, small.cols, small.rows), iris_options);
    if (!coarse.found) return coarse;
    const auto up = [&](const cv::Point2d& p) {
      return (p + cv::Point2d(0.5, 0.5)) / g - cv::Point2d(0.5, 0.5) + cv::Point2d(work_roi.tl());
    };
    coarse.center_px = up(coarse.center_px);
    coarse.radius_px /= g;
    coarse.pupil_found = false;
    coarse.pupil_center_px = coarse.center_px;
    coarse.pupil_radius_px = 0;
    for (cv::Point2d& p : coarse.limbus_px) p = up(p);
    return coarse;
  };
  IrisResult iris = FindIris(work, work_roi, options.iris);
  // The iris the locator found (radius_hint_px, measured on a copy about 240 px
  // wide, so within about 15 %): when the strongest circle in the ROI is of
  // another size, or none is clear, it is a light iris's pupil or its inner
  // pattern, or a soft limbus lost among the lid's edges; an iris sought at
  // the located size wins when one is found, at full resolution or on the
  // reduced copy.
  constexpr double kHintTolerance = 1.15;
  const double hint = radius_hint_px * f;
  if (hint > 0 &&
      (!iris.found || std::abs(std::log(iris.radius_px / hint)) > std::log(kHintTolerance))) {
    IrisOptions around = options.iris;
    around.min_radius_frac = hint / kHintTolerance / work_roi.width;
    around.max_radius_frac = std::min(0.49, hint * kHintTolerance / work_roi.width);
    if (around.IsValid(nullptr)) {
      // FindIris refines its circle from the coarse vote's radius, and may
      // leave the band it was given (to a pupil, or the lid's outline): a
      // circle outside it is not the close-up's iris sought. (At the other
      // eye's size such a circle stays, and CheckIrisPair judges the pair.)
      const auto of_the_size = [&](IrisResult found) {
        if (hint_in->has_center && found.found &&
            std::abs(std::log(found.radius_px / hint)) > std::log(kHintTolerance))
          found.found = false;
        return found;
      };
      IrisResult sized = of_the_size(FindIris(work, work_roi, around));
      if (!sized.found && work_roi.width > kCoarseIrisWidthPx)
        sized = of_the_size(coarse_iris(around));
      if (sized.found) {
        iris = sized;
      } else {
        // None of that size: the circle found in the region when more of its
        // rays agree than of the locator's, else the located circle itself,
        // at the reduced copy's precision. (A size without a centre, the
        // other eye's, leaves the circle found.)
        if (hint_in->has_center && (!iris.found || iris.confidence < hint_in->confidence)) {
          iris = IrisResult{};
          iris.found = true;
          iris.center_px =
              (hint_in->center_px - offset + cv::Point2d(0.5, 0.5)) * f - cv::Point2d(0.5, 0.5);
          iris.radius_px = hint;
          iris.confidence = hint_in->confidence;
          iris.pupil_center_px = iris.center_px;
        } else if (!hint_in->has_center) {
          // The other eye's size and no limbus of it here: the darkest disc of
          // that size in the region stands for the iris (no confidence of
          // its own).
          const IrisResult dark = DarkestDisc(work, work_roi, hint);
          if (dark.found) {
            iris = dark;
            eye->iris_source = "centred on the region's darkest disc of the other eye's size";
          }
        }
      }
    }
  }
  if (!iris.found && work_roi.width > 2 * kCoarseIrisWidthPx) {
    const IrisResult coarse = coarse_iris(options.iris);
    if (coarse.found) iris = coarse;
  }
  if (!iris.found) {
    eye->iris = iris;
    eye->reason = "iris not found: " + iris.reason;
    return;
  }
  LidOptions lid_options = options.lids;
  lid_options.lower_band_px = band_hint.lower_px >= 0 ? band_hint.lower_px * f : -1;
  lid_options.upper_band_px = band_hint.upper_px >= 0 ? band_hint.upper_px * f : -1;
  // Too few photo pixels for the lid's structures (lash band, skin edge) to be
  // apart: one path, the strongest.
  if (iris.radius_px / f < options.min_hypotheses_iris_px) lid_options.hypotheses = 1;
  EyeLids lids = FindLids(work, iris, lid_options);
  // Back to photo pixels.
  iris.center_px = back(iris.center_px);
  iris.radius_px /= f;
  iris.pupil_center_px = back(iris.pupil_center_px);
  iris.pupil_radius_px /= f;
  for (cv::Point2d& p : iris.limbus_px) p = back(p);
  for (LidMargin* m : {&lids.upper, &lids.lower}) {
    for (cv::Point2d& p : m->contour_px) p = back(p);
    m->tip_px = back(m->tip_px);
    m->pupil_line_px = back(m->pupil_line_px);
    m->tip_sigma_px /= f;
    m->band_px /= f;
    if (m->found) m->confidence = LidConfidence(m->quality, iris.radius_px);  // photo pixels
  }
  lids.upper_band_px /= f;
  for (cv::Point2d& p : lids.canthus_px) p = back(p);
  for (cv::Point2d& p : lids.limbus_crossing_px) p = back(p);
  // Too small an eye: its fissure measured under min_fissure_px, or (when a lid
  // is missing) an iris so small that even a wide-open fissure, about 2.1 iris
  // radii (12 mm), would be.
  constexpr double kWidestFissureR = 2.1;
  char too_small[160] = "";
  if (lids.upper.found && lids.lower.found) {
    const double fissure_px = lids.lower.pupil_line_px.y - lids.upper.pupil_line_px.y;
    if (fissure_px < options.min_fissure_px)
      std::snprintf(too_small, sizeof too_small,
                    "eye too small to measure: fissure %.1f px tall at the pupil line (under "
                    "min_fissure_px %.0f)",
                    fissure_px, options.min_fissure_px);
  } else if (kWidestFissureR * iris.radius_px < options.min_fissure_px) {
    std::snprintf(too_small, sizeof too_small,
                  "eye too small to measure: iris radius %.1f px, so its fissure is under "
                  "min_fissure_px %.0f",
                  iris.radius_px, options.min_fissure_px);
  }
  if (too_small[0]) {
    for (LidMargin* m : {&lids.upper, &lids.lower}) {
      if (m->found) m->reason = too_small;  // a lid not found keeps its own reason
      m->found = false;
      m->confidence = 0;
    }
    lids.lower.band_px = lids.upper_band_px = NAN;  // no hint for the other photos either
  }
  eye->iris = iris;
  eye->lids = lids;
  eye->found = true;
  if (lids.upper.found && lids.lower.found) {
    // canthus_px is [image left, image right]; the right eye's medial corner
    // is on the image right (toward the nose), the left eye's on the image left.
    eye->medial_canthus_px = lids.canthus_px[e == kRight ? 1 : 0];
    eye->lateral_canthus_px = lids.canthus_px[e == kRight ? 0 : 1];
  }
}

// Both irises found but of very different sizes: at least one is wrong (a
// dark canthus, a brow, a nostril, a catchlight or an iris pattern taken for
// the iris). When the eyes' distance is implausible for one radius only, that
// eye is measured again with its iris sought at the other's size (within 15 %),
// or, when no limbus of that size is seen, centred on the region's darkest
// disc of that size, and kept. Otherwise the eye whose distance is
// implausible is dropped; both when the distance does not tell them apart
// (such a pair measured both ways lets a circle on a hand pass for the iris).
void CheckIrisPair(const cv::Mat& grey, const MeasureOptions& options,
                   const std::array<BandHint, 2>& band_hint, std::array<EyeMeasurement, 2>* eyes) {
  EyeMeasurement& a = (*eyes)[0];
  EyeMeasurement& b = (*eyes)[1];
  if (!a.found || !b.found) return;
  const double ra = a.iris.radius_px, rb = b.iris.radius_px;
  const double ratio = std::max(ra, rb) / std::min(ra, rb);
  if (!(ratio > options.max_iris_ratio)) return;
  const double d = cv::norm(a.iris.center_px - b.iris.center_px);
  std::array<bool, 2> bad;
  for (size_t e = 0; e < 2; ++e) {
    const double q = d / (*eyes)[e].iris.radius_px;
    bad[e] = q < options.min_eye_distance_r || q > options.max_eye_distance_r;
  }
  if (bad[0] == bad[1]) bad = {true, true};
  for (size_t e = 0; e < 2; ++e) {
    if (!bad[e] || bad[1 - e]) continue;
    IrisHint hint;
    hint.radius_px = (*eyes)[1 - e].iris.radius_px;
    EyeMeasurement again;
    again.roi = (*eyes)[e].roi;
    MeasureEye(grey, e, options, band_hint[e], &again, &hint);
    const double r_again = again.iris.radius_px;
    if (again.found && std::max(r_again, hint.radius_px) / std::min(r_again, hint.radius_px) <=
                           options.max_iris_ratio) {
      char why[160];
      std::snprintf(why, sizeof why,
                    "sized as the other eye's (its own region's strongest circle, %.1f px, is "
                    "implausible against that eye's %.1f px)",
                    (*eyes)[e].iris.radius_px, hint.radius_px);
      again.iris_source = again.iris_source.empty() ? std::string(why)
                                                    : std::string(why) + ", " + again.iris_source;
      (*eyes)[e] = again;
      return;
    }
  }
  for (size_t e = 0; e < 2; ++e) {
    if (!bad[e]) continue;
    EyeMeasurement& eye = (*eyes)[e];
    char why[256];
    std::snprintf(why, sizeof why,
                  "iris not plausible: radius %.1f px against the other eye's %.1f px (ratio over "
                  "max_iris_ratio %.2f), the eyes %.1f px apart",
                  eye.iris.radius_px, (*eyes)[1 - e].iris.radius_px, options.max_iris_ratio, d);
    eye.found = false;
    eye.reason = why;
    eye.lids = EyeLids{};
    eye.medial_canthus_px = eye.lateral_canthus_px = cv::Point2d();
  }
}

// A close-up of one eye (LocateEyes' one_eye): measured in `roi`, its iris
// preferred at the size `located` gives it (see MeasureEye), named by
// EyeFinderOptions::side, else reported as the right eye (kSideUnknown).
void MeasureOneEye(const cv::Mat& grey, const cv::Rect& roi, const EyeLocation& located,
                   const MeasureOptions& options, const std::array<BandHint, 2>& band_hint,
                   PhotoMeasurement* m) {
  EyeMeasurement eye;
  eye.roi = roi;
  IrisHint hint;
  hint.radius_px = located.close_up_radius_px;
  hint.has_center = true;
  hint.center_px = located.close_up_center_px;
  hint.confidence = located.close_up_confidence;
  MeasureEye(grey, kRight, options, band_hint[0], &eye, &hint);  // named below
  EyeSide side = kRight;
  if (!options.finder.side.empty()) {
    side = options.finder.side == "left" ? kLeft : kRight;
    m->side_source = "--side";
  } else {
    m->side_source = kSideUnknown;
  }
  if (side == kLeft) std::swap(eye.medial_canthus_px, eye.lateral_canthus_px);
  m->eyes[side] = eye;
  m->eyes[1 - side] = EyeMeasurement{};
  m->eyes[1 - side].reason = "not in the photo";
}

}  // namespace

PhotoMeasurement MeasurePhoto(const cv::Mat& grey, const std::array<cv::Rect, 2>& rois,
                              const MeasureOptions& options,
                              const std::array<BandHint, 2>& band_hint) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("MeasureOptions: " + why);
  if (grey.empty() || grey.type() != CV_8UC1)
    throw std::invalid_argument("MeasurePhoto: expected a non-empty 8-bit grey photo");
  PhotoMeasurement m;
  std::array<cv::Rect, 2> use = rois;
  std::string locate_reason;
  EyeLocation loc;
  if (use[0].area() == 0 || use[1].area() == 0) {
    loc = LocateEyes(grey, options.finder);
    m.eye_source = loc.found ? loc.method : "not found: " + loc.reason;
    if (loc.found && loc.one_eye && use[0].area() == 0 && use[1].area() == 0) {
      MeasureOneEye(grey, loc.roi[0], loc, options, band_hint, &m);
      return m;
    }
    for (size_t e = 0; e < 2; ++e) {
      if (use[e].area() == 0 && loc.found) use[e] = loc.roi[e];
    }
    if (!loc.found) locate_reason = "eye not found: " + loc.reason;
  }
  // The two eyes are independent: one per core.
  cv::parallel_for_(
      cv::Range(0, 2),
      [&](const cv::Range& range) {
        for (int ei = range.start; ei < range.end; ++ei) {
          const size_t e = static_cast<size_t>(ei);
          EyeMeasurement& eye = m.eyes[e];
          eye.roi = use[e];
          if (use[e].area() == 0) {
            eye.reason = locate_reason;
            continue;
          }
          MeasureEye(grey, e, options, band_hint[e], &eye);
        }
      },
      2);
  CheckIrisPair(grey, options, band_hint, &m.eyes);
  // A pair with one iris confirmed may as well be a close-up of that one eye,
  // and so may a confirmed pair when no face was seen (LocateEyes'
  // close_up_roi): the reading that measures more lids wins; on a tie, the
  // close-up's when no face was seen and the close-up frames both of the
  // pair's eyes (a photo of one eye, whose "pair" is its iris or pupil and a
  // dark spot beside it), else the pair's.
  if (loc.close_up_roi.area() > 0 && use[0] == loc.roi[0] && use[1] == loc.roi[1]) {
    PhotoMeasurement one;
    one.eye_source = m.eye_source;
    MeasureOneEye(grey, loc.close_up_roi, loc, options, band_hint, &one);
    const int a = TipsFound(one), b = TipsFound(m);
    if (a > b || (a == b && a > 0 && !loc.face_seen && loc.close_up_holds_pair)) return one;
  }
  return m;
}

namespace {

// The board plane's scale at photo pixel `px`, mm per px (vertically).
double MmPerPxAt(const calib::PlaneMm& plane, const cv::Point2d& px) {
  return cv::norm(plane.FromPx(px + cv::Point2d(0, 1)) - plane.FromPx(px));
}

// The head's axes on the board plane: x along the line through both pupils in
// the 0° photo (`ref`), y up, when `rolled`; the plane's own (the image's x
// and y) otherwise.
struct HeadAxes {
  double cos_roll = 1, sin_roll = 0;
  cv::Point2d Of(const cv::Point2d& mm) const {
    return {cos_roll * mm.x + sin_roll * mm.y, -sin_roll * mm.x + cos_roll * mm.y};
  }
};
HeadAxes HeadAxesOf(const calib::PlaneMm& plane, const PhotoMeasurement& ref, bool rolled) {
  HeadAxes a;
  if (!rolled) return a;
  const cv::Point2d d = plane.FromPx(ref.eyes[kLeft].iris.pupil_center_px) -
                        plane.FromPx(ref.eyes[kRight].iris.pupil_center_px);
  const double n = cv::norm(d);
  if (!(n > 0)) return a;
  a.cos_roll = d.x / n;
  a.sin_roll = d.y / n;
  return a;
}

std::string Deg(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%+.1f°", v);
  return b;
}

// The gaze check (gaze.h): each photo's vertical gaze from its pupils' rise
// against the 0° photo `ref`, head motion removed; warnings for a photo whose
// estimate is off its label, or whose two eyes disagree, by more than the
// tolerance (and by more than twice the σ).
void CheckGaze(const calib::PlaneMm& plane, const HeadAxes& axes, size_t ref,
               const MeasureOptions& options, SessionMeasurement* out) {
  struct Source {
    size_t photo, eye;
  };
  std::vector<detail::GazeObservation> obs;
  std::vector<Source> from;
  const auto pupil_mm = [&](const PhotoMeasurement& p, size_t e) {
    return axes.Of(plane.FromPx(p.eyes[e].iris.pupil_center_px - p.head_shift_px));
  };
  for (size_t e = 0; e < 2; ++e) {
    const EyeMeasurement& zero = out->photos[ref].eyes[e];
    if (!zero.found) continue;
    const cv::Point2d at0 = pupil_mm(out->photos[ref], e);
    const double mm_per_px = MmPerPxAt(plane, zero.iris.pupil_center_px);
    for (size_t i = 0; i < out->photos.size(); ++i) {
      const PhotoMeasurement& p = out->photos[i];
      if (i == ref || !p.eyes[e].found) continue;
      obs.push_back({p.gaze_deg, pupil_mm(p, e).y - at0.y,
                     std::sqrt(2.0) * options.gaze_pupil_sigma_px * mm_per_px});
      from.push_back({i, e});
    }
    out->photos[ref].eyes[e].gaze_estimated_deg = 0;  // the reference, by definition
    out->photos[ref].eyes[e].gaze_estimated_sigma_deg = 0;
  }
  if (obs.empty()) return;
  const detail::GazeFit fit = detail::FitGaze(obs);
  out->eye_rotation_radius_mm = fit.radius_mm;
  out->eye_rotation_radius_sigma_mm = fit.radius_sigma_mm;
  for (size_t k = 0; k < obs.size(); ++k) {
    EyeMeasurement& eye = out->photos[from[k].photo].eyes[from[k].eye];
    eye.gaze_estimated_deg = fit.estimate_deg[k];
    eye.gaze_estimated_sigma_deg = fit.sigma_deg[k];
  }
  const double tol = options.gaze_tolerance_deg;
  for (size_t i = 0; i < out->photos.size(); ++i) {
    if (i == ref) continue;
    const PhotoMeasurement& p = out->photos[i];
    double dy = 0, est = 0, var = 0;
    int n = 0;
    for (size_t k = 0; k < obs.size(); ++k) {
      if (from[k].photo != i) continue;
      dy += obs[k].dy_mm;
      est += fit.estimate_deg[k];
      var += fit.sigma_deg[k] * fit.sigma_deg[k];
      ++n;
    }
    if (n == 0) continue;
    dy /= n;
    est /= n;
    const double sigma = std::sqrt(var) / n;
    char moved[96];
    std::snprintf(moved, sizeof moved, "%s %s %.1f mm",
                  n == 2 ? "the irises moved" : "the iris moved", dy >= 0 ? "up" : "down",
                  std::abs(dy));
    if (std::abs(est - p.gaze_deg) > std::max(tol, 2 * sigma)) {
      out->warnings.push_back(p.file + ": " + moved + ", as at about " + Deg(est) + "; labelled " +
                              Deg(p.gaze_deg) + " (gaze check)");
    }
    const EyeMeasurement &r = p.eyes[0], &l = p.eyes[1];
    if (n == 2) {
      const double diff = std::abs(r.gaze_estimated_deg - l.gaze_estimated_deg);
      if (diff >
          std::max(tol, 2 * std::hypot(r.gaze_estimated_sigma_deg, l.gaze_estimated_sigma_deg))) {
        char b[160];
        std::snprintf(b, sizeof b,
                      ": the right eye's gaze estimate (%+.1f°) and the left's (%+.1f°) differ "
                      "by %.1f° (gaze check)",
                      r.gaze_estimated_deg, l.gaze_estimated_deg, diff);
        out->warnings.push_back(p.file + b);
      }
    }
  }
}

}  // namespace

SessionMeasurement MeasureSession(const std::vector<SessionPhoto>& photos,
                                  const std::array<std::optional<cv::Rect>, 2>& rois,
                                  const calib::PlaneMm* plane, const MeasureOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("MeasureOptions: " + why);
  size_t ref = photos.size();
  for (size_t i = 0; i < photos.size(); ++i) {
    if (photos[i].grey.size() != photos.front().grey.size())
      throw std::invalid_argument("MeasureSession: photos of different sizes");
    if (photos[i].gaze_deg == 0 && ref == photos.size()) ref = i;
  }
  if (ref == photos.size()) throw std::invalid_argument("MeasureSession: no 0° photo");
  SessionMeasurement out;
  out.photos.resize(photos.size());

  // 1. Eyes in the 0° photo: the hints, or found.
  std::array<cv::Rect, 2> ref_rois{};
  bool all_hinted = true;
  for (size_t e = 0; e < 2; ++e) {
    if (rois[e])
      ref_rois[e] = *rois[e];
    else
      all_hinted = false;
  }

  // 2. The 0° photo, then the others with their head shift and the 0° photo's
  //    lid bands (BandHint) as hints.
  MeasureOptions rolled = options;  // with the head's roll, once measured
  const auto measure_at = [&](size_t i, const std::array<cv::Rect, 2>& r,
                              const std::array<BandHint, 2>& hints) {
    PhotoMeasurement pm = MeasurePhoto(photos[i].grey, r, rolled, hints);
    pm.file = photos[i].file;
    pm.gaze_deg = photos[i].gaze_deg;
    pm.role = photos[i].role;
    return pm;
  };
  out.photos[ref] = measure_at(ref, ref_rois, {});
  // The head's roll: the line through both pupils at 0° is its horizontal.
  // Rolled, the 0° photo is measured again in the head's frame, and so are the
  // others.
  {
    const EyeMeasurement &r = out.photos[ref].eyes[kRight], &l = out.photos[ref].eyes[kLeft];
    if (r.found && l.found) {
      const cv::Point2d d = l.iris.pupil_center_px - r.iris.pupil_center_px;
      const double roll_deg = std::atan2(d.y, d.x) * 180 / CV_PI;
      if (std::abs(roll_deg) > options.level_roll_deg && std::abs(roll_deg) <= 45) {
        rolled.lids.head_roll_deg = roll_deg;
        out.head_roll_deg = roll_deg;
        out.photos[ref] = measure_at(ref, ref_rois, {});
      }
    }
  }
  out.eye_source = all_hinted ? "manifest ROIs" : out.photos[ref].eye_source;
  if (!all_hinted && (rois[0] || rois[1])) out.eye_source = "manifest ROI + " + out.eye_source;
  std::array<cv::Rect, 2> found_rois;
  for (size_t e = 0; e < 2; ++e) found_rois[e] = out.photos[ref].eyes[e].roi;
  std::array<BandHint, 2> hints;
  for (size_t e = 0; e < 2; ++e) {
    const EyeLids& lids = out.photos[ref].eyes[e].lids;
    if (!std::isnan(lids.lower.band_px)) hints[e].lower_px = lids.lower.band_px;
    if (!std::isnan(lids.upper_band_px)) hints[e].upper_px = lids.upper_band_px;
  }
  std::vector<Shift> shifts(photos.size());
  for (size_t i = 0; i < photos.size(); ++i) {
    if (i == ref) continue;
    Shift s;
    if (options.head.enabled) {
      s = HeadShift(photos[ref].grey, photos[i].grey, out.photos[ref].eyes, options.head);
      if (!s.ok) {
        out.warnings.push_back(photos[i].file + ": head shift not measured (" + s.why +
                               "); taken as 0");
        s.px = cv::Point2d(0, 0);
      }
    }
    shifts[i] = s;
    std::array<cv::Rect, 2> r = found_rois;
    for (cv::Rect& q : r) {
      if (q.area() > 0) {
        q = (q + cv::Point(static_cast<int>(std::lround(s.px.x)),
                           static_cast<int>(std::lround(s.px.y)))) &
            cv::Rect(0, 0, photos[i].grey.cols, photos[i].grey.rows);
      }
    }
    out.photos[i] = measure_at(i, r, hints);
    out.photos[i].head_shift_px = s.px;
    out.photos[i].head_shift_score = s.score;
  }
  // When the 0° photo could not measure a band offset, take the median of the
  // others' and measure again the photos that had none.
  for (size_t e = 0; e < 2; ++e) {
    if (hints[e].lower_px >= 0) continue;
    std::vector<double> bands;
    for (const PhotoMeasurement& p : out.photos) {
      if (!std::isnan(p.eyes[e].lids.lower.band_px)) bands.push_back(p.eyes[e].lids.lower.band_px);
    }
    if (bands.empty()) continue;
    std::array<BandHint, 2> h;
    h[e] = hints[e];
    h[e].lower_px = Median(bands);
    for (size_t i = 0; i < photos.size(); ++i) {
      if (!out.photos[i].eyes[e].found || !std::isnan(out.photos[i].eyes[e].lids.lower.band_px))
        continue;
      EyeMeasurement& eye = out.photos[i].eyes[e];
      const std::string source = eye.iris_source;  // sought at the other eye's size
      IrisHint other;
      other.radius_px = out.photos[i].eyes[1 - e].iris.radius_px;
      MeasureEye(photos[i].grey, e, rolled, h[e], &eye, source.empty() ? nullptr : &other);
      eye.iris_source = source;
    }
  }
  for (const PhotoMeasurement& p : out.photos)
    for (size_t e = 0; e < 2; ++e) {
      if (p.eyes[e].found && !p.eyes[e].iris_source.empty())
        out.warnings.push_back(p.file + ": the " + EyeName(static_cast<EyeSide>(e)) +
                               " eye's iris was " + p.eyes[e].iris_source);
      // One warning per lid: its doubt, or what pulled its confidence under
      // options.low_confidence.
      for (size_t l = 0; l < 2; ++l) {
        const LidMargin& m = l == kUpper ? p.eyes[e].lids.upper : p.eyes[e].lids.lower;
        if (!p.eyes[e].found || !m.found) continue;
        const bool low = m.confidence < options.low_confidence;
        if (m.doubt.empty() && !low) continue;
        char conf[64];
        if (low)
          std::snprintf(conf, sizeof conf, "%.2f, under %.2f", m.confidence,
                        options.low_confidence);
        else
          std::snprintf(conf, sizeof conf, "%.2f", m.confidence);
        const std::string lid = p.file + ": the " + EyeName(static_cast<EyeSide>(e)) + " eye's " +
                                LidName(static_cast<LidSide>(l)) + " lid ";
        out.warnings.push_back(
            !m.doubt.empty() ? lid + "is doubtful (confidence " + conf + "): " + m.doubt
                             : lid + "has a low confidence (" + conf +
                                   "): " + ConfidenceWhy(m.quality, p.eyes[e].iris.radius_px) +
                                   "; check it on the overlay");
      }
    }
  if (!plane) return out;

  // 3. Displacements, in the head's axes on the board plane.
  const HeadAxes axes = HeadAxesOf(*plane, out.photos[ref], out.head_roll_deg != 0);
  const auto tip_mm = [&](const PhotoMeasurement& p, size_t e,
                          size_t l) -> std::optional<cv::Point2d> {
    const EyeMeasurement& eye = p.eyes[e];
    const LidMargin& m = l == kUpper ? eye.lids.upper : eye.lids.lower;
    if (!eye.found || !m.found) return std::nullopt;
    return axes.Of(plane->FromPx(m.tip_px - p.head_shift_px));
  };
  const double floor2 = options.tip_floor_px * options.tip_floor_px;
  const auto tip_sigma_mm = [&](const LidMargin& m) {
    const cv::Point2d s = m.tip_sigma_px;
    return cv::Point2d(std::sqrt(s.x * s.x + floor2), std::sqrt(s.y * s.y + floor2)) *
           MmPerPxAt(*plane, m.tip_px);
  };
  std::array<std::array<std::optional<cv::Point2d>, 2>, 2> zero;
  std::array<std::array<cv::Point2d, 2>, 2> zero_sigma;
  for (size_t e = 0; e < 2; ++e) {
    for (size_t l = 0; l < 2; ++l) {
      std::vector<double> xs, ys;
      for (const PhotoMeasurement& p : out.photos) {
        if (p.gaze_deg != 0) continue;
        if (auto t = tip_mm(p, e, l)) {
          xs.push_back(t->x);
          ys.push_back(t->y);
        }
      }
      if (!xs.empty()) zero[e][l] = cv::Point2d(Median(xs), Median(ys));
      const EyeMeasurement& eye = out.photos[ref].eyes[e];
      const LidMargin& m = l == kUpper ? eye.lids.upper : eye.lids.lower;
      if (m.found) zero_sigma[e][l] = tip_sigma_mm(m);
    }
  }
  std::map<std::pair<double, std::string>, std::vector<size_t>> groups;
  std::vector<std::pair<double, std::string>> order;
  for (size_t i = 0; i < out.photos.size(); ++i) {
    if (out.photos[i].gaze_deg == 0) continue;
    const auto key = std::make_pair(out.photos[i].gaze_deg, out.photos[i].role);
    if (!groups.count(key)) order.push_back(key);
    groups[key].push_back(i);
  }
  for (const auto& key : order) {
    Displacement d;
    d.gaze_deg = key.first;
    d.role = key.second;
    d.photos = static_cast<int>(groups[key].size());
    for (size_t e = 0; e < 2; ++e) {
      for (size_t l = 0; l < 2; ++l) {
        if (!zero[e][l]) {
          d.reason[e][l] = "not measured in the 0° photo";
          continue;
        }
        std::vector<double> xs, ys;
        cv::Point2d sigma2(0, 0);
        std::string reason;
        for (size_t i : groups[key]) {
          const PhotoMeasurement& p = out.photos[i];
          if (auto t = tip_mm(p, e, l)) {
            xs.push_back(t->x - zero[e][l]->x);
            ys.push_back(t->y - zero[e][l]->y);
            const LidMargin& m = l == kUpper ? p.eyes[e].lids.upper : p.eyes[e].lids.lower;
            const cv::Point2d s = tip_sigma_mm(m);
            sigma2 += cv::Point2d(s.x * s.x, s.y * s.y);
          } else if (reason.empty()) {
            const EyeMeasurement& eye = p.eyes[e];
            reason = p.file + ": " +
                     (!eye.found ? eye.reason
                                 : (l == kUpper ? eye.lids.upper.reason : eye.lids.lower.reason));
          }
        }
        if (xs.empty()) {
          d.reason[e][l] = reason;
          continue;
        }
        const double n = static_cast<double>(xs.size());
        d.mm[e][l] = cv::Point2d(Median(xs), Median(ys));
        const auto [xmin, xmax] = std::minmax_element(xs.begin(), xs.end());
        const auto [ymin, ymax] = std::minmax_element(ys.begin(), ys.end());
        d.spread_mm[e][l] = cv::Point2d((*xmax - *xmin) / 2, (*ymax - *ymin) / 2);
        const cv::Point2d z = zero_sigma[e][l];
        d.sigma_mm[e][l] = cv::Point2d(std::sqrt(sigma2.x / (n * n) + z.x * z.x +
                                                 d.spread_mm[e][l].x * d.spread_mm[e][l].x / n),
                                       std::sqrt(sigma2.y / (n * n) + z.y * z.y +
                                                 d.spread_mm[e][l].y * d.spread_mm[e][l].y / n));
      }
    }
    out.displacements.push_back(d);
  }
  CheckGaze(*plane, axes, ref, options, &out);
  return out;
}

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

cv::Mat DrawMeasurement(const cv::Mat& bgr, const PhotoMeasurement& m) {
  cv::Mat out = bgr.clone();
  const int t = std::max(1, std::min(out.cols, out.rows) / 500);
  const double font = std::max(0.3, std::min(out.cols, out.rows) / 1500.0);
  const int sh = 4;  // sub-pixel drawing: 1/16 px
  const auto P = [](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x) * 16)),
                     static_cast<int>(std::lround((p.y) * 16)));
  };
  for (const EyeMeasurement& eye : m.eyes) {
    if (eye.roi.area() > 0) cv::rectangle(out, eye.roi, {128, 128, 128}, t);
    if (!eye.found) {
      cv::putText(out, eye.reason.substr(0, 60),
                  eye.roi.tl() + cv::Point(4, static_cast<int>(30 * font)),
                  cv::FONT_HERSHEY_SIMPLEX, font, {0, 0, 255}, 1);
      continue;
    }
    cv::circle(out, P(eye.iris.center_px), static_cast<int>(eye.iris.radius_px * 16), {255, 128, 0},
               t, cv::LINE_AA, sh);
    if (eye.iris.pupil_found)
      cv::circle(out, P(eye.iris.pupil_center_px), static_cast<int>(eye.iris.pupil_radius_px * 16),
                 {255, 128, 0}, t, cv::LINE_AA, sh);
    cv::drawMarker(out, cv::Point(eye.iris.pupil_center_px), {255, 128, 0}, cv::MARKER_CROSS, 6 * t,
                   t);
    int row = 0;
    for (const LidMargin* lm : {&eye.lids.upper, &eye.lids.lower}) {
      const cv::Scalar colour =
          lm == &eye.lids.upper ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 220, 220);
      std::vector<cv::Point> poly;
      for (const cv::Point2d& p : lm->contour_px) poly.push_back(P(p));
      if (poly.size() > 1) cv::polylines(out, poly, false, colour, t, cv::LINE_AA, sh);
      if (lm->found) {
        cv::drawMarker(out, cv::Point(lm->tip_px), {0, 0, 255}, cv::MARKER_TILTED_CROSS, 10 * t, t);
        cv::drawMarker(out, cv::Point(lm->pupil_line_px), {255, 255, 255}, cv::MARKER_DIAMOND,
                       6 * t, t);
      } else {
        cv::putText(out, lm->reason.substr(0, 60),
                    eye.roi.tl() + cv::Point(4, static_cast<int>(30 * font * (row + 1))),
                    cv::FONT_HERSHEY_SIMPLEX, font, {0, 0, 255}, 1);
      }
      ++row;
    }
    if (eye.lids.upper.found && eye.lids.lower.found) {
      for (const cv::Point2d& c : {eye.medial_canthus_px, eye.lateral_canthus_px})
        cv::drawMarker(out, cv::Point(c), {255, 0, 255}, cv::MARKER_SQUARE, 6 * t, t);
    }
  }
  return out;
}

}  // namespace lidcal::measure
