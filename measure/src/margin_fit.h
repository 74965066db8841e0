// Private to lidcal::measure (FindLids): a margin's refined samples along the
// sampled columns, the robust fits on them (the tip and pupil-line quadratics,
// the lower lid's band offset over the sclera) and the upper margin's re-trace
// over the iris.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace lidcal::measure::detail {

// One refined margin sample: the column, the sub-pixel row and the edge
// strength there (in units of a typical margin edge).
struct Sample {
  double x = 0, y = 0, strength = 0;
  bool kept = false;
};

// The margin of one lid along the sampled columns.
struct Trace {
  std::vector<Sample> samples;
  size_t first = 0, last = 0;  // extent of the fissure (inclusive sample indices)
  bool ok = false;
  std::string reason;
};

// Of the kept samples from index `from` to `to` (inclusive), drops those
// over `tol` px from the median row of the kept samples within `reach`
// indices either side (among all of them, as they were before this call).
void DropOutliers(std::vector<Sample>* samples, size_t from, size_t to, int reach, double tol);

// Robust quadratic y = a u² + b u + c, u = x − x0, on the samples with
// |u| ≤ half_width; three rounds that drop residuals over max(0.5 px, 3·rms).
struct Quadratic {
  bool ok = false;
  double x0 = 0, a = 0, b = 0, c = 0, rms = 0;
  int used = 0;
  cv::Matx33d cov;  // of (a, b, c)
};

Quadratic FitQuadratic(const std::vector<Sample>& s, double x0, double half_width);

// Whether kept samples lie on both sides of column x0 (one at x0 counts for
// both), each within reach px of it: a quadratic evaluated at x0 then
// interpolates the margin seen there rather than extrapolating over a gap.
bool KeptOnBothSides(const std::vector<Sample>& s, double x0, double reach);

// The lower lid over the sclera: how far its band's lower side (the edge the
// trace follows) lies below the margin, px. The lid is one smooth curve: the
// margin seen over the iris (`top`, where the band's upper side is the margin)
// and the lower side over the sclera just beyond the iris, moved up by that
// offset, fit one quadratic y = a + b·u + c·u² (u = x − x0, in radii) jointly
// with it. The columns within 0.05 R inside and 0.15 R outside of where the
// margin leaves the iris are left out (the limbus blurs both sides there), and
// the sclera columns go at most 0.5 R beyond (the quadratic stays local). The
// band's width over the iris is no substitute: blur spreads the thin bright wet
// line between the dark iris and the rim, so that width exceeds the offset over
// the sclera by up to a pixel on a blurred or small eye. With `far_only` 0
// or 1 (image left or right), only that side's exit is fitted: the iris
// columns within 0.5 R of it and the sclera beyond it (where the lid rises
// to the other canthus, across the iris, it is no one quadratic). NAN when
// fewer than 5 columns are on either side.
double ScleraOffset(const std::vector<Sample>& lower, const std::vector<double>& top, double x0,
                    double r, int far_only = -1);

// Sub-pixel row of the evidence peak nearest `row` (within 2 rows) in column
// `jc` of `unit`; false when there is no local maximum there.
bool PeakNear(const cv::Mat& unit, int jc, int row, double* y, float* value);

// The upper margin over the iris, traced again between the columns 0.6 R
// either side of the iris centre, or, given the lid's two limbus crossings
// `crossings_px` (photo px; NAN for none) that the trace passes through,
// between the columns just inside them (0.05 R): the retrace's ends are held
// to the trace, and at 0.6 R a trace on the lash band's top held them there
// too (a lid that crosses the limbus near the horizontal; clinical close-ups).
// Only the samples within 0.6 R are replaced, and the paths are compared over
// those columns (farther out the trace is pinned to the crossings and kept).
// Over the iris the upper lid's evidence has several bright-above edges: the
// lid skin against the lash band, the lash band (the margin) against the
// iris, the tear meniscus's highlights, the pupil's top. The full-width path takes the strongest,
// and on real lids that is often the lash band's top, a millimetre or more above the margin of a
// low (ptotic) lid. Here the lid is one smooth curve: a quadratic through the traced margin beside
// the iris (0.85-2 R from the centre, where the lid lies on the sclera and its edge is clear)
// predicts it over the iris, and of up to `hypotheses` paths between the same two end points (held
// within max(2 px, 0.04 R) of the trace), the one with the most evidence weighted by exp(−½ (d /
// s)²), d its median distance from that prediction, wins; with the crossings, one that sags below
// their chord by more than max(2 px, 0.16 R) over most of those columns wins only when every path
// does (the lid bulges up from that chord: a glare streak over the iris lies below it). The
// prediction is held to s = 0.15 R against a path of bright-above edges (in
// `gy`, the patch's vertical derivative: the band's top, lid skin over the
// iris) and to 0.25 R against one of dark-above edges, the margin's own
// polarity (lash band above, globe below), in proportion to its columns of
// each: a peaked lid's margin rises over the iris up to 0.25 R above the
// quadratic through its canthi and limbus crossings (clinical graders'
// points; 99th percentile 0.18 R), and its edge there is dark above.
// Where the winner carries no edge of its own (no peak near its row, or one
// under min_edge_share), a column whose first trace did keeps that trace's
// point: a guess from the prediction does not overrule an edge seen (when the
// lid beside the iris is wrong, the prediction is too). But a winner with an
// edge of its own in at least half of those columns is seen, and its columns
// without one are left empty: the first trace's edge there is another edge
// (on the clinical close-ups, mostly the lash band's top over a low lid).
// Rows from 0.1 R above the limbus down to the pupil mask, or to the chord
// joining the two end points where that lies lower (a low lid arches up from
// its ends: without that, a low lid's ends left no path between them, and the
// first trace stood over the iris, on 52 of the 236 clinical left eyes; now
// on 2). Unchanged when the lid beside the iris is too short to fit.
void RetraceOverIris(const cv::Mat& unit, const cv::Mat& gy, const std::vector<int>& cols,
                     const cv::Point2d& origin, const cv::Point2d& c, double r, double pupil_r,
                     int max_jump, double penalty, int suppress, int hypotheses,
                     double min_edge_share, const std::array<cv::Point2d, 2>& crossings_px,
                     Trace* trace);

// The upper lid's lash band beside the iris (0.9-1.8 R from its centre), where
// it lies between the lid skin and the sclera: in each column of `trace`, its
// thickness is the distance from the margin (a dark-above edge) up to the
// strongest bright-above edge within `reach` rows, the band's top. When at
// least 6 columns give one and at least 60 % of them lie within
// max(1.5 px, 0.15 t) of their median t (a band of one thickness, not lashes
// or creases, which scatter), returns t, px; NAN otherwise.
double LashBandThickness(const cv::Mat& gy, const std::vector<int>& cols, const cv::Point2d& origin,
                         const cv::Point2d& c, double r, int reach, const Trace& trace);

// The lower lid's band (the wet line and the rim) beside the iris (0.9-1.8 R
// from its centre), where it is darker than the sclera above it: in each
// column of `trace` (on the band's lower side, a bright-above edge), its width
// is the distance up to the strongest other bright-above edge between `gap`
// and `reach` rows above, at least a quarter as strong: the band's top, the
// globe's edge. When at least 6 columns, and 60 % of those whose lower side is
// seen, give one, and 60 % of them lie within max(1 px, 0.15 w) of their
// median w (a band of one width), returns w, px; NAN otherwise (a band as
// bright as the sclera shows no top there).
double BandTopOverSclera(const cv::Mat& gy, const std::vector<int>& cols, const cv::Point2d& origin,
                         const cv::Point2d& c, double r, int gap, int reach, const Trace& trace);

// The upper margin over a dark iris that hides the lash band's lower side.
// When the band beside the iris has one thickness t (LashBandThickness), it
// runs on over the iris: there a sample on a bright-above edge (skin above,
// darker below: no lower side seen) is the band's top, and moves down by t
// (within 0.85 R of the iris centre's column and above 0.2 R below its row,
// as far down as the upper lid's evidence reaches over the iris: a ptotic
// lid's band over the pupil).
// When the columns do not agree, a `known_t` > 0 (the same band measured in
// another photo of the eye) stands for t. Returns the t measured here, px
// (NAN when none was).
double LowerOverDarkIris(const cv::Mat& gy, const std::vector<int>& cols, const cv::Point2d& origin,
                         const cv::Point2d& c, double r, int reach, double known_t, Trace* trace);

// The upper margin across a pupil it covers, between the lid's crossings of
// the pupil's outline `a` and `b` (FindPupilCrossings). Inside the pupil the
// lid's lashes and shadow are as dark as the pupil, so the trace there
// follows lash tips or noise. The samples nearest a and b take their rows;
// those between take the quadratic (FitQuadratic) through the trace within
// `half_width` px of the pupil's centre column `pupil_x`, with the samples
// between left out: the lid is one smooth curve through both crossings and
// the margin beside the pupil. Returns false, the trace unchanged, when no
// sample lies between a and b or the quadratic cannot be fitted.
bool BridgePupil(const cv::Point2d& a, const cv::Point2d& b, double pupil_x, double half_width,
                 Trace* trace);

}  // namespace lidcal::measure::detail
