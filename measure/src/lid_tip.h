// Private to lidcal::measure (FindLids): one lid's measurement from its
// traced margin, its tip, its point on the pupil's vertical line, its contour
// and the quality figures its confidence is computed from.
#pragma once

#include "lidcal/measure/iris.h"
#include "lidcal/measure/lids.h"
#include "margin_fit.h"

namespace lidcal::measure::detail {

// Fills `m` from the trace `t` of the upper (`upper`) or lower lid round
// `iris` (photo px; the iris the search ran on, so level when the head was
// rolled):
//  - contour_px: the kept samples, smoothed over upper_smooth_r (lower_smooth_r)
//    iris radii;
//  - tip_px: the vertex of a robust quadratic (FitQuadratic) over tip_window_r
//    radii about the extreme column of the median-smoothed margin (within
//    tip_reach_r of the iris centre), with its 1σ from the fit's covariance;
//  - pupil_line_px: the quadratic over the same window about the pupil's
//    column (the iris centre's when no pupil was seen), only with the margin
//    seen on both sides of that column (else an extrapolation);
//  - quality: support, edge strength, fit, roughness, span and height over
//    the iris centre, with `choice_ratio` (how near the hypotheses' runner-up
//    came) and `crossings` (the limbus crossings the upper lid was pinned to)
//    passed through.
// Leaves m->found false with m->reason set when fewer than 8 samples are kept
// or either quadratic cannot be fitted. m->confidence is not set.
void MeasureMargin(bool upper, const Trace& t, const IrisResult& iris, const LidOptions& options,
                   double choice_ratio, int crossings, LidMargin* m);

// Whether the trace `t` keeps the margin on both sides of the pupil's column
// (the iris centre's when no pupil was seen) within tip_window_r iris radii:
// what MeasureMargin needs for the point on the pupil's vertical line.
bool SeenAtPupilLine(const Trace& t, const IrisResult& iris, const LidOptions& options);

}  // namespace lidcal::measure::detail
