#include "lidcal/measure/eyes.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "eye_pair.h"
#include "lidcal/measure/iris.h"
#include "resample.h"

namespace lidcal::measure {

using detail::kVerifyWidthPx;
using detail::Unscale;

namespace {

constexpr const char* kDefaultCascadeDir = "/usr/share/opencv4/haarcascades";

// How far the working copy is turned, either way, to level a rolled head for
// the face cascade and the pairs (each finds faces and level pairs to about
// 10-15 degrees of roll: turned by 25, heads rolled by about 10-40 degrees).
constexpr double kRolledViewDeg = 25;

// Whether the disc at `c` of radius `r` overlaps the rectangle `box`.
bool CircleTouchesRect(const cv::Point2d& c, double r, const cv::Rect& box) {
  const double nx = std::clamp(c.x, static_cast<double>(box.x), static_cast<double>(box.br().x));
  const double ny = std::clamp(c.y, static_cast<double>(box.y), static_cast<double>(box.br().y));
  return std::hypot(c.x - nx, c.y - ny) < r;
}

// The median grey level of `img` just outside a circle, at 1.1-1.3 radii on
// the sides, within 20 degrees of the horizontal. A narrow or ptotic fissure
// leaves the ring's parts farther from the horizontal on the lids' skin: within
// 45 degrees, a light iris's ring in such a fissure was no brighter than the
// iris outside its large pupil, and the iris was taken for the lids' outline
// (on rendered one-eye close-ups of narrow, hooded, ptotic and wide eyes, 36
// sessions x 5 gazes, 8 of 180 irises wrong with 45 degrees, 1 with 20; the
// clinical and face figures are unchanged).
double SideRingGrey(const cv::Mat& img, const cv::Point2d& c, double r) {
  std::vector<double> v;
  for (int side = 0; side < 2; ++side)
    for (int a = -20; a <= 20; a += 5) {
      const double t = (side == 0 ? a : 180 - a) * 3.14159265358979323846 / 180;
      for (double k = 1.1; k <= 1.31; k += 0.1) {
        const int x = static_cast<int>(std::lround(c.x + k * r * std::cos(t)));
        const int y = static_cast<int>(std::lround(c.y + k * r * std::sin(t)));
        if (x >= 0 && y >= 0 && x < img.cols && y < img.rows) v.push_back(img.at<uchar>(y, x));
      }
    }
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Whether the circle (c, r) can be an iris round the smaller one (ci, ri) as
// its pupil: the grey just outside it is clearly brighter, by more than 8 grey
// levels (skin or lid texture and noise move a ring's median by a few), as
// the sclera outside a limbus is than the iris outside a pupil. Skin outside
// the lids' outline round an iris is not.
bool BrighterOutside(const cv::Mat& img, const cv::Point2d& c, double r, const cv::Point2d& ci,
                     double ri) {
  return SideRingGrey(img, c, r) > SideRingGrey(img, ci, ri) + 8;
}

// A photo of one eye. Its iris is sought in radius bands 1.4 times apart
// (radius 4-25 % of the photo's width) on a copy kVerifyWidthPx wide, with an
// eye ROI's rays (centred below the horizontal: a close-up's upper lid often
// covers the iris's top and upper sides); a band searches the whole copy, so
// the iris is found wherever the close-up puts it. Each band is searched twice,
// with every edge voting for the centre and with the sides' edges voting
// (IrisOptions::side_votes): a large iris in a narrow fissure is found only
// the second way, a small or round one mostly the first. The circles found are
// weighed by the share of rays on them times their radius: a light iris's
// pupil, a catchlight or the dark pattern inside the iris is a smaller circle
// at the same or a lower share, and the limbus round it is the eye's iris.
// But a circle round a smaller one found (concentric, within 0.15 of its
// radius: a pupil lies within about 0.1 R of the limbus's centre; at most 0.75
// of its radius) is the iris round its pupil only when the grey just outside it is
// clearly brighter than just outside the smaller one (sclera outside the
// limbus, iris outside the pupil); where it is not, the smaller circle is the
// iris and the larger one the lids' or the eye socket's outline. (On the
// clinical development close-ups, bench/measure_clinical finds the iris the
// graders marked on 208 of 236 photos with both votes, on 200 with every edge
// voting alone and concentric taken within 0.3 R, and on 165 when the four
// strongest dark discs were each verified in their own region.)
std::optional<IrisResult> SingleIris(const cv::Mat& small, double scale) {
  const double f = std::min(1.0, kVerifyWidthPx / small.cols);
  cv::Mat copy;
  cv::resize(small, copy, cv::Size(), f, f, cv::INTER_AREA);
  if (copy.cols < 16 || copy.rows < 8) return std::nullopt;
  const double to_photo = f * scale;  // copy px per photo px
  std::vector<IrisResult> found;      // copy pixels
  for (double lo = 0.04; lo < 0.25; lo *= 1.4) {
    IrisOptions band;
    band.min_radius_frac = lo;
    band.max_radius_frac = std::min(0.25, 1.68 * lo);
    for (const bool sides : {false, true}) {
      band.side_votes = sides;
      const IrisResult iris = FindIris(copy, cv::Rect(0, 0, copy.cols, copy.rows), band);
      const double r = iris.radius_px / copy.cols;
      if (iris.found && r >= 0.04 && r <= 0.25) found.push_back(iris);
    }
  }
  const auto round_pupil = [&](const IrisResult& outer, const IrisResult& inner) {
    return cv::norm(inner.center_px - outer.center_px) < 0.15 * outer.radius_px &&
           inner.radius_px <= 0.75 * outer.radius_px;
  };
  const IrisResult* best = nullptr;
  for (const IrisResult& a : found) {
    bool is_iris = true;
    for (const IrisResult& b : found) {
      if (&a == &b || !round_pupil(a, b)) continue;
      if (!BrighterOutside(copy, a.center_px, a.radius_px, b.center_px, b.radius_px))
        is_iris = false;
    }
    if (!is_iris) continue;
    if (!best || a.confidence * a.radius_px > best->confidence * best->radius_px) best = &a;
  }
  if (!best) return std::nullopt;
  IrisResult out = *best;
  out.center_px = Unscale(out.center_px, to_photo);
  out.radius_px /= to_photo;
  out.pupil_center_px = out.center_px;  // only the iris is checked here
  out.pupil_radius_px = 0;
  out.pupil_found = false;
  out.limbus_px.clear();
  return out;
}

}  // namespace

bool EyeFinderOptions::IsValid(std::string* why) const {
  if (work_width_px < 120 || work_width_px > 4000) {
    if (why) *why = "work_width_px must be in [120, 4000]";
    return false;
  }
  if (!side.empty() && side != "right" && side != "left") {
    if (why) *why = "side must be right, left or empty, not \"" + side + "\"";
    return false;
  }
  if (locator != "auto" && locator != "own" && locator != "dlib") {
    if (why) *why = "locator must be auto, own or dlib, not \"" + locator + "\"";
    return false;
  }
  return true;
}

namespace {

// ROIs around dlib's eye landmarks, sized like the own finder's (from the
// distance between the eye centres).
EyeLocation LocateWithDlib(const cv::Mat& grey, const EyeFinderOptions& options) {
  EyeLocation loc;
  loc.method = "dlib landmarks";
  const FaceLandmarksResult r = DetectFaceLandmarks(grey, options.dlib_model);
  if (r.faces.empty()) {
    loc.reason = r.reason;
    return loc;
  }
  const FaceLandmarks& f = *std::max_element(
      r.faces.begin(), r.faces.end(),
      [](const FaceLandmarks& a, const FaceLandmarks& b) { return a.face.area() < b.face.area(); });
  for (size_t e = 0; e < 2; ++e) {
    cv::Point2d c(0, 0);
    for (size_t i = 36 + 6 * e; i < 42 + 6 * e; ++i) c += f.points[i];
    loc.center_px[e] = c / 6.0;
  }
  const double d = cv::norm(loc.center_px[1] - loc.center_px[0]);
  const cv::Rect photo(0, 0, grey.cols, grey.rows);
  for (size_t e = 0; e < 2; ++e) {
    const int w = static_cast<int>(std::lround(0.7 * d)),
              h = static_cast<int>(std::lround(0.48 * d));
    loc.roi[e] = cv::Rect(static_cast<int>(std::lround(loc.center_px[e].x - w / 2.0)),
                          static_cast<int>(std::lround(loc.center_px[e].y - h / 2.0)), w, h) &
                 photo;
  }
  loc.found = d > 4 && loc.roi[0].area() > 0 && loc.roi[1].area() > 0;
  if (!loc.found) loc.reason = "dlib's eye landmarks are degenerate";
  return loc;
}

EyeLocation LocateOwn(const cv::Mat& grey, const EyeFinderOptions& options);

}  // namespace

EyeLocation LocateEyes(const cv::Mat& grey, const EyeFinderOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("EyeFinderOptions: " + why);
  if (grey.type() != CV_8UC1)
    throw std::invalid_argument("LocateEyes: expected an 8-bit grey photo");
  if (options.locator == "dlib") return LocateWithDlib(grey, options);
  EyeLocation own = LocateOwn(grey, options);
  if (options.locator == "own" || !DlibAvailable()) return own;
  // A one-eye close-up with no face seen by the cascade may be a face the
  // cascade missed (a turned or small one) and a dark disc elsewhere in the
  // photo: a face dlib finds wins. (dlib's detector found no face in any of
  // the 236 clinical close-ups; it found Einstein's, whose photo's dark
  // corner had been taken for a close-up.) So may a face the cascade saw only
  // in a turned copy: on Einstein's photo, a false one with two dark discs
  // confirmed as irises.
  const bool bare_close_up = own.found && own.one_eye && !own.face_seen;
  const bool turned_face = own.found && own.method == kRolledFaceMethod;
  if (own.found && !bare_close_up && !turned_face) return own;
  EyeLocation d = LocateWithDlib(grey, options);
  if (d.found) return d;
  if (own.found) return own;
  own.reason += "; " + d.reason;
  return own;
}

namespace {

EyeLocation LocateOwn(const cv::Mat& grey, const EyeFinderOptions& options) {
  EyeLocation loc;
  if (grey.cols < 32 || grey.rows < 16) {
    loc.reason = "photo too small to find eyes in";
    return loc;
  }
  const double scale = std::min(1.0, static_cast<double>(options.work_width_px) / grey.cols);
  cv::Mat small;
  cv::resize(grey, small, cv::Size(), scale, scale, cv::INTER_AREA);

  // 1-4. The face's pair. A head rolled past about 10 degrees hides its face
  //      from the cascade and its eyes from the level pairs (or pairs one eye
  //      with a brow): the copy is also turned by kRolledViewDeg either way,
  //      and a face found there with its pair confirmed is taken when the
  //      cascade is surer of it than of any face upright (more windows
  //      merged: the face upright in its view). Otherwise the upright search
  //      stands (a photo of the eye region, a face with one eye seen). On the
  //      shared faces turned by 20, 25 and 30 degrees either way, the upright
  //      search alone located 18 of 132 eyes, with the turned copies 71.
  const std::filesystem::path cascade =
      std::filesystem::path(options.cascade_dir.empty() ? kDefaultCascadeDir
                                                        : options.cascade_dir) /
      "haarcascade_frontalface_default.xml";
  std::optional<cv::CascadeClassifier> face;
  std::error_code ec;
  if (std::filesystem::is_regular_file(cascade, ec)) {
    face.emplace();
    if (!face->load(cascade.string())) face.reset();
  }
  cv::CascadeClassifier* const face_cascade = face ? &*face : nullptr;
  detail::PairSearch found = detail::SearchPair(grey, small, scale, 0, face_cascade);
  if (found.face_found || !found.have_pair) {
    std::optional<detail::PairSearch> rolled;
    for (const double roll_deg : {kRolledViewDeg, -kRolledViewDeg}) {
      detail::PairSearch t = detail::SearchPair(grey, small, scale, roll_deg, face_cascade);
      if (t.face_found && t.have_pair &&
          (!found.face_found || t.face_windows > found.face_windows) &&
          (!rolled || t.face_windows > rolled->face_windows))
        rolled = std::move(t);
    }
    if (rolled) found = std::move(*rolled);
  }
  const bool face_found = found.face_found;
  loc.face_seen = face_found;
  loc.method = face_found ? "face cascade + iris pair" : "iris pair";
  if (found.roll_deg != 0) loc.method = kRolledFaceMethod;
  const double rmax = found.rmax;
  const bool have_pair = found.have_pair, have_one = found.have_one;
  const std::array<IrisResult, 2>& pair_iris = found.pair_iris;
  const double pair_d = found.pair_d;
  const std::array<cv::Point2d, 2>& one_centre = found.one_centre;
  const double one_d = found.one_d;
  const cv::Rect photo(0, 0, grey.cols, grey.rows);
  const auto roi_at = [&](cv::Point2d c, double d) { return detail::EyeRoi(grey, c, d); };
  // 5. A close-up of one eye: its iris is far larger than an eye-region
  //    photo's (radius 4-25 % of the photo's width against 2.5-7.5 %). One
  //    bigger than any iris of a pair wins over a pair with one iris confirmed,
  //    and, when the cascade saw no face, over a confirmed pair one of whose
  //    "irises" lies inside it at under 0.7 of its radius: that one is its
  //    pupil (a light iris's pupil is a dark disc with a limbus-like edge of
  //    its own, and a dark spot at a canthus makes it a pair). In a face, a
  //    dark eye socket round an iris looks the same. It is not the pupil
  //    when the grey outside the close-up's iris is not clearly brighter than
  //    outside it (as in SingleIris): then the close-up's "iris" is the
  //    outline of the lids round the pair's iris.
  const std::optional<IrisResult> one = SingleIris(small, scale);
  const auto is_its_pupil = [&](const IrisResult& in) {
    if (!one || face_found) return false;
    const double r = one->radius_px;
    return cv::norm(in.center_px - one->center_px) < 0.5 * r && in.radius_px < 0.7 * r &&
           BrighterOutside(grey, one->center_px, r, in.center_px, in.radius_px);
  };
  cv::Rect close_up;
  if (one) {
    const double r = one->radius_px;
    loc.close_up_radius_px = r;
    loc.close_up_center_px = one->center_px;
    loc.close_up_confidence = one->confidence;
    close_up =
        cv::Rect(static_cast<int>(std::lround(one->center_px.x - 3.6 * r)),
                 static_cast<int>(std::lround(one->center_px.y - 2.6 * r)),
                 static_cast<int>(std::lround(7.2 * r)), static_cast<int>(std::lround(5.2 * r))) &
        photo;
  }
  // With no face seen, a close-up iris over twice the radius of both irises
  // of a pair, on as large a share of its rays as theirs, is the eye: a
  // face's two irises have no eye of twice their size beside them, and the
  // pair is two dark spots of the close-up (lashes, moles, a canthus).
  const bool dwarfs_pair =
      have_pair && one && !face_found &&
      one->radius_px > 2 * std::max(pair_iris[0].radius_px, pair_iris[1].radius_px) &&
      one->confidence >= 0.5 * (pair_iris[0].confidence + pair_iris[1].confidence);
  if (have_pair && !dwarfs_pair && !is_its_pupil(pair_iris[0]) && !is_its_pupil(pair_iris[1])) {
    for (size_t e = 0; e < 2; ++e) {
      loc.center_px[e] = pair_iris[e].center_px;
      loc.roi[e] = roi_at(pair_iris[e].center_px, pair_d);
    }
    // With no face seen, a confirmed pair may still be a close-up's pupil or
    // iris and a dark spot beside it: the close-up is measured too.
    if (!face_found && one &&
        one->radius_px > 1.25 * std::max(pair_iris[0].radius_px, pair_iris[1].radius_px)) {
      loc.close_up_roi = close_up;
      loc.close_up_holds_pair =
          close_up.contains(pair_iris[0].center_px) && close_up.contains(pair_iris[1].center_px);
    }
    loc.found = true;
    return loc;
  }
  // A face seen, one of its irises confirmed, and a close-up "iris" that does
  // not touch the face's box: an eye close-up shows no face beside its eye,
  // so that disc is something else in the photo (a ball, a lamp). The face's
  // eyes are measured, and the close-up too (MeasurePhoto keeps the reading
  // that measures more lids).
  const bool face_beside_one = one && face_found && have_one &&
                               !CircleTouchesRect(found.ViewOf(one->center_px, scale),
                                                  one->radius_px * scale, found.face_box);
  if (one && !face_beside_one && (have_pair || !have_one || one->radius_px > 1.25 * rmax / scale)) {
    loc.center_px = {one->center_px, one->center_px};
    loc.roi = {close_up, cv::Rect()};
    loc.one_eye = true;
    loc.method = kCloseUpMethod;
    loc.found = true;
    return loc;
  }
  if (have_one) {
    for (size_t e = 0; e < 2; ++e) {
      loc.center_px[e] = one_centre[e];
      loc.roi[e] = roi_at(one_centre[e], one_d);
    }
    loc.method += " (one iris confirmed)";
    loc.close_up_roi = close_up;
    loc.close_up_holds_pair = close_up.contains(one_centre[0]) && close_up.contains(one_centre[1]);
    loc.found = true;
    return loc;
  }
  loc.reason = found.pairs == 0 ? "no eye found (" + std::to_string(found.candidates) +
                                      " iris-like dark discs, none side by side at a plausible "
                                      "distance, and no iris of a one-eye close-up)"
                                : "no eye found (" + std::to_string(found.tried) +
                                      " pairs of dark discs tried, none with an iris of the face's "
                                      "size, and no iris of a one-eye close-up)";
  return loc;
}

}  // namespace

}  // namespace lidcal::measure
