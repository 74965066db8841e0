// lidcal::measure: a session's photos measured, registered to the 0° photo
// on the skin, checked against their gaze, and their displacements in mm
// (MeasureSession).
#include "lidcal/measure/measure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "close_up_readings.h"
#include "gaze.h"
#include "measure_eye.h"

namespace lidcal::measure {

using detail::IrisHint;
using detail::MeasureEye;

namespace {

// A session band this much from the 0° photo's has the photos that used the
// 0° photo's measured again (under half a pixel, the margin moves less than
// its sampling).
constexpr double kMinBandChangePx = 0.5;

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The part of the face that moves with the gaze, per found eye: lids, lashes
// and fissure (photo pixels). Round the iris, and out to the canthi found
// (in side gaze the iris lies near one canthus, the fissure's other end over
// 3.4 radii from it).
cv::Rect MovingBox(const EyeMeasurement& e) {
  const double r = e.iris.radius_px;
  const cv::Point2d c = e.iris.center_px;
  double left = c.x - 3.4 * r, right = c.x + 3.4 * r;
  if (e.lids.upper.found && e.lids.lower.found) {
    for (const cv::Point2d& k : e.lids.canthus_px) {
      left = std::min(left, k.x - 0.6 * r);
      right = std::max(right, k.x + 0.6 * r);
    }
  }
  return cv::Rect(cv::Point(static_cast<int>(left), static_cast<int>(c.y - 2.6 * r)),
                  cv::Point(static_cast<int>(right), static_cast<int>(c.y + 1.9 * r)));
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

}  // namespace

namespace {

// An upright eye's canthal tilt: the line through its canthi lies within
// about 5° of level (the lateral canthus a little higher, by a few degrees
// in most adults). A close-up whose canthi lie tilted more shows a rolled
// head. The roll is measured again in the frame turned by it, since the lids
// traced in a level frame meet about halfway between the two (on the
// clinical close-ups turned 15°, their canthal line lay 7-8° off), at most
// this many times, while the line moves on by more than the tilt.
constexpr double kCanthalTiltDeg = 5;
constexpr int kCloseUpRollSteps = 3;

// The line through the found eye's canthi in a close-up, degrees in the photo
// (y down, as LidOptions::head_roll_deg); NAN when its lids do not meet.
double CanthalTiltDeg(const PhotoMeasurement& p) {
  for (const EyeMeasurement& e : p.eyes) {
    if (!e.found || !e.lids.upper.found || !e.lids.lower.found) continue;
    const cv::Point2d d = e.lids.canthus_px[1] - e.lids.canthus_px[0];
    return std::atan2(d.y, d.x) * 180 / CV_PI;
  }
  return NAN;
}

// The board plane's scale at photo pixel `px`, mm per px (vertically).
double MmPerPxAt(const calib::PlaneMm& plane, const cv::Point2d& px) {
  return cv::norm(plane.FromPx(px + cv::Point2d(0, 1)) - plane.FromPx(px));
}

// The head's axes on the board plane: x along the line through both pupils in
// the 0° photo (`ref`; in a one-eye close-up, the line at `roll_deg` through
// its pupil), y up, when the head is rolled (`roll_deg` not 0); the plane's
// own (the image's x and y) otherwise.
struct HeadAxes {
  double cos_roll = 1, sin_roll = 0;
  cv::Point2d Of(const cv::Point2d& mm) const {
    return {cos_roll * mm.x + sin_roll * mm.y, -sin_roll * mm.x + cos_roll * mm.y};
  }
};
HeadAxes HeadAxesOf(const calib::PlaneMm& plane, const PhotoMeasurement& ref, double roll_deg) {
  HeadAxes a;
  if (roll_deg == 0) return a;
  const EyeMeasurement &r = ref.eyes[kRight], &l = ref.eyes[kLeft];
  cv::Point2d d;
  if (r.found && l.found) {
    d = plane.FromPx(l.iris.pupil_center_px) - plane.FromPx(r.iris.pupil_center_px);
  } else {
    const EyeMeasurement& e = r.found ? r : l;
    if (!e.found) return a;
    d = CloseUpHeadHorizontalMm(plane, e.iris.pupil_center_px, e.iris.radius_px, roll_deg);
  }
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

cv::Point2d CloseUpHeadHorizontalMm(const calib::PlaneMm& plane, const cv::Point2d& pupil_px,
                                    double iris_radius_px, double roll_deg) {
  const double t = roll_deg * CV_PI / 180;
  const cv::Point2d along = 4 * iris_radius_px * cv::Point2d(std::cos(t), std::sin(t));
  return plane.FromPx(pupil_px + along) - plane.FromPx(pupil_px);
}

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
    } else if (!out.photos[ref].side_source.empty()) {
      // A close-up of one eye shows no pupil line: there the line through
      // its canthi, where the lids found meet, is the head's horizontal when
      // it is tilted by more than an upright eye's own canthal tilt.
      for (int step = 0; step < kCloseUpRollSteps; ++step) {
        const double tilt_deg = CanthalTiltDeg(out.photos[ref]);
        if (!(std::abs(tilt_deg - rolled.lids.head_roll_deg) >= kCanthalTiltDeg &&
              std::abs(tilt_deg) <= 45))
          break;
        const double before_deg = rolled.lids.head_roll_deg;
        rolled.lids.head_roll_deg = tilt_deg;  // measure_at reads it
        // The eye and its iris do not depend on the frame: only the lids are
        // traced again.
        PhotoMeasurement turned = out.photos[ref];
        detail::RemeasureCloseUp(photos[ref].grey, rolled, &turned);
        if (TipsFound(turned) < TipsFound(out.photos[ref])) {
          rolled.lids.head_roll_deg = before_deg;
          break;
        }
        out.head_roll_deg = tilt_deg;
        out.photos[ref] = std::move(turned);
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
  // The lower lid's band is the lid's own and the same at every gaze: the
  // session's is the median of the photos that measured one (the 0° photo's
  // alone can be off: on a rendered session with glasses glare, 0.1 px
  // against 2.2 px in the other photos). When the 0° photo measured none,
  // or one kMinBandChangePx or more from that median, the photos that
  // measured none are measured again with the median.
  for (size_t e = 0; e < 2; ++e) {
    std::vector<double> bands;
    for (const PhotoMeasurement& p : out.photos) {
      if (!std::isnan(p.eyes[e].lids.lower.band_px)) bands.push_back(p.eyes[e].lids.lower.band_px);
    }
    if (bands.empty()) continue;
    std::array<BandHint, 2> h;
    h[e] = hints[e];
    h[e].lower_px = Median(bands);
    if (hints[e].lower_px >= 0 && std::abs(h[e].lower_px - hints[e].lower_px) < kMinBandChangePx)
      continue;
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
  // A one-eye close-up measured alone: its lids are the median of three
  // readings (MeasureOptions::close_up_readings), before the warnings read
  // their confidences.
  if (options.close_up_readings && photos.size() == 1 && !rois[0] && !rois[1] &&
      out.eye_source == kCloseUpMethod) {
    MeasureOptions once = options;
    once.close_up_readings = false;
    const SessionPhoto& p = photos.front();
    detail::MedianOfCloseUpReadings(
        p.grey,
        [&](const cv::Mat& grey) {
          return MeasureSession({{p.file, p.gaze_deg, p.role, grey}}, rois, nullptr, once)
              .photos.front();
        },
        &out.photos.front());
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
  const HeadAxes axes = HeadAxesOf(*plane, out.photos[ref], out.head_roll_deg);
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

}  // namespace lidcal::measure
