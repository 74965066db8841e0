// Private to lidcal::measure (LocateEyes): a face's two irises sought in the
// working copy of a photo, upright or with the copy turned to level a rolled
// head.
#pragma once

#include <array>
#include <cstddef>

#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>

#include "lidcal/measure/iris.h"

namespace lidcal::measure::detail {

// The width an eye ROI is resampled to before its iris is checked (IrisIn),
// and the largest copy a one-eye close-up's iris is sought in, px.
inline constexpr double kVerifyWidthPx = 240;

// FindIris in an eye ROI resampled to kVerifyWidthPx wide (see eye_pair.cc).
// `roi` and the result are photo pixels; `small` is the working copy, `scale`
// its pixels per photo pixel.
IrisResult IrisIn(const cv::Mat& grey, const cv::Mat& small, double scale, cv::Rect roi);

// An eye's ROI round `c` for a pair `d` px apart, within the photo.
cv::Rect EyeRoi(const cv::Mat& grey, cv::Point2d c, double d);

// What one search for a face's pair found. Positions are photo pixels unless
// named otherwise; the "view" is the working copy turned by roll_deg.
struct PairSearch {
  double roll_deg = 0;  // how far the copy was turned (counter-clockwise on screen)
  cv::Matx23d view_from_small = cv::Matx23d(1, 0, 0, 0, 1, 0);
  bool face_found = false;    // the cascade found a face in the view
  cv::Rect face_box;          // its box, view px
  int face_windows = 0;       // the cascade's windows merged into it
  double rmin = 0, rmax = 0;  // the irises' radius range sought, working-copy px
  double dmin = 0, dmax = 0;  // the eyes' distance range, photo px
  size_t candidates = 0, pairs = 0, tried = 0;
  // A confirmed pair: an iris found at each disc, of one size, at the face's
  // distance.
  bool have_pair = false;
  std::array<IrisResult, 2> pair_iris;
  double pair_d = 0;
  // Else the best pair with one plausible iris (its centre refined).
  bool have_one = false;
  std::array<cv::Point2d, 2> one_centre;
  double one_d = 0;
  cv::Point2d ViewOf(const cv::Point2d& photo_px, double scale) const;
};

// Steps 1-4 of LocateEyes' own finder in the working copy `small` turned by
// `roll_deg`: the face the cascade `face` is surest of (none without one),
// iris-like dark discs in its eye band
// (or in the whole copy), pairs of them level in the view, and the first of
// the best pairs whose discs are irises. A turned view with no face is not
// searched for discs.
PairSearch SearchPair(const cv::Mat& grey, const cv::Mat& small, double scale, double roll_deg,
                      cv::CascadeClassifier* face);

}  // namespace lidcal::measure::detail
