#include "eye_pair.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "lidcal/core/turn.h"
#include "lidcal/measure/eyes.h"
#include "resample.h"

namespace lidcal::measure::detail {

namespace {

struct Candidate {
  cv::Point2d p;  // view pixels
  double votes = 0;
};

// Radial-symmetry vote (see FindIris): strong edges vote into their dark side
// at radii [rmin, rmax], within `area`.
cv::Mat DarkDiscVotes(const cv::Mat& small, const cv::Rect& area, double rmin, double rmax) {
  cv::Mat blurred;
  cv::GaussianBlur(small, blurred, cv::Size(0, 0), std::max(1.0, rmin / 6));
  cv::Mat gx, gy, mag;
  cv::Sobel(blurred, gx, CV_32F, 1, 0, 3);
  cv::Sobel(blurred, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, mag);
  std::vector<float> values;
  for (int y = area.y; y < area.br().y; ++y)
    for (int x = area.x; x < area.br().x; ++x) values.push_back(mag.at<float>(y, x));
  cv::Mat votes = cv::Mat::zeros(small.size(), CV_32F);
  if (values.empty()) return votes;
  const auto q = values.begin() + static_cast<long>(values.size() * 9 / 10);
  std::nth_element(values.begin(), q, values.end());
  // Sobel units (8 × grey levels per px): an iris edge is tens of levels over a
  // pixel or two; noise on flat skin stays under this floor.
  const float strong = std::max(48.0f, *q);
  const double dr = std::max(0.5, (rmax - rmin) / 40);
  for (int y = area.y; y < area.br().y; ++y) {
    for (int x = area.x; x < area.br().x; ++x) {
      const float m = mag.at<float>(y, x);
      if (m < strong) continue;
      const double ux = gx.at<float>(y, x) / m, uy = gy.at<float>(y, x) / m;
      for (double r = rmin; r <= rmax; r += dr) {
        const int cx = static_cast<int>(std::lround(x - r * ux)),
                  cy = static_cast<int>(std::lround(y - r * uy));
        if (!area.contains(cv::Point(cx, cy))) break;
        votes.at<float>(cy, cx) += m / static_cast<float>(r);  // per unit of arc
      }
    }
  }
  cv::GaussianBlur(votes, votes, cv::Size(0, 0), std::max(1.0, rmin / 3));
  return votes;
}

std::vector<Candidate> Peaks(const cv::Mat& votes, double min_dist, size_t max_count) {
  cv::Mat dil;
  cv::dilate(
      votes, dil,
      cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * static_cast<int>(min_dist) + 1,
                                                            2 * static_cast<int>(min_dist) + 1)));
  std::vector<Candidate> out;
  for (int y = 0; y < votes.rows; ++y) {
    for (int x = 0; x < votes.cols; ++x) {
      const float v = votes.at<float>(y, x);
      if (v > 0 && v >= dil.at<float>(y, x)) out.push_back({cv::Point2d(x, y), v});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const Candidate& a, const Candidate& b) { return a.votes > b.votes; });
  if (out.size() > max_count) out.resize(max_count);
  return out;
}

// The locator's rays are centred on the horizontal, not below it as in an eye
// ROI: searched over a whole photo, the U of a closed lid's lash line or of a
// hairline against the forehead is dark inside with a bright edge below, and
// rays reaching down to 50° below the horizontal find those a circle (a shut
// eye was confirmed as an iris, and a hair bun as a close-up's iris).
IrisOptions LocatorIris() {
  IrisOptions o;
  o.side_arc_center_deg = 0;
  return o;
}

cv::Point2d Apply(const cv::Matx23d& m, const cv::Point2d& p) {
  return {m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2), m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2)};
}

}  // namespace

// The ROI is cut from the working copy when that still has half
// kVerifyWidthPx across (a large photo), else from the photo, so that a
// candidate's check costs the same whatever the photo's size.
IrisResult IrisIn(const cv::Mat& grey, const cv::Mat& small, double scale, cv::Rect roi) {
  roi &= cv::Rect(0, 0, grey.cols, grey.rows);
  if (roi.width < 16 || roi.height < 8) return {};
  const bool from_small = scale < 1 && roi.width * scale >= kVerifyWidthPx / 2;
  const double s = from_small ? scale : 1.0;  // source px per photo px
  const cv::Rect src = from_small ? cv::Rect(static_cast<int>(std::lround(roi.x * s)),
                                             static_cast<int>(std::lround(roi.y * s)),
                                             static_cast<int>(std::lround(roi.width * s)),
                                             static_cast<int>(std::lround(roi.height * s))) &
                                        cv::Rect(0, 0, small.cols, small.rows)
                                  : roi;
  const double f = kVerifyWidthPx / src.width;
  cv::Mat patch;
  cv::resize((from_small ? small : grey)(src), patch, cv::Size(), f, f,
             f < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
  IrisResult r = FindIris(patch, cv::Rect(0, 0, patch.cols, patch.rows), LocatorIris());
  if (!r.found) return r;
  r.center_px = Unscale(Unscale(r.center_px, f) + cv::Point2d(src.tl()), s);
  r.radius_px /= f * s;
  r.pupil_center_px = r.center_px;  // only the iris is checked here
  r.pupil_radius_px = 0;
  r.pupil_found = false;
  r.limbus_px.clear();
  return r;
}

cv::Point2d PairSearch::ViewOf(const cv::Point2d& photo_px, double scale) const {
  return Apply(view_from_small, Rescale(photo_px, scale));
}

PairSearch SearchPair(const cv::Mat& grey, const cv::Mat& small, double scale, double roll_deg,
                      cv::CascadeClassifier* face) {
  PairSearch out;
  out.roll_deg = roll_deg;
  // The view: the working copy turned about its centre on a canvas that holds
  // all of it.
  const TurnedImage turned = TurnOnWidenedCanvas(small, roll_deg);
  const cv::Mat& view = turned.image;
  out.view_from_small = turned.from_original;
  cv::Matx23d small_from_view;
  cv::invertAffineTransform(out.view_from_small, small_from_view);
  const auto photo_of = [&](const cv::Point2d& v) {
    return Unscale(Apply(small_from_view, v), scale);
  };

  // 1. Face box, when the cascade finds one.
  cv::Rect area(0, 0, view.cols, view.rows);
  double ref_width = small.cols;                // what the iris size is taken relative to
  double rmin_frac = 0.025, rmax_frac = 0.075;  // eye-region photo: R ≈ width / 19
  double dmin_frac = 0.35, dmax_frac = 0.8;     // interpupillary distance / width
  if (face) {
    cv::Mat eq;
    cv::equalizeHist(view, eq);
    std::vector<cv::Rect> faces;
    std::vector<int> detections;  // the cascade's windows merged into each face
    const int min_face = std::max(24, small.cols / 8);
    face->detectMultiScale(eq, faces, detections, 1.1, 4, 0, cv::Size(min_face, min_face));
    if (!faces.empty()) {
      // The face the cascade is surest of: the most windows merged (on the
      // shared faces, 9-121 for the annotated faces, 5-8 for the other boxes
      // in those photos; one of them, on the hair, larger than the face),
      // the larger of equals.
      size_t best = 0;
      for (size_t k = 1; k < faces.size(); ++k)
        if (detections[k] > detections[best] ||
            (detections[k] == detections[best] && faces[k].area() > faces[best].area()))
          best = k;
      const cv::Rect f = faces[best];
      out.face_box = f;
      out.face_windows = detections[best];
      area = cv::Rect(f.x, f.y + f.height / 6, f.width, f.height * 5 / 12) &
             cv::Rect(0, 0, view.cols, view.rows);
      ref_width = f.width;
      rmin_frac = 0.02;
      rmax_frac = 0.06;
      dmin_frac = 0.25;
      dmax_frac = 0.6;
      out.face_found = true;
    }
  }

  // A turned view serves only a face the cascade sees in it.
  if (roll_deg != 0 && !out.face_found) return out;

  // 2. Candidates, 3. the best pair.
  out.rmin = std::max(2.0, rmin_frac * ref_width);
  out.rmax = rmax_frac * ref_width;
  out.dmin = dmin_frac * ref_width / scale;
  out.dmax = dmax_frac * ref_width / scale;
  const double rmin = out.rmin, rmax = out.rmax;
  const cv::Mat votes = DarkDiscVotes(view, area, rmin, rmax);
  const std::vector<Candidate> cand = Peaks(votes, 2 * rmin, 12);
  out.candidates = cand.size();
  // The pairs side by side at a plausible distance, best first (votes, and
  // how level they are).
  struct Pair {
    double score;
    size_t i, j;
  };
  std::vector<Pair> pairs;
  for (size_t i = 0; i < cand.size(); ++i) {
    for (size_t j = 0; j < cand.size(); ++j) {
      const cv::Point2d a = cand[i].p, b = cand[j].p;
      if (a.x >= b.x) continue;
      const double d = cv::norm(b - a);
      if (d < dmin_frac * ref_width || d > dmax_frac * ref_width) continue;
      if (std::abs(b.y - a.y) > 0.25 * d) continue;
      pairs.push_back(
          {std::sqrt(cand[i].votes * cand[j].votes) * (1.0 - std::abs(b.y - a.y) / d), i, j});
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const Pair& a, const Pair& b) { return a.score > b.score; });
  out.pairs = pairs.size();
  // 4. Of the best pairs, those whose two discs are irises of one face: an
  //    iris found at each, of nearly one size and about 10.8 radii apart
  //    (kMaxIrisRatio, kMinEyeDistanceR, kMaxEyeDistanceR), both of the size
  //    and at the distance the face gives them. Dark blobs in hair,
  //    brows or nostrils make pairs too; they rarely hold a limbus, and when
  //    they pass these tests they hold less of one than the eyes: the pair
  //    taken is the one whose two irises have the most of their limbus seen
  //    (the geometric mean of their shares of rays), not the best-voted. (On
  //    the shared faces turned by 5-30 degrees either way, a brow or lash
  //    pair with shares of 0.3-0.4 had outvoted the eyes at 0.6: the first
  //    confirmed pair located 155 of 338 eyes, this one 174.) When no
  //    pair has two irises (one eye closed, say), the best pair with one
  //    plausible iris is kept, so that the open eye is still measured.
  const auto size_fits = [&](double r) {
    return r >= 0.8 * rmin / scale && r <= 1.25 * rmax / scale;
  };
  const auto apart_fits = [](double d, double r) {
    return d >= kMinEyeDistanceR * r && d <= kMaxEyeDistanceR * r;
  };
  const auto distance_fits = [&](double d) { return d >= out.dmin && d <= out.dmax; };
  constexpr size_t kPairsTried = 6;
  out.tried = std::min(kPairsTried, pairs.size());
  double best_limbus_seen = -1;
  for (size_t k = 0; k < out.tried; ++k) {
    const std::array<cv::Point2d, 2> eye = {photo_of(cand[pairs[k].i].p),
                                            photo_of(cand[pairs[k].j].p)};
    const double d0 = cv::norm(eye[1] - eye[0]);
    std::array<IrisResult, 2> iris;
    iris[0] = IrisIn(grey, small, scale, EyeRoi(grey, eye[0], d0));
    // Past a confirmed pair, one whose first iris could not beat it even
    // with all of the second's rays on a limbus is not checked further.
    if (out.have_pair &&
        (!iris[0].found || iris[0].confidence <= best_limbus_seen * best_limbus_seen))
      continue;
    iris[1] = IrisIn(grey, small, scale, EyeRoi(grey, eye[1], d0));
    if (!iris[0].found || !iris[1].found) {
      // (A pair with one iris counts only before the first confirmed pair.)
      for (size_t e = 0; e < 2 && !out.have_one && !out.have_pair; ++e) {
        const double r = iris[e].radius_px;
        if (!iris[e].found || !size_fits(r) || !apart_fits(d0, r)) continue;
        out.have_one = true;
        out.one_centre = eye;
        out.one_centre[e] = iris[e].center_px;
        out.one_d = d0;
      }
      continue;
    }
    const double d = cv::norm(iris[1].center_px - iris[0].center_px);
    const double r_lo = std::min(iris[0].radius_px, iris[1].radius_px),
                 r_hi = std::max(iris[0].radius_px, iris[1].radius_px);
    if (r_hi > kMaxIrisRatio * r_lo || !apart_fits(d, r_hi) || !apart_fits(d, r_lo)) continue;
    if (!size_fits(r_lo) || !size_fits(r_hi) || !distance_fits(d)) continue;
    const double limbus_seen = std::sqrt(iris[0].confidence * iris[1].confidence);
    if (out.have_pair && limbus_seen <= best_limbus_seen) continue;
    best_limbus_seen = limbus_seen;
    out.have_pair = true;
    out.pair_iris = iris;
    out.pair_d = d;
  }
  return out;
}

cv::Rect EyeRoi(const cv::Mat& grey, cv::Point2d c, double d) {
  const int w = static_cast<int>(std::lround(0.7 * d)), h = static_cast<int>(std::lround(0.48 * d));
  return cv::Rect(static_cast<int>(std::lround(c.x - w / 2.0)),
                  static_cast<int>(std::lround(c.y - h / 2.0)), w, h) &
         cv::Rect(0, 0, grey.cols, grey.rows);
}

}  // namespace lidcal::measure::detail
