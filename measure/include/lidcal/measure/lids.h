// lidcal::measure: the upper and lower lid margins of one eye, their tips and
// their points on the pupil's vertical line.
//
// Method (per lid), in the frame of the iris found by FindIris (centre c,
// radius R; every size below is a multiple of R, so the method does not depend
// on the photo's scale):
//  1. Edge evidence. The eye region is smoothed (Gaussian, σ = max(1 px,
//     smooth_sigma_r·R)) and differentiated vertically. The upper margin is
//     where the dark lash line gives way, downward, to the brighter globe
//     (sclera or iris): only dark-above edges count. Below the globe the lower
//     margin goes from bright sclera to the darker lid rim (only bright-above
//     edges count there); where the lid cuts the iris (more than max(limbus
//     blur, 0.05 R) inside the limbus, in the iris's lower part) it goes from
//     the dark iris to the brighter lid skin or wet line, and only dark-above
//     edges count, those whose direction is nearer vertical than the limbus's
//     there (a blurred limbus reaches inside the circle). Over the iris's upper
//     part the upper lid may also be brighter than a dark iris (lid skin
//     without a lash line): bright-above edges count there too, unless a dark-
//     above edge follows within 0.15 R below, and 0.05 R to either side too
//     (then it is only the top of the dark lash band, whose lower edge runs
//     along the lid; a catchlight's or an iris crypt's top is short). The pupil (and a catchlight
//     in it) is masked out (an unseen pupil: 0.5 R for the lower lid, 0.25 R for the upper, which
//     in ptosis comes down to the pupil's top), and the lower lid must lie below the upper.
//  2. Where the lids cut the limbus. Around the iris circle, the contrast
//     across it (outside minus inside) is compared with its value at 3 and
//     9 o'clock, where sclera shows; walking up from each side, the first
//     angle where it falls to half and stays there for 3° more is where the
//     upper lid crosses the limbus: the points clinical graders mark. Its path
//     must pass within max(2 px, 0.04 R) of them; a lid that clears the iris
//     has none. (Not the lower lid: the wet line under it is as bright as the
//     sclera, so the contrast does not end where it cuts the iris.)
//  3. A path, one row per column, through the evidence by dynamic programming
//     (Viterbi): it maximises the summed edge strength minus a penalty on the
//     vertical change between columns, with the slope bounded. Isolated strong
//     edges (a lash hanging over the globe, a lash tip, the upper lid's
//     shadow on the sclera) cannot pull a smooth path away for long. Long
//     competing edges can (the crease, the lash band's top, the lower lid's
//     outer skin edge), so `hypotheses` paths are traced, each with the
//     evidence near the earlier ones taken out, and one is chosen by context:
//     the upper margin by its mean evidence weighted by a wide anatomical
//     prior on its height over the iris centre (upper_typical_r ±
//     upper_spread_r), and not one that sags more than max(2 px, 0.16 R)
//     below the chord of the two limbus crossings over most of the columns
//     between them while another path does not (the lid drapes over the
//     cornea; the catchlight, the pupil's top, a reflection and the lid's
//     shadow on the iris lie below that chord; not on an iris too small for
//     hypotheses), the lower margin as the innermost path whose evidence,
//     weighted likewise (lower_typical_r ± lower_spread_r), reaches
//     inner_support_share of the best.
//  4. One fissure for both lids: a deformable template, two smooth arcs
//     meeting at the canthi (after Yuille, Hallinan and Cohen, IJCV 1992;
//     each arc may be skewed, fuller or more pointed), is fitted by pattern
//     search to the evidence within 0.25 R of the two chosen paths, each
//     sampled column costing fissure_edge_cost (so the fissure ends where
//     both margins' edges fade, not where a crease or the lower lid's skin
//     edge runs on past a canthus), with the anatomical prior and the limbus
//     crossings as soft terms. Each margin is then traced again (as in 3)
//     within template_band_r·R of its arc, between the template's canthi
//     and, past a canthus the template stopped short of (unless hypotheses
//     is 1), along the chosen path while the fissure between the paths is
//     brighter than the lids either side and closes in;
//     a limbus crossing that band misses still holds the upper path (a
//     corridor to it is opened) when the iris's circle is clear
//     (hold_pins_min_iris_confidence) and large enough for hypotheses: a
//     template can follow a long edge past the crossing, a glare's.
//  5. Sub-pixel: in every column the gradient peak nearest the path, refined by
//     a parabola through the three samples around it.
//     The upper margin within 0.6 R of the iris centre's column is traced
//     once more between the same end points (unless hypotheses is 1): of
//     hypotheses + 1 paths there, the one with the most evidence weighted by
//     its closeness to a quadratic through the margin beside the iris
//     (0.85-2 R out, on the sclera) wins; held to 0.15 R where the path's
//     edges are bright above (a band's top), to 0.25 R where they are dark
//     above, the margin's own polarity (a peaked lid). Over the
//     iris the lash band's top is often a stronger edge than a low lid's
//     margin, and the tear meniscus's highlights and the pupil's top lie
//     below it; the lid is one smooth curve. When a low lid covers a seen
//     pupil's top (the trace beside the pupil lies below it, and the top of
//     its outline is hidden in some columns), this retrace also reads the
//     lid's edge over the pupil (the lower of two stacked bright-above edges)
//     and may reach the iris centre's row.
//     Over an iris as dark as the lash band, the band's lower side is not
//     seen and the edge found there is the band's top (skin above, dark
//     below). Where the band beside the iris (0.9-1.8 R out) has one
//     thickness (60 % of its columns within max(1.5 px, 0.15 t) of the
//     median t), such samples over the iris move down by t.
//     Where rays from the iris centre find the limbus on the circle below
//     the iris (FindIris fits it on the iris's sides only), the lower lid lies
//     below it: in a column whose five nearest rays all see it, and in every
//     column when most rays within 30° of straight down do, the lower lid's
//     evidence inside the circle (beyond the rays' tolerance and the blur's
//     reach) is left out; not on an iris too small for hypotheses.
//     On the lower lid, a point found inside the limbus is on the iris's edge
//     against the lid: the margin itself (unless the offset fitted below exceeds
//     0.12 R: then those points were a blurred limbus over sclera showing under
//     the iris, and the lid is traced again without them). Elsewhere the bright-
//     above edge found is the lower side of the bright band (wet line, rim) under
//     the globe. Over the iris the band's upper side is the margin (a smooth path
//     through the dark-above edges within 0.12 R above the lower side: the
//     deepest of the hypotheses reaching inner_support_share of the best, so that
//     the pupil's lower edge cannot take it); over the sclera the margin is the
//     lower side moved up by an offset fitted where the margin leaves the iris
//     (one quadratic through the margin over the iris and the shifted lower side
//     beside it), carried to photos whose lower lid crosses no iris.
//  6. Outliers: a point far from the running median of its neighbours (a lash
//     crossing the margin), or under min_edge_share of a typical edge, is
//     dropped. Both margins end at the template's canthi, or sooner where the
//     two lids meet.
//  7. Tip = extreme point of the margin in the image's vertical direction
//     (DESIGN.md): a robust quadratic fit to the points around the extreme
//     column, its vertex; the pupil-line point is the same kind of fit around
//     the pupil centre's column (the iris centre's when no pupil was seen),
//     evaluated there.
// A head rolled in the photo (head_roll_deg) is measured in its own frame: the
// eye region is turned about the iris centre until the head is level (bicubic),
// steps 1-7 run there, and every point is turned back. The tip is then the
// extreme along the head's vertical, and the pupil line runs along it.
// A lid is not measured, with a reason, when its margin is not seen near the
// tip (occluded), or seen on only one side of the pupil's column, or when
// the lids found cross at the pupil line (one is wrong), or when the fissure
// there is shorter than min_fissure_r·R (eye closed or nearly closed). A fissure taller than
// max_fissure_r·R (no open eye is that tall), or an upper lid more than
// max_upper_above_r·R above the iris centre (the crease, not the margin),
// means that the lids or the iris found are wrong: on small or blurred real
// eyes it is mostly the iris, found too small. An upper lid below the iris
// centre is a half-closed eye or a lid found on the iris's lower part; real
// ptotic lids reach it (on clinical photos, one in twenty lies within 0.1 R of
// the centre or below it). Those lids are kept, doubted (LidMargin::doubt),
// with their confidence cut (LidQuality::plausibility). Over the pupil (its
// disc, when its outline was not seen) only a bright-above edge off a
// catchlight counts for the upper lid: a drooping lid's skin over the dark
// pupil; the pupil's other edges and the catchlight's are no lid.
//
// Pixel convention (DESIGN.md): origin at the centre of the top-left pixel.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lidcal/measure/iris.h"

namespace lidcal::measure {

struct LidOptions {
  // Columns searched on each side of the iris centre, in iris radii (the
  // fissure is about 2.4 R each side; at side gaze FindLids looks once more,
  // a radius farther on the far side).
  double half_width_r = 3.2;
  // Rows searched, relative to the iris centre, in iris radii (y down).
  double upper_from_r = -2.0, upper_to_r = 1.0;
  double lower_from_r = -0.6, lower_to_r = 2.0;
  // Smoothing before differentiation, in iris radii (at least 1 px).
  double smooth_sigma_r = 0.01;
  // Largest margin slope the path may take, px per px.
  double max_slope = 2.5;
  // Path penalty per pixel of vertical change, in units of a typical margin
  // edge's strength.
  double slope_penalty = 0.08;
  // The lower margin's final trace also pays this, in the same units, per row
  // its step changes beyond one between neighbouring columns (a second-order
  // path): the lower lid is the flatter curve, and a first-order path steps
  // between its wet line, rim and lash line. The upper margin has none: its
  // path is held by the limbus crossings, and bending it was measured to hurt.
  double lower_bending = 0.6;
  // A margin point is kept when its edge is at least this share of a typical
  // margin edge (the median column maximum within an iris radius of the iris
  // centre's column).
  double min_edge_share = 0.08;
  // Lid-path hypotheses per lid (the best path, then the best away from those
  // found), and the share of the best-supported one's edge support the
  // innermost must have to be taken as the margin.
  int hypotheses = 5;
  double inner_support_share = 0.5;
  // Where the upper margin typically lies at the pupil line, relative to the
  // iris centre in iris radii (y down), and how widely it varies: anatomy, not
  // a fit. The upper lid covers 1-2 mm of the iris's top (MRD1 about 4-4.5 mm,
  // against an iris radius of 5.85 mm); from about 1.4 R above (wide open,
  // sclera above the iris) to the pupil's top (ptosis).
  double upper_typical_r = -0.75, upper_spread_r = 0.45;
  // Down to here the upper margin is as typical as at upper_typical_r (no
  // penalty between the two): a ptotic lid reaching the pupil's top (MRD1
  // about 0.6 mm) is common in clinical photos, and a prior centred on the
  // normal lid took the crease over the margin of such a lid.
  double upper_ptotic_r = -0.1;
  // The same for the lower margin: it touches the iris's lower edge (MRD2
  // about 5-5.5 mm), higher in down gaze, lower when sclera shows below.
  double lower_typical_r = 0.95, lower_spread_r = 0.45;
  // The fissure template (both margins as two arcs meeting at the canthi):
  // the evidence a sampled column must bring to extend the fissure, in units of
  // a typical margin edge, and how far from the template, in iris radii, each
  // margin's path may stray.
  double fissure_edge_cost = 0.15;
  double template_band_r = 0.15;
  // The upper lid's limbus crossings hold even where the template's band
  // misses them (a path is let through to them) when the iris's share of
  // rays on its circle (IrisResult::confidence) is at least this: a clear
  // limbus, as IrisOptions::alternate_min_confidence calls one. A weaker
  // circle may be the wrong one, and its crossings with it.
  double hold_pins_min_iris_confidence = 0.45;
  // Half-width of the smoothing of each reported contour (a locally weighted
  // quadratic, robust to outliers), in iris radii; 0 leaves the trace as it
  // is. The tips and the pupil line come from their own quadratic fits and do
  // not depend on it. The lower lid is the flatter curve, and its trace steps
  // between the wet line, the rim and the lash line; the upper contour is
  // smoothed less, so that a wrong stretch over the iris does not pull its
  // limbus crossings with it.
  double upper_smooth_r = 0.1, lower_smooth_r = 0.5;
  // Half-width of the tip and pupil-line fits, in iris radii.
  double tip_window_r = 0.6;
  // The extreme point is sought within this many iris radii of the iris
  // centre's column: the lid's apex lies over or beside the globe's top or
  // bottom, and a contour that runs on past a canthus into lashes must not win.
  double tip_reach_r = 2.0;
  // Fissure height at the pupil line below which the eye is called closed.
  double min_fissure_r = 0.35;
  // Fissure height at the pupil line above which the lids (or the iris) found
  // are doubted: an open adult fissure is 8-12 mm, 1.4-2.1 iris radii.
  double max_fissure_r = 2.4;
  // The upper lid covers the iris's top or leaves at most a little sclera
  // above it; found higher above the iris centre than this, in iris radii, it
  // may be the crease or the brow (or the iris is wrong): doubted.
  double max_upper_above_r = 1.2;
  // A retracted lid (thyroid eye disease, a startled look) leaves sclera
  // between the iris and the lid: beyond the two limits above, the lids are
  // not doubted when the grey between the limbus and each lid that lies beyond it
  // at the pupil line is clearly brighter than the iris (8 grey levels, the
  // sclera), up to these limits: MRD1 up to 8-9 mm, a fissure up to 16-17 mm.
  double retracted_upper_above_r = 1.6;
  double retracted_fissure_r = 3.0;
  // How far the lower lid's bright band (wet line and rim) reaches below the
  // margin over the sclera, px (another photo's LidMargin::band_px), for photos
  // in which too few of its columns cross the iris to measure it (see
  // FindLids); negative: unknown, the band's lower side is taken as the margin.
  double lower_band_px = -1;
  // The upper lid's lash band thickness beside the iris (another photo's
  // EyeLids::upper_band_px), px, for photos in which the band's columns
  // beside the iris do not agree on one (lashes scatter them, see
  // LowerOverDarkIris): over an iris as dark as the band, the band's top
  // found there moves down by it. Negative: unknown.
  double upper_band_px = -1;
  // The head's roll in the photo, degrees: the angle from the image's x axis to
  // the head's horizontal (the line through both pupils at 0° gaze), positive
  // when the subject's left eye (image right) lies lower in the image (y down).
  // MeasureSession sets it from the 0° photo.
  double head_roll_deg = 0;
  // Which edge is the margin (DESIGN.md "Which edge is the margin"), for both
  // lids. "globe" (MODEL.md): the lid's edge against the globe; on the lower
  // lid the top of the bright wet-line band (step 3 above). "lash": the
  // convention of landmark annotations such as iBUG-68: the upper margin on the
  // centre of the lash line's dark band just above the globe edge (its darkest
  // row), the lower margin on the wet-line band's lower side, where the lid's
  // darker rim and lashes begin. The band offset (band_px) is measured and
  // reported either way.
  std::string margin = "globe";
  bool IsValid(std::string* why) const;
};

// What a lid's confidence is computed from, all free of the photo's scale: for
// calibrating the confidence on benches and for telling why a lid is doubtful.
struct LidQuality {
  double support = 0;      // share of the tip window's columns with a margin point
  double strength = 0;     // their median edge strength, in typical margin edges
  double fit_rms_r = 0;    // rms residual of the tip's quadratic, iris radii
  double roughness_r = 0;  // mean |point − median of its 7 neighbours| on the contour, iris radii
  double kept_share = 0;   // share of the traced columns that carry a margin point
  double span_r = 0;       // the contour's width, iris radii
  double height_z = 0;     // pupil-line height against the anatomical prior, in spreads
  double choice_ratio = 0;     // the best other hypothesis' score over the chosen one's (0: none)
  double iris_confidence = 0;  // IrisResult::confidence
  double fissure_r = 0;      // fissure height at the pupil line, iris radii (0: other lid missing)
  double tip_dx_r = 0;       // the tip's column from the iris centre's, iris radii
  int crossings = 0;         // the lid's crossings of the limbus seen (0-2; lower: 0)
  bool pupil_found = false;  // IrisResult::pupil_found
  // How far the contour moves, iris radii, when the lids are found again on a
  // reduced copy of the eye (MeasureOptions::recheck_scale): the median
  // vertical distance over the contour within 1.2 radii of the iris centre's
  // column. -1: not rechecked, or not found again (no evidence either way).
  double rescale_shift_r = -1;
  // How far the readings of a one-eye close-up measured alone disagree
  // (MeasureOptions::close_up_readings), iris radii: at each of the contour's
  // columns within 1.2 radii of the iris centre's, the largest distance of a
  // reading's height from the readings' median; the median over those
  // columns. -1: read once, or no other reading found the lid there.
  double readings_spread_r = -1;
  // 1, or less for a lid found beyond an open eye's limits (LidMargin::doubt):
  // exp(−½ z²), z the excess over the limit in tenths of the limit.
  double plausibility = 1;
};

struct LidMargin {
  bool found = false;
  std::string reason;                   // why not (when !found)
  std::vector<cv::Point2d> contour_px;  // image left to right, canthus to canthus
  cv::Point2d tip_px;                   // extreme point (highest upper, lowest lower)
  cv::Point2d pupil_line_px;            // margin at the pupil centre's column
  cv::Point2d tip_sigma_px;             // 1σ of tip_px (x, y) from the fit's residuals
  double confidence = 0;                // 0..1: see LidConfidence
  LidQuality quality;                   // what the confidence was computed from
  // Why a found lid is doubtful (empty when it is not): it lies beyond an open
  // eye's limits (max_upper_above_r, max_fissure_r), which cuts its
  // confidence (LidQuality::plausibility). MeasureSession warns of it.
  std::string doubt;
  // Lower lid: how far the band's lower side lies below the globe edge (the
  // "globe" margin), px, measured whichever margin is reported.
  double band_px = NAN;
};

struct EyeLids {
  LidMargin upper, lower;
  // The upper lid's lash band thickness beside the iris, px, where its columns
  // there agree on one (NAN otherwise): a hint for the same eye's other photos
  // (LidOptions::upper_band_px).
  double upper_band_px = NAN;
  // Where the two margins meet, image left and image right (the caller names
  // them medial/lateral from the eye's side): the midpoint of their traces'
  // ends. Valid when both lids were found; both contours then start and end
  // on these points and lie between them.
  std::array<cv::Point2d, 2> canthus_px{};
  // Where the upper lid was seen to cut the limbus (its path passes there),
  // image left and image right; `crossing_found` says which were seen.
  std::array<cv::Point2d, 2> limbus_crossing_px{};
  std::array<bool, 2> crossing_found{};
};

// A lid's confidence, 0..1, from its quality figures: the share of the tip
// window carrying the margin, times min(s, 1/s) for its edge strength s in
// typical margin edges (an edge much weaker than the margin elsewhere is
// doubtful, and so is one much stronger: a glare's or a frame's edge), times
// exp(−(rms / s)²) for the margin's scatter about the tip's quadratic: s is
// 3 px (the error a lid may have and still count as right in the measure
// benches' confidence tables) on an iris up to 82 px in radius (14 px/mm),
// where pixel noise sets it, and the same share of the radius, 0.037 R, on a
// larger one, so that a lid photographed closer keeps its confidence (counted
// in pixels on every iris, the clinical close-ups resampled 3 times had the
// warning on 82 % of their lids within 3 px of the graders, against 34 % as
// they are); times the lid's plausibility against an open eye's limits
// (LidQuality::plausibility); times exp(−(shift / s)²) for how far the contour
// moves when found again on a reduced copy (LidQuality::rescale_shift_r, same
// s): on real eyes the choice between competing edges (lash band, crease, wet
// line) is a near-tie on about a quarter of the lids, and a lid that changes
// edge when only the sampling changes is doubtful; times exp(−(spread / s)²)
// for how far the readings of a close-up measured alone disagree
// (LidQuality::readings_spread_r, same s): the close-up's lid is their median,
// and readings that each chose another edge leave it in doubt.
// `iris_radius_px` is the iris radius in the photo's pixels.
double LidConfidence(const LidQuality& quality, double iris_radius_px);

// What pulls a lid's confidence down, in words, for its low-confidence warning:
// each of LidConfidence's factors under 0.75, weakest first (when none is, the
// weakest two), with its value, e.g. "only 46 % of the columns near the tip
// carry a margin point (support 0.46); the edge there is 0.38 of a typical
// margin edge (0.38)". The plausibility factor is named as such: its reason is
// the lid's doubt.
std::string ConfidenceWhy(const LidQuality& quality, double iris_radius_px);

// `grey` is the 8-bit photo, `iris` a found iris of the eye in it. The search
// window follows from the iris (see LidOptions) and is cut to the photo. At
// side gaze (the lids met within 1.6 iris radii of the iris centre on one side
// only) the lids are found once more with the other side's reach a radius
// farther, the lower lid on the near side read as rising across the iris to
// that canthus, and that result is kept when its far canthus moved out.
// Throws std::invalid_argument for invalid options or an iris that was not found.
EyeLids FindLids(const cv::Mat& grey, const IrisResult& iris, const LidOptions& options = {});

}  // namespace lidcal::measure
