// Private to lidcal::measure: a deformable template of the palpebral fissure
// (both lid margins of one eye at once), fitted to the lids' edge evidence.
//
// The two margins are two smooth arcs that meet at the canthi (Yuille, Hallinan
// and Cohen, "Feature extraction from faces using deformable templates", IJCV
// 1992, who fit parabolas; here each arc may be skewed and fuller or flatter).
// Between the canthi, with t = (x − x_left) / (x_right − x_left) and the canthal
// line b(t) = y_left + t·(y_right − y_left):
//   upper(x) = b(t) − upper_h · bump(t; upper_skew, upper_full)
//   lower(x) = b(t) + lower_h · bump(t; lower_skew, lower_full)
//   bump(t; g, f) = (1 + g·(2t − 1)) · (B + f·B·(1 − B)),  B = 4t(1 − t)
// so bump is 0 at both canthi and 1 at t = 1/2; skew g ∈ [−0.8, 0.8] moves the
// apex toward one canthus, fullness f ∈ [−0.8, 1] flattens the arc's top and
// steepens its ends (f > 0) or makes it more pointed (f < 0).
//
// The fit maximises the margins' summed edge evidence (each lid's evidence in
// units of its typical margin edge, less `edge_cost` per sampled column, so a
// margin extends only as far as its edge is seen) minus a weak anatomical
// prior on each margin's height at the iris centre's column. One template per
// eye makes the lids meet: a contour that runs on past a canthus along a crease
// or the lower lid's skin edge cannot be one of its arcs. The iris lies inside
// the fissure, so each canthus lies beyond the limbus (at least 1.1 iris radii
// beside the iris centre's column): a template that closed on the iris's own
// outline, where the lids' edges over the sclera are faint, followed the limbus
// instead of the lids.
//
// Coordinates are those of the evidence patch (x = sample column's patch x,
// y = patch row). Deterministic: from each start a grid over the canthi, then
// a pattern search (compass moves with Hooke-Jeeves extrapolation), the best
// result kept. Known limitation: the search can stall short of the canthi
// (on drawn arcs, 0.27 R inside each from a start 1.2 R inside), since moving
// a canthus reshapes both arcs; the margins' tips, near the iris, are not
// affected, but the contour's ends are.
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

namespace lidcal::measure::detail {

// How atypical an upper margin at `y_r` (iris radii from the iris centre, y
// down) is, in spreads: 0 from `typical` down to `ptotic`, a Gaussian's z
// beyond either end.
inline double UpperHeightZ(double y_r, double typical, double ptotic, double spread) {
  if (y_r < typical) return (y_r - typical) / spread;
  if (y_r > ptotic) return (y_r - ptotic) / spread;
  return 0;
}

struct FissureShape {
  double x_left = 0, y_left = 0, x_right = 0, y_right = 0;  // the canthi
  double upper_h = 0, upper_skew = 0, upper_full = 0;
  double lower_h = 0, lower_skew = 0, lower_full = 0;
  double score = -1e30;  // the fit's objective (set by FitFissure)

  bool Covers(double x) const { return x > x_left && x < x_right; }
  double UpperAt(double x) const;
  double LowerAt(double x) const;
};

struct FissureEvidence {
  // Per-lid evidence, one matrix column per sample column (CV_32F, rows =
  // patch rows), in units of a typical margin edge; upper and lower.
  cv::Mat upper, lower;
  std::vector<double> x;  // patch x of each sample column
  cv::Point2d center;     // iris centre, patch coordinates
  double radius = 0;      // iris radius, px
  // Prior on each margin's height at the iris centre's column, relative to the
  // iris centre, in iris radii (y down): typical ± spread; for the upper one,
  // anywhere from typical down to upper_ptotic_r is typical (UpperHeightZ).
  double upper_typical_r = -0.75, upper_spread_r = 0.45, upper_ptotic_r = -0.75;
  double lower_typical_r = 0.95, lower_spread_r = 0.45;
  // Rows each margin may take (patch rows, inclusive).
  int upper_row_min = 0, upper_row_max = 0, lower_row_min = 0, lower_row_max = 0;
  double edge_cost = 0.15;  // evidence a sampled column must bring to be in the fissure
  // Whether a canthus may lie past the first (last) sampled column, up to an
  // iris radius, each such column costing edge_cost as one with no edge: where
  // the columns end at the search's reach, not at the photo's edge (at side
  // gaze the far canthus can lie past the reach; a photo of an eye shows its
  // corners).
  bool past_left = false, past_right = false;
  // Rows the upper margin must pass through at a column (where it cuts the
  // limbus; limbus.h): outside [lo, hi] each costs like a 1σ height deviation
  // per `pin_px` of miss.
  struct Pin {
    double x, lo, hi;
  };
  std::vector<Pin> upper_pins;
  double pin_px = 2;
};

// The best template reached from `starts` (each refined by pattern search).
// Returns a shape with score −1e30 when `starts` is empty.
FissureShape FitFissure(const FissureEvidence& evidence, const std::vector<FissureShape>& starts);

// How far the fissure runs on past the template's canthi (which can fall
// short of the true ones: see the known limitation above), along the lids'
// own paths: `upper_rows` and `lower_rows`, one patch row per column of
// `cols` (patch x, ascending), found over the search's whole width with the
// lower below the upper. Walking outward from the first column past each
// canthus, the fissure runs on while
//  - it shows the globe: between the paths (each moved in by max(1, 0.03 R)
//    px) the median of `smoothed` is brighter than the brighter of the lids'
//    bands either side (max(2, 0.05 R) px tall, beyond the same inset) by at
//    least a quarter of that contrast's median 1.05-1.5 R beside the iris
//    centre inside the template (the sclera beside the iris); and
//  - the lids close in: the gap between the paths stays within
//    max(2 px, 0.05 R) of the narrowest so far. Past the canthus they part
//    again (a crease above, the lid's skin below).
// It ends at the narrowest gap reached. Returns, per side (0 image left,
// 1 right), the index into `cols` of that end, or −1 where the fissure does
// not run past the canthus (no sclera to compare with, the first column past
// it already closed or dark, or no column past it).
std::array<long, 2> FissureRunsOn(const cv::Mat& smoothed, const std::vector<int>& cols,
                                  const std::vector<int>& upper_rows,
                                  const std::vector<int>& lower_rows, const FissureShape& shape,
                                  cv::Point2d center, double radius);

}  // namespace lidcal::measure::detail
