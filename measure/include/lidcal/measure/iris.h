// lidcal::measure, first part: the iris and pupil of one eye (the measure issue
// builds the lid margins on it).
//
// FindIris locates the iris in an eye region as the centre that the image's
// dark-inside edges agree on (radial-symmetry voting on a reduced copy; the
// next two peaks too, when the strongest gives no clear limbus), then
// refines centre and radius on the full photo from sub-pixel limbus points on
// rays through the iris's left and right sides, centred a little below the
// horizontal (the lids usually cover its top and often its bottom, the upper
// more; the catchlight lies inside the searched annulus):
// RANSAC picks the circle most points agree with (a lid crossing some rays puts
// their points on another curve), least squares refines it on those points.
// When the circle's points all but lie on one side (in side gaze the iris's
// far side goes under the canthus, and a circle through a foreshortened arc
// is too large and off centre), the pupil gives the centre, and the height of
// the ellipse through the limbus points round it the radius.
// The pupil: the first clear dark-inside edge on rays all round the iris
// centre, and a RANSAC ellipse through it (in up or down gaze the pupil is
// foreshortened); its centre is the reported pupil. Where the
// pupil is not clear (a dark iris, a tiny eye), it is taken concentric with the
// iris.
//
// Pixel convention (DESIGN.md): origin at the centre of the top-left pixel.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace lidcal::measure {

struct IrisOptions {
  // Iris radius search range as fractions of the eye region's width.
  double min_radius_frac = 0.06;
  double max_radius_frac = 0.25;
  // Limbus rays: half-width of each side arc, degrees, and how far below the
  // horizontal its middle lies on both sides. The upper lid hides more of the
  // limbus than the lower: in an open eye it covers the iris down to about 45°
  // above the horizontal (MRD1 about 4.2 mm against an iris radius of 5.85 mm),
  // in ptosis lower, while the lower lid rarely reaches higher than 60° below
  // it, so the seen limbus is centred 10-20° below the horizontal.
  double side_arc_deg = 35;
  double side_arc_center_deg = 15;
  // Share of the limbus rays that must carry a point on the fitted circle; a
  // lower share is "no iris" (noise, a closed eye).
  double min_confidence = 0.3;
  // The same share for the coarse vote's second and third peaks, tried when
  // the strongest dark disc in the region gives no clear limbus.
  double alternate_min_confidence = 0.45;
  // Pupil radius search range, in iris radii (pupils are 2-8 mm across, the
  // iris about 11.7 mm), and the share of the 180 pupil rays that must agree
  // on its outline for it to count as seen.
  double min_pupil_r = 0.12, max_pupil_r = 0.75;
  double min_pupil_share = 0.5;
  // The coarse centre's vote counts every strong edge by its strength; with
  // side_votes, by its strength times cos² of its gradient's angle from the
  // horizontal, so the limbus's sides vote and the lids' near-horizontal edges
  // hardly do. In a narrow fissure round a large iris the lids' long edges,
  // voting into the dark side, pull the plain vote's peak below or above the
  // iris; the sides alone still meet at its centre (measure --image tries
  // both on a one-eye close-up).
  bool side_votes = false;
  bool IsValid(std::string* why) const;
};

struct IrisResult {
  bool found = false;
  std::string reason;                  // why not (when !found)
  cv::Point2d center_px;               // iris (limbus) centre, photo pixels
  double radius_px = 0;                // iris radius (horizontal)
  bool pupil_found = false;            // the pupil's own outline was seen
  cv::Point2d pupil_center_px;         // pupil centre (the iris centre when !pupil_found)
  double pupil_radius_px = 0;          // when pupil_found
  double confidence = 0;               // share of rays with a limbus point that fits the circle
  std::vector<cv::Point2d> limbus_px;  // the fitted limbus points
};

// `grey` is the 8-bit photo; `eye_roi` the eye's region in it.
IrisResult FindIris(const cv::Mat& grey, const cv::Rect& eye_roi, const IrisOptions& options = {});

}  // namespace lidcal::measure
