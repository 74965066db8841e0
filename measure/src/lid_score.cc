#include "lid_search.h"

#include <algorithm>
#include <cmath>

#include "lid_evidence.h"
#include "median.h"

namespace lidcal::measure::detail {

int LidSearch::RowOf(double rel_r) const {
  return std::clamp(static_cast<int>(std::lround(c.y + rel_r * r - origin.y)), pad,
                    gy.rows - 1 - pad);
}

// Signed evidence for one lid at the sampled columns (one matrix column per
// sample): positive where the edge has the lid's polarity. Over the iris
// only a bright-above edge with no dark-above one of a fifth of its strength
// within band_reach below, also band_side to either side, can be the upper
// margin (lid skin brighter than the iris, no lash line). With `band_tops`
// such an edge counts too: the dark band below it is the lash band (its top
// is not the margin) or the iris's top in the lid's shadow (where it is).
cv::Mat LidScore(const LidSearch& search, Lid lid, bool inside, bool pupil_open, bool band_tops) {
  const cv::Mat& gy = search.gy;
  const cv::Mat& patch = search.patch;
  const cv::Mat& highlight = search.highlight;
  const std::vector<int>& cols = search.cols;
  const cv::Point2d origin = search.origin, c = search.c;
  const double r = search.r;
  const double upper_pupil_r = search.upper_pupil_r, pupil_r = search.pupil_r;
  const bool lid_over_pupil = search.lid_over_pupil;
  const std::vector<char>& pupil_top_hidden = search.pupil_top_hidden;
  const std::vector<char>& pupil_bottom_hidden = search.pupil_bottom_hidden;
  const std::vector<char>& seen_below = search.seen_below;
  const double limbus_band = search.limbus_band, seen_inside_max = search.seen_inside_max;
  const double inside_limbus = search.inside_limbus;
  const int band_reach = search.band_reach, band_side = search.band_side;
  cv::Mat s(gy.rows, static_cast<int>(cols.size()), CV_32F);
  for (int y = 0; y < gy.rows; ++y) {
    const float* g = gy.ptr<float>(y);
    float* o = s.ptr<float>(y);
    const double dy = y + origin.y - c.y;
    for (size_t j = 0; j < cols.size(); ++j) {
      const int x = cols[j];
      const double d = std::sqrt((x + origin.x - c.x) * (x + origin.x - c.x) + dy * dy);
      float v;
      if (lid == Lid::kUpper && d < upper_pupil_r) {
        const bool opened = pupil_open && pupil_top_hidden[j];
        const bool lid_edge =
            (opened || lid_over_pupil) && g[x] < 0 && !highlight.at<unsigned char>(y, x);
        // Opened, lid skin, the lash band and the pupil step down in turn: of
        // two bright-above edges the lower one is the margin, and a
        // bright-above edge over a darker band is the band's top.
        v = lid_edge && !(opened && (BrightEdgeBelow(gy, x, y, -g[x], band_reach) ||
                                     DarkBandBelow(gy, x, y, -g[x], band_reach, band_side)))
                ? -g[x]
                : 0.0f;
      } else if (lid == Lid::kLower && d < pupil_r) {
        // Above 0.2 R below the iris centre only where the lid rises across
        // the iris at side gaze (LidSearch::lower_rises).
        const bool rising = search.lower_rises[x + origin.x < c.x ? 0 : 1];
        v = inside && pupil_bottom_hidden[j] && (dy >= 0.2 * r || rising) && g[x] > 0 &&
                    !highlight.at<unsigned char>(y, x)
                ? g[x]
                : 0.0f;
      } else if (lid == Lid::kLower && seen_below[j] && d < seen_inside_max) {
        v = 0;
      } else if (lid == Lid::kUpper) {
        // The iris's lower limbus is a dark-above edge too, and so are the
        // pupil's and the iris pattern's lower sides: not a lid. (An upper lid
        // that low makes the eye half-closed; the test for that comes later.)
        // Over the iris's upper part the lid may be darker (lash line) or
        // brighter (lid skin without lashes over a dark iris) than the iris:
        // either sign counts there, but not on the limbus itself.
        const bool iris_below = dy > 0.2 * r && d < r + limbus_band;
        const bool on_limbus = std::abs(d - r) < limbus_band;
        if (iris_below || (dy > 0 && on_limbus))
          v = 0;
        else if (dy < 0 && d < r - limbus_band)
          v = g[x] >= 0 || band_tops || !DarkBandBelow(gy, x, y, -g[x], band_reach, band_side)
                  ? std::abs(g[x])
                  : 0.0f;
        else
          v = std::max(0.0f, g[x]);
      } else {
        // The bright globe (or the wet line under it) above the darker rim;
        // not in the iris's upper part (the lower lid never lies that high in
        // an open eye, and the iris has bright-above edges of its own there).
        // Inside the limbus, in the iris's lower part, the lid cuts the iris:
        // dark iris above, the brighter lid skin (or wet line) below, a
        // dark-above edge. Real lids have no bright band there to trace
        // (on clinical close-ups the bright-above edge below the iris is the
        // lower lid's crease or lash line, a millimetre down).
        // Except where, at side gaze, the lid rises across the iris beside the
        // pupil (or over a pupil whose bottom it hides) to the canthus the
        // iris lies at (LidSearch::lower_rises): there it cuts the iris (not
        // on the limbus's own edge).
        const double dx = x + origin.x - c.x;
        const bool rises = inside && d < inside_limbus &&
                           (std::abs(dx) >= pupil_r || pupil_bottom_hidden[j]) &&
                           search.lower_rises[dx < 0 ? 0 : 1];
        const bool iris_above = dy < 0.2 * r && d < r + limbus_band && !rises;
        if (iris_above)
          v = 0.0f;
        else if (inside && d < inside_limbus)
          v = g[x] <= 0 ? 0.0f
                        : g[x] * LidNotLimbus(
                                     0.5f * (patch.at<float>(y, x + 1) - patch.at<float>(y, x - 1)),
                                     g[x], x + origin.x - c.x, dy);
        else
          v = std::max(0.0f, -g[x]);
      }
      o[j] = v;
    }
  }
  return s;
}

LidEvidence PrepareEvidence(const LidSearch& search, const LidOptions& options, Lid lid,
                            const cv::Mat& score) {
  const std::vector<int>& cols = search.cols;
  const cv::Point2d origin = search.origin, c = search.c;
  const double r = search.r;
  LidEvidence e;
  e.lo.resize(cols.size());
  e.hi.resize(cols.size());
  for (size_t j = 0; j < cols.size(); ++j) {
    e.lo[j] = search.RowOf(lid == Lid::kUpper ? options.upper_from_r : options.lower_from_r);
    e.hi[j] = search.RowOf(lid == Lid::kUpper ? options.upper_to_r : options.lower_to_r);
  }
  std::vector<double> central;
  for (size_t j = 0; j < cols.size(); ++j) {
    if (std::abs(cols[j] + origin.x - c.x) > r) continue;
    double m = 0;
    for (int y = e.lo[j]; y <= e.hi[j]; ++y)
      m = std::max(m, static_cast<double>(score.at<float>(y, static_cast<int>(j))));
    central.push_back(m);
  }
  const double norm = Median(central);
  if (!(norm > 1e-3)) {
    e.reason = "no lid edge above the noise near the iris";
    return e;
  }
  e.unit = score / norm;
  e.norm = norm;
  return e;
}

}  // namespace lidcal::measure::detail
