// Private to lidcal::measure (FindLids): which edges of the eye region count
// as a lid's evidence.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace lidcal::measure::detail {

// Whether a dark-above edge (positive y-gradient) of at least 0.2 `strength`
// lies within `reach` rows below row y in column x of `gy`, and in the columns
// `side` to either side of it too (within a row above to two rows more below):
// a lash band's lower edge runs along the lid, where a catchlight's top or an
// iris crypt's is a short one.
bool DarkBandBelow(const cv::Mat& gy, int x, int y, float strength, int reach, int side);

// Whether a second bright-above edge (negative y-gradient) of at least 0.2
// `strength` lies within `reach` rows below the one at row y in column x of
// `gy` (past the rows where the gradient first rises back over half that
// strength: the first edge's own blur): over a dark pupil, lid skin, the lash
// band and the pupil step down in turn, and the upper one is the band's top.
bool BrightEdgeBelow(const cv::Mat& gy, int x, int y, float strength, int reach);

// Per column x of `cols` (patch coordinates, as `centre`), whether the top of
// the seen pupil's outline (radius px) is hidden there: its bright-above edge
// (within sigma + 1 rows of the circle, divided by the share of the
// outline's normal along y there) is under half the median strength of the
// outline's dark-above bottom over its middle half (so divided too). 0 outside
// the pupil, where its outline is steeper than 60° from the top (it says
// little about y there), and everywhere when the bottom cannot be read.
std::vector<char> PupilTopHidden(const cv::Mat& gy, const std::vector<int>& cols,
                                 cv::Point2d centre, double radius, double sigma);

// The same for the outline's bottom, which a high lower lid covers at down
// gaze or in a narrow eye: its dark-above edge against the median of the
// bright-above top's, hidden also where it is over 1.5 times that (a wet line
// brighter than the iris touching the outline).
std::vector<char> PupilBottomHidden(const cv::Mat& gy, const std::vector<int>& cols,
                                    cv::Point2d centre, double radius, double sigma);

// Inside the iris's lower part, how much a dark-above edge with gradient
// (gx, gy) at (dx, dy) from the iris centre looks like the lid cutting the
// iris rather than the limbus (whose blur reaches inside the circle on a soft
// or defocused eye): the limbus's gradient points along the radius, a lid's
// nearly straight down. 1 when the edge lies within 0.5 of the radius's angle
// from vertical, 0 beyond 0.8 of it, linear between; 1 where the radius itself
// is within 10° of vertical (there the two cannot be told apart by direction).
float LidNotLimbus(float gx, float gy, double dx, double dy);

// The specular highlights (a catchlight on the cornea, a glint on the tear
// film) in `area` of `patch`, a smoothed grey (CV_32F), as a CV_8U mask of the
// patch's size: compact spots, no wider or taller than 0.4 of the iris radius
// `r`, whose grey exceeds the patch's grey opening by a square 0.3 r wide (a
// separable, fast one) by at least half of the brightest grey's excess over
// the iris's (its median 0.55-0.85 r from `centre`, patch pixels), widened by
// the smoothing's reach (2 `sigma` + 1 px), so that their outlines, edges of
// both polarities that no lid makes, can be left out.
cv::Mat HighlightMask(const cv::Mat& patch, const cv::Rect& area, const cv::Point2d& centre,
                      double r, double sigma);

}  // namespace lidcal::measure::detail
