// lidcal::measure: one photo measured, its eyes found or given (MeasurePhoto).
#include "lidcal/measure/measure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "lid_recheck.h"
#include "measure_eye.h"
#include "resample.h"

namespace lidcal::measure {

using detail::IrisHint;
using detail::MeasureEye;

namespace {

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

}  // namespace

namespace detail {

namespace {

// The copy of the photo an eye is measured on (MeasureEye): the photo itself,
// or the region around the ROI resampled `f` times; `offset` is the region's
// corner in the photo.
struct EyeWork {
  cv::Mat work;
  cv::Rect work_roi;
  double f = 1;
  cv::Point2d offset{0, 0};

  cv::Point2d Back(const cv::Point2d& p) const {
    return f == 1 ? p : detail::Unscale(p, f) + offset;
  }
  cv::Point2d To(const cv::Point2d& p) const { return f == 1 ? p : detail::Rescale(p - offset, f); }
};

EyeWork WorkCopy(const cv::Mat& grey, const cv::Rect& roi, const MeasureOptions& options) {
  EyeWork w;
  w.work = grey;
  w.work_roi = roi;
  if (roi.width < options.min_eye_width_px || roi.width > options.max_eye_width_px) {
    w.f = roi.width < options.min_eye_width_px
              ? std::min(options.max_upsample,
                         static_cast<double>(options.min_eye_width_px) / roi.width)
              : static_cast<double>(options.max_eye_width_px) / roi.width;
    const double f = w.f;
    const cv::Rect crop =
        cv::Rect(roi.x - roi.width / 2, roi.y - roi.height, 2 * roi.width, 3 * roi.height) &
        cv::Rect(0, 0, grey.cols, grey.rows);
    cv::resize(grey(crop), w.work, cv::Size(), f, f, f > 1 ? cv::INTER_CUBIC : cv::INTER_AREA);
    w.offset = crop.tl();
    w.work_roi =
        cv::Rect(static_cast<int>((roi.x - crop.x) * f), static_cast<int>((roi.y - crop.y) * f),
                 static_cast<int>(roi.width * f), static_cast<int>(roi.height * f)) &
        cv::Rect(0, 0, w.work.cols, w.work.rows);
  }
  return w;
}

// The lids of an eye whose iris (in the work copy's pixels) is found, and
// every result mapped back to photo pixels (MeasureEye, RemeasureLids).
void LidsOfEye(const EyeWork& w, size_t e, const MeasureOptions& options, BandHint band_hint,
               IrisResult iris, EyeMeasurement* eye) {
  const cv::Mat& work = w.work;
  const double f = w.f;
  const auto back = [&](const cv::Point2d& p) { return w.Back(p); };
  LidOptions lid_options = options.lids;
  lid_options.lower_band_px = band_hint.lower_px >= 0 ? band_hint.lower_px * f : -1;
  lid_options.upper_band_px = band_hint.upper_px >= 0 ? band_hint.upper_px * f : -1;
  // Too few photo pixels for the lid's structures (lash band, skin edge) to be
  // apart: one path, the strongest.
  if (iris.radius_px / f < options.min_hypotheses_iris_px) lid_options.hypotheses = 1;
  EyeLids lids = FindLids(work, iris, lid_options);
  if (options.recheck_scale > 0)
    detail::RecheckLids(work, iris, lid_options, options.recheck_scale, &lids);
  // Back to photo pixels.
  iris = detail::MappedIris(iris, back, [f](double v) { return v / f; });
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

}  // namespace

void MeasureEye(const cv::Mat& grey, size_t e, const MeasureOptions& options, BandHint band_hint,
                EyeMeasurement* eye, const IrisHint* hint_in) {
  const double radius_hint_px = hint_in ? hint_in->radius_px : 0;
  const EyeWork w = WorkCopy(grey, eye->roi, options);
  const cv::Mat& work = w.work;
  const cv::Rect& work_roi = w.work_roi;
  const double f = w.f;
  const cv::Point2d offset = w.offset;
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
      return detail::Unscale(p, g) + cv::Point2d(work_roi.tl());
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
          iris.center_px = detail::Rescale(hint_in->center_px - offset, f);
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
  LidsOfEye(w, e, options, band_hint, iris, eye);
}

void RemeasureLids(const cv::Mat& grey, size_t e, const MeasureOptions& options, BandHint band_hint,
                   EyeMeasurement* eye) {
  if (!eye->found || !eye->iris.found) return;
  const EyeWork w = WorkCopy(grey, eye->roi, options);
  // Photo pixels, to the work copy's.
  const IrisResult iris = detail::MappedIris(
      eye->iris, [&](const cv::Point2d& p) { return w.To(p); }, [&](double v) { return v * w.f; });
  eye->reason.clear();
  eye->lids = EyeLids{};
  eye->medial_canthus_px = eye->lateral_canthus_px = cv::Point2d();
  LidsOfEye(w, e, options, band_hint, iris, eye);
}

void RemeasureCloseUp(const cv::Mat& grey, const MeasureOptions& options, PhotoMeasurement* m) {
  for (size_t side = 0; side < 2; ++side) {
    EyeMeasurement& eye = m->eyes[side];
    if (!eye.found) continue;
    // Measured as the right eye, then named (MeasureOneEye).
    RemeasureLids(grey, kRight, options, BandHint{}, &eye);
    if (side == kLeft) std::swap(eye.medial_canthus_px, eye.lateral_canthus_px);
  }
}

}  // namespace detail

namespace {

// Reports eye `e` of a pair not found, its iris implausible against the
// other's (the eyes `d_px` apart); `more` ends the reason. The iris found
// stays in the result (the other eye's reason names its radius).
void DropImplausibleIris(size_t e, const MeasureOptions& options, double d_px,
                         const std::string& more, std::array<EyeMeasurement, 2>* eyes) {
  EyeMeasurement& eye = (*eyes)[e];
  char why[160];
  std::snprintf(why, sizeof why,
                "iris not plausible: radius %.1f px against the other eye's %.1f px (ratio over "
                "max_iris_ratio %.2f), the eyes %.1f px apart",
                eye.iris.radius_px, (*eyes)[1 - e].iris.radius_px, options.max_iris_ratio, d_px);
  eye.found = false;
  eye.reason = why + more;
  eye.lids = EyeLids{};
  eye.medial_canthus_px = eye.lateral_canthus_px = cv::Point2d();
}

// Both irises found but of very different sizes: at least one is wrong (a
// dark canthus, a brow, a nostril, a catchlight or an iris pattern taken for
// the iris). When the eyes' distance is implausible for one radius only, that
// eye is measured again with its iris sought at the other's size (within 15 %),
// or, when no limbus of that size is seen, centred on the region's darkest
// disc of that size, and kept. Otherwise the eye whose distance is
// implausible is dropped. When the distance does not tell them apart, the eye
// whose iris has less of its limbus seen (IrisResult::confidence) is dropped
// and the other kept (a hand over one eye: the circle found on it holds less
// limbus than the open eye's iris); both when the two have as much. Such an
// eye is not measured again at the other's size: measured both ways, a circle
// on a hand would pass for the iris.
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
  if (bad[0] == bad[1]) {
    const double ca = a.iris.confidence, cb = b.iris.confidence;
    bad = {!(ca > cb), !(cb > ca)};
    if (bad[0] != bad[1]) {
      const size_t e = bad[0] ? 0 : 1;
      char seen[96];
      std::snprintf(seen, sizeof seen,
                    ", and %.0f %% of its limbus seen against the other's %.0f %%",
                    100 * (*eyes)[e].iris.confidence, 100 * (*eyes)[1 - e].iris.confidence);
      DropImplausibleIris(e, options, d, seen, eyes);
      return;
    }
  }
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
  for (size_t e = 0; e < 2; ++e)
    if (bad[e]) DropImplausibleIris(e, options, d, "", eyes);  // the iris itself stays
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
    one.eye_source = kCloseUpMethod;  // if it wins, the close-up found the eye
    MeasureOneEye(grey, loc.close_up_roi, loc, options, band_hint, &one);
    const int a = TipsFound(one), b = TipsFound(m);
    if (a > b || (a == b && a > 0 && !loc.face_seen && loc.close_up_holds_pair)) return one;
  }
  return m;
}

}  // namespace lidcal::measure
