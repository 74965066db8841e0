// Private to lidcal::measure (FindLids): one eye's lid search, the patch round
// the iris that both lids' evidence is read from, and the steps that read it:
// each lid's signed evidence, its path chosen among hypotheses, and its margin
// traced within the fissure template's band.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lidcal/measure/lids.h"
#include "limbus.h"
#include "margin_fit.h"

namespace lidcal::measure::detail {

enum class Lid { kUpper, kLower };

// Where the upper lid cuts the limbus: its path passes sampled column j
// within rows lo..hi (patch rows).
struct Anchor {
  size_t j;
  int lo, hi;
};

// How far the lids' search window reaches from the iris centre, in iris
// radii: to either side, up and down (LidOptions: half_width_r across, the
// two lids' row ranges together). With the head rolled (head_roll_deg != 0)
// the level copy's window may lie any way up in the photo: every reach is
// then the window's half diagonal, over the lids' largest reach.
struct SearchReachR {
  double across = 0, up = 0, down = 0;
};
SearchReachR LidSearchReachR(const LidOptions& options);

// Narrows the row limits lo/hi (sampled columns from `offset` on) to each
// anchor's rows, where the two overlap.
void PinRows(const std::vector<Anchor>& anchors, size_t offset, std::vector<int>* lo,
             std::vector<int>* hi);

// What every step of one eye's lid search reads: the smoothed grey patch of
// the search window and its vertical derivative, where the patch lies in the
// photo, the sampled columns, and the masks and reaches the lids' evidence is
// judged by. Patch coordinates unless named otherwise.
struct LidSearch {
  cv::Mat patch;           // CV_32F, smoothed (LidOptions::smooth_sigma_r)
  cv::Mat gy;              // its vertical derivative (intensity per px, y down)
  cv::Point2d origin;      // the patch's top-left corner in the photo
  cv::Point2d c;           // the iris centre, photo px
  double r = 0;            // the iris radius, px
  int pad = 0;             // rows and columns at the patch's edges left out
  std::vector<int> cols;   // the sampled columns
  int max_jump = 1;        // a path's largest step between sampled columns, rows
  int suppress = 3;        // rows either side of a hypothesis taken out for the next
  int outlier_reach = 3;   // a traced sample's neighbours for the outlier rule, columns
  double outlier_tol = 1;  // and its distance from their median row, px
  // The pupil's mask for the lower lid and for the upper (see lids.cc), and
  // what may open them.
  double pupil_r = 0, upper_pupil_r = 0;
  bool lid_over_pupil = false;
  std::vector<char> pupil_top_hidden, pupil_bottom_hidden;  // per sampled column
  cv::Mat highlight;             // CV_8U, read only where the pupil's disc can be opened
  std::vector<char> seen_below;  // per sampled column: the limbus seen below the iris
  double limbus_band = 0, seen_inside_max = 0, inside_limbus = 0;
  int band_reach = 1, band_side = 1;
  // Per side of the iris centre (image left, right): the lower lid may rise
  // across the iris's upper part beside the pupil, to the canthus the iris
  // lies at in side gaze (lids.cc).
  std::array<bool, 2> lower_rises{false, false};

  // The patch row rel_r iris radii below the iris centre, within the pad.
  int RowOf(double rel_r) const;
};

// Signed evidence for one lid at the sampled columns (one matrix column per
// sample, CV_32F): positive where the edge has the lid's polarity. `inside`:
// the lower lid may cut the iris; `pupil_open`: the upper lid's evidence over
// a seen pupil whose top it hides; `band_tops`: a bright-above edge over a
// dark band counts for the upper lid over the iris (see lid_score.cc).
cv::Mat LidScore(const LidSearch& search, Lid lid, bool inside, bool pupil_open = false,
                 bool band_tops = false);

// One lid's evidence in units of its typical margin edge (the median column
// maximum within an iris radius of the iris centre's column), with its rows.
struct LidEvidence {
  cv::Mat unit;
  std::vector<int> lo, hi;
  double norm = 0;     // the typical margin edge, in the score's units
  std::string reason;  // when the evidence is no use
};
LidEvidence PrepareEvidence(const LidSearch& search, const LidOptions& options, Lid lid,
                            const cv::Mat& score);

// The lid's path, chosen among options.hypotheses paths (lid_paths.cc), below
// `above` (rows per column) when given, the upper lid held to its anchors;
// `crossings` are the upper lid's limbus crossings (patch px). Sets
// *choice_ratio to the runner-up's weighted support over the winner's. Empty
// when no path fits between the limits.
std::vector<int> ChooseLidPath(const LidSearch& search, const LidOptions& options, Lid lid,
                               const LidEvidence& e, const std::vector<int>* above,
                               const std::vector<Anchor>& up_anchors,
                               const LimbusCrossings& crossings, double* choice_ratio);

// The margin of one lid within the fissure template's band about `guide`
// (rows per column) over the sampled columns first..last, below `above` when
// given and held to `anchors`: a path, refined to the sub-pixel peak of the
// evidence nearest it in every column, less outliers. `iris_confidence` says
// whether a pin the band misses still holds.
Trace TraceMargin(const LidSearch& search, const LidOptions& options, double iris_confidence,
                  const LidEvidence& e, const std::vector<double>& guide, size_t first, size_t last,
                  const std::vector<int>* above, const std::vector<Anchor>& anchors);

}  // namespace lidcal::measure::detail
