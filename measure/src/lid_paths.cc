#include "lid_search.h"

#include <algorithm>
#include <cmath>

#include "fissure.h"
#include "median.h"
#include "path.h"

namespace lidcal::measure::detail {

void PinRows(const std::vector<Anchor>& anchors, size_t offset, std::vector<int>* lo,
             std::vector<int>* hi) {
  for (const Anchor& a : anchors) {
    if (a.j < offset || a.j - offset >= lo->size()) continue;
    const size_t i = a.j - offset;
    const int l = std::max((*lo)[i], a.lo), h = std::min((*hi)[i], a.hi);
    if (l <= h) {
      (*lo)[i] = l;
      (*hi)[i] = h;
    }
  }
}

// The lid's path, chosen among hypotheses: the best path, then the best with
// the evidence near each path found so far taken out; a path's support is its
// mean evidence. The lower margin is the innermost of them (the nearest the
// globe's centre over the iris) whose support is at least
// inner_support_share of the best-supported one's: the lid's outer skin edge
// and the lash line are often stronger than the margin, but they lie below
// it. The upper margin is the one whose support, weighted by how typical its
// height over the iris centre is, is the highest: the crease and the lash
// tips lie above it, and the lower lid, the iris's lower edge and the pupil
// below it. Empty when no path fits between the limits.
std::vector<int> ChooseLidPath(const LidSearch& search, const LidOptions& options, Lid lid,
                               const LidEvidence& e, const std::vector<int>* above,
                               const std::vector<Anchor>& up_anchors,
                               const LimbusCrossings& crossings, double* choice_ratio) {
  const std::vector<int>& cols = search.cols;
  const cv::Point2d origin = search.origin, c = search.c;
  const double r = search.r;
  const int max_jump = search.max_jump, suppress = search.suppress;
  // Between its two limbus crossings the upper lid drapes over the cornea: it
  // bulges up from the chord joining them and never sags below it (at the
  // chord's middle it lies 0.03-0.22 of the half-chord above it on the truth
  // of the 20 rendered glasses-glare lids, 0.11-0.56 on the clinical graders'
  // points). A path that sags below that chord over most of the columns
  // between the crossings follows the catchlight, the pupil's top, a
  // reflection or the lid's shadow on the iris, not the lid: it is not chosen
  // while another path does not. Held loosely, by 0.16 R, the crossings' own
  // vertical error against the clinical graders' at its 90th percentile (0.06
  // R at the median): where a glare band hides the lid and the crossings lie
  // on the band's edge, the band's edge over the iris is then still a
  // candidate. Not on an iris too small for hypotheses, whose crossings are a
  // few pixels of blur.
  const bool chord_holds = options.hypotheses > 1 && crossings.found[0] && crossings.found[1] &&
                           crossings.px[1].x - crossings.px[0].x >= r;
  const auto sags_below_chord = [&](const std::vector<int>& path) {
    if (!chord_holds) return false;
    const cv::Point2d a = crossings.px[0], b = crossings.px[1];
    const double tol = std::max(2.0, 0.16 * r);
    int between = 0, below = 0;
    for (size_t j = 0; j < cols.size(); ++j) {
      if (cols[j] <= a.x || cols[j] >= b.x) continue;
      ++between;
      below += path[j] > a.y + (cols[j] - a.x) / (b.x - a.x) * (b.y - a.y) + tol;
    }
    return between >= 3 && 2 * below > between;
  };
  std::vector<int> lo = e.lo, hi = e.hi;
  if (above)
    for (size_t j = 0; j < cols.size(); ++j) lo[j] = std::max(lo[j], (*above)[j] + 2);
  if (lid == Lid::kUpper) PinRows(up_anchors, 0, &lo, &hi);
  cv::Mat masked = e.unit.clone();
  std::vector<std::vector<int>> paths;
  std::vector<double> support, depth;
  for (int h = 0; h < options.hypotheses; ++h) {
    const std::vector<int> p = BestPath(masked, cols, lo, hi, max_jump, options.slope_penalty);
    if (p.empty()) break;
    double along = 0;
    std::vector<double> rows_c;
    for (size_t j = 0; j < cols.size(); ++j) {
      const int jc = static_cast<int>(j);
      float v = 0;
      for (int y = std::max(0, p[j] - 1); y <= std::min(e.unit.rows - 1, p[j] + 1); ++y)
        v = std::max(v, e.unit.at<float>(y, jc));
      along += v;
      if (std::abs(cols[j] + origin.x - c.x) <= 0.5 * r) rows_c.push_back(p[j]);
      for (int y = std::max(0, p[j] - suppress); y <= std::min(masked.rows - 1, p[j] + suppress);
           ++y)
        masked.at<float>(y, jc) = 0;
    }
    paths.push_back(p);
    support.push_back(along / static_cast<double>(cols.size()));
    depth.push_back(lid == Lid::kUpper ? Median(rows_c) : -Median(rows_c));
  }
  if (paths.empty()) return std::vector<int>{};
  const double typical = lid == Lid::kUpper ? options.upper_typical_r : options.lower_typical_r;
  const double spread = lid == Lid::kUpper ? options.upper_spread_r : options.lower_spread_r;
  std::vector<double> weighted(paths.size());
  for (size_t h = 0; h < paths.size(); ++h) {
    const double row = lid == Lid::kUpper ? depth[h] : -depth[h];
    const double y_r = (row + origin.y - c.y) / r;
    const double z = lid == Lid::kUpper ? UpperHeightZ(y_r, typical, options.upper_ptotic_r, spread)
                                        : (y_r - typical) / spread;
    weighted[h] = support[h] * std::exp(-0.5 * z * z);
  }
  if (lid == Lid::kUpper) {
    std::vector<bool> sags(paths.size());
    for (size_t h = 0; h < paths.size(); ++h) sags[h] = sags_below_chord(paths[h]);
    if (std::find(sags.begin(), sags.end(), false) != sags.end())
      for (size_t h = 0; h < paths.size(); ++h)
        if (sags[h]) weighted[h] = 0;
  }
  const double top_weighted = *std::max_element(weighted.begin(), weighted.end());
  size_t pick = 0;
  for (size_t h = 0; h < paths.size(); ++h) {
    if (lid == Lid::kUpper) {
      if (weighted[h] > weighted[pick]) pick = h;  // first on a tie
    } else if (weighted[h] >= options.inner_support_share * top_weighted &&
               (weighted[pick] < options.inner_support_share * top_weighted ||
                depth[h] > depth[pick])) {
      pick = h;
    }
  }
  double other = 0;
  for (size_t h = 0; h < paths.size(); ++h)
    if (h != pick) other = std::max(other, weighted[h]);
  *choice_ratio = weighted[pick] > 0 ? other / weighted[pick] : 0;
  return paths[pick];
}

// The margin of one lid within the template's band: a path, refined to the
// sub-pixel peak of the evidence nearest it in every column, less outliers.
Trace TraceMargin(const LidSearch& search, const LidOptions& options, double iris_confidence,
                  const LidEvidence& e, const std::vector<double>& guide, size_t first, size_t last,
                  const std::vector<int>* above, const std::vector<Anchor>& anchors) {
  const std::vector<int>& cols = search.cols;
  const cv::Point2d origin = search.origin;
  const double r = search.r;
  const int max_jump = search.max_jump;
  Trace t;
  t.samples.resize(cols.size());
  for (size_t j = 0; j < cols.size(); ++j) t.samples[j].x = cols[j] + origin.x;
  if (last < first + 7) {
    t.reason = "fissure too short";
    return t;
  }
  const int band = std::max(3, static_cast<int>(std::lround(options.template_band_r * r)));
  std::vector<int> sub_cols(cols.begin() + static_cast<long>(first),
                            cols.begin() + static_cast<long>(last) + 1);
  std::vector<int> lo(sub_cols.size()), hi(sub_cols.size());
  for (size_t i = 0; i < sub_cols.size(); ++i) {
    const size_t j = first + i;
    const int g = static_cast<int>(std::lround(guide[j]));
    lo[i] = std::max(e.lo[j], g - band);
    hi[i] = std::min(e.hi[j], g + band);
    if (above) lo[i] = std::max(lo[i], (*above)[j] + 2);
    if (lo[i] > hi[i]) {  // the band lies outside the search rows: follow its edge
      lo[i] = std::clamp(g, e.lo[j], e.hi[j]);
      if (above) lo[i] = std::max(lo[i], std::min(e.hi[j], (*above)[j] + 2));
      hi[i] = lo[i];
    }
  }
  PinRows(anchors, first, &lo, &hi);
  // A pin the template's band misses still holds (the template is a smooth
  // fit and may follow a long edge past the crossing: a glare's), on a
  // circle clear enough to trust its crossings over the template. Not on
  // an iris too small for hypotheses, where the pins' 2 px tolerance is a
  // large share of the radius (on the shared faces the margins moved off).
  if (options.hypotheses > 1 && iris_confidence >= options.hold_pins_min_iris_confidence) {
    for (const Anchor& a : anchors) {
      if (a.j < first || a.j - first >= lo.size()) continue;
      const size_t i = a.j - first;
      if (a.hi < lo[i] || a.lo > hi[i])
        HoldThrough(max_jump, i, std::max(a.lo, e.lo[a.j]), std::min(a.hi, e.hi[a.j]), &lo, &hi);
    }
  }
  // Where the lower lid's rows follow the upper margin's trace (whose
  // sub-pixel rows may step by more than max_jump), or a pin lies out of
  // the template band's reach, the limits are widened just enough for the
  // path to pass; the fissure's ends are cut where the lids meet below.
  LetAPathThrough(max_jump, &lo, &hi);
  cv::Mat sub = e.unit.colRange(static_cast<int>(first), static_cast<int>(last) + 1);
  // The lower margin (traced below the upper one's rows) bends smoothly.
  const std::vector<int> path =
      above && options.lower_bending > 0
          ? BestSmoothPath(sub, sub_cols, lo, hi, max_jump, options.slope_penalty,
                           options.lower_bending)
          : BestPath(sub, sub_cols, lo, hi, max_jump, options.slope_penalty);
  if (path.empty()) {
    t.reason = "no room for the lid between the search limits";
    return t;
  }
  for (size_t i = 0; i < sub_cols.size(); ++i) {
    const size_t j = first + i;
    Sample& s = t.samples[j];
    s.y = path[i] + origin.y;
    double y;
    float v;
    if (!PeakNear(e.unit, static_cast<int>(j), path[i], &y, &v)) continue;
    s.y = y + origin.y;
    s.strength = v;
    s.kept = v >= options.min_edge_share;
  }
  // Outliers: far from the running median of the neighbours.
  DropOutliers(&t.samples, 0, t.samples.size() - 1, search.outlier_reach, search.outlier_tol);
  t.first = first;
  t.last = last;
  t.ok = true;
  return t;
}

}  // namespace lidcal::measure::detail
