#include "lidcal/measure/lids.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "contour.h"
#include "fissure.h"
#include "lid_evidence.h"
#include "lid_plausibility.h"
#include "lid_search.h"
#include "lid_tip.h"
#include "limbus.h"
#include "lower_band.h"
#include "margin_fit.h"
#include "median.h"
#include "path.h"

namespace lidcal::measure {
namespace {

using detail::Anchor;
using detail::BridgePupil;
using detail::BrightEdgeBelow;
using detail::DarkBandBelow;
using detail::HighlightMask;
using detail::LashBandThickness;
using detail::Lid;
using detail::LidEvidence;
using detail::LidNotLimbus;
using detail::LowerOverDarkIris;
using detail::Median;
using detail::PeakNear;
using detail::PupilBottomHidden;
using detail::PupilTopHidden;
using detail::RetraceOverIris;
using detail::Sample;
using detail::Trace;

// Within this many iris radii of the iris centre's column, columns where both
// lids' edges are missing do not end the fissure: the iris lies inside it, and
// where the upper margin crosses the limbus its vertical edge vanishes (the
// edge's polarity flips between the iris and the sclera), as the lower one's
// often does.
constexpr double kEdgeGapFromR = 1.15;

constexpr double kPi = 3.14159265358979323846;

// How far the lids' search reaches on each side of the iris centre (image
// left, right), in iris radii, and on which side the lower lid may rise
// across the iris's upper part (LidSearch::lower_rises).
struct SideReachR {
  double left = 0, right = 0;
  std::array<bool, 2> lower_rises{false, false};
};

// FindLids in a photo whose head is level (options.head_roll_deg ignored),
// its columns reaching `reach_r` beside the iris centre.
EyeLids FindLidsLevel(const cv::Mat& grey, const IrisResult& iris, const LidOptions& options,
                      SideReachR reach_r) {
  EyeLids out;
  const double r = iris.radius_px;
  const cv::Point2d c = iris.center_px;
  const auto not_found = [&out](const std::string& reason) {
    for (LidMargin* m : {&out.upper, &out.lower}) {
      m->found = false;  // the contour seen, if any, stays for the overlay
      m->confidence = 0;
      m->reason = reason;
    }
    return out;
  };

  // Search window (photo pixels), one smoothed, differentiated patch for both lids.
  const double sigma = std::max(1.0, options.smooth_sigma_r * r);
  const int pad = static_cast<int>(std::ceil(3 * sigma)) + 2;
  const detail::SearchReachR window_r = detail::LidSearchReachR(options);
  const cv::Rect want(static_cast<int>(std::floor(c.x - reach_r.left * r)) - pad,
                      static_cast<int>(std::floor(c.y - window_r.up * r)) - pad,
                      static_cast<int>(std::ceil((reach_r.left + reach_r.right) * r)) + 2 * pad,
                      static_cast<int>(std::ceil((window_r.down + window_r.up) * r)) + 2 * pad);
  const cv::Rect win = want & cv::Rect(0, 0, grey.cols, grey.rows);
  if (win.width < 16 || win.height < 16) return not_found("eye too close to the photo's edge");
  cv::Mat patch;
  grey(win).convertTo(patch, CV_32F);
  cv::GaussianBlur(patch, patch, cv::Size(0, 0), sigma);
  cv::Mat gy;
  cv::Sobel(patch, gy, CV_32F, 0, 1, 3, 1.0 / 8.0);  // intensity per px, y down
  const cv::Point2d origin(win.x, win.y);
  // What the evidence, path and trace steps read (lid_search.h), filled in
  // as it is worked out below.
  detail::LidSearch search;

  const int step = std::max(1, static_cast<int>(std::lround(r / 40)));
  std::vector<int>& cols = search.cols;
  // The search's reach either side of the iris centre, in patch columns.
  const int reach_lo = static_cast<int>(std::ceil(c.x - reach_r.left * r - origin.x));
  const int reach_hi = static_cast<int>(std::floor(c.x + reach_r.right * r - origin.x));
  const int col_lo = std::max(pad, reach_lo);
  const int col_hi = std::min(win.width - 1 - pad, reach_hi);
  // Whether each side of the window is the search's own reach (then a canthus
  // may lie past it) rather than the photo's edge.
  const bool reach_left = reach_lo >= pad;
  const bool reach_right = reach_hi <= win.width - 1 - pad;
  for (int x = col_lo; x <= col_hi; x += step) cols.push_back(x);
  if (cols.size() < 8) return not_found("eye too close to the photo's edge");

  const int max_jump = std::max(1, static_cast<int>(std::ceil(options.max_slope * step)));
  // Where the upper lid cuts the limbus (limbus.h): its path passes within
  // max(2 px, 0.04 R) of these points. (The lower lid's crossings cannot be
  // read from the limbus's contrast; see limbus.h.)
  std::vector<Anchor> up_anchors;
  const detail::LimbusCrossings crossings =
      detail::FindLimbusCrossings(patch, c - origin, r, options.hypotheses > 1);
  {
    const int near = std::max(2, static_cast<int>(std::lround(0.04 * r)));
    for (size_t k = 0; k < crossings.found.size(); ++k) {
      if (!crossings.found[k]) continue;
      out.crossing_found[k] = true;
      out.limbus_crossing_px[k] = crossings.px[k] + origin;
      size_t best = 0;
      for (size_t j = 0; j < cols.size(); ++j)
        if (std::abs(cols[j] - crossings.px[k].x) < std::abs(cols[best] - crossings.px[k].x))
          best = j;
      if (std::abs(cols[best] - crossings.px[k].x) > step) continue;
      const int y = static_cast<int>(std::lround(crossings.px[k].y));
      up_anchors.push_back({best, y - near, y + near});
    }
  }

  // The pupil (and the catchlight in it) has edges of both polarities: its
  // own outline when seen, else half the iris radius. For the upper lid, an
  // unseen pupil masks only a quarter of the iris radius (a pupil in daylight
  // is 2.5-4 mm across, 0.2-0.35 R): a larger mask hides a low upper lid,
  // which reaches the pupil's top in ptosis, and RetraceOverIris keeps the
  // path off a larger pupil's top.
  const double pupil_r =
      iris.pupil_found ? std::min(0.5 * r, 1.1 * iris.pupil_radius_px + sigma) : 0.5 * r;
  // (Not on an iris too small for hypotheses, where RetraceOverIris is not run
  // and the blurred pupil and lid edges merge.)
  const double upper_pupil_r = iris.pupil_found || options.hypotheses <= 1 ? pupil_r : 0.25 * r;
  // A low (ptotic) upper lid crosses the pupil: lid skin above, the dark pupil
  // below. Where the pupil's outline was not seen (on an iris large enough for
  // hypotheses), its disc keeps that bright-above edge, off the catchlight
  // there (HighlightMask); the pupil's lower side and a catchlight's top are
  // dark-above edges, left out.
  const bool lid_over_pupil = !iris.pupil_found && options.hypotheses > 1;
  // A seen pupil's disc is opened the same way, for the retrace over the iris
  // only, when the lid covers its top (pupil_top_hidden; see below).
  std::vector<char>& top_hidden = search.pupil_top_hidden;  // per sampled column
  if (iris.pupil_found && options.hypotheses > 1)
    top_hidden =
        PupilTopHidden(gy, cols, iris.pupil_center_px - origin, iris.pupil_radius_px, sigma);
  const bool top_hidden_somewhere =
      std::find(top_hidden.begin(), top_hidden.end(), 1) != top_hidden.end();
  // Likewise for the lower lid, where it covers a seen pupil's bottom (at down
  // gaze, in a narrow eye): there its dark-above edge (the pupil above, the
  // wet line or the lid skin below) is the margin, off the catchlight.
  std::vector<char>& bottom_hidden = search.pupil_bottom_hidden;
  bottom_hidden.assign(cols.size(), 0);
  if (iris.pupil_found && options.hypotheses > 1)
    bottom_hidden =
        PupilBottomHidden(gy, cols, iris.pupil_center_px - origin, iris.pupil_radius_px, sigma);
  const bool bottom_hidden_somewhere =
      std::find(bottom_hidden.begin(), bottom_hidden.end(), 1) != bottom_hidden.end();
  // Read only where the pupil's disc can be opened.
  if (lid_over_pupil || top_hidden_somewhere || bottom_hidden_somewhere) {
    const cv::Point2d pc = c - origin;
    const int half = static_cast<int>(std::ceil(upper_pupil_r));
    search.highlight = HighlightMask(
        patch,
        cv::Rect(static_cast<int>(std::floor(pc.x)) - half,
                 static_cast<int>(std::floor(pc.y)) - half, 2 * half + 2, 2 * half + 2),
        pc, r, sigma);
  }
  const double limbus_band = 3 * sigma + 2;
  // Where the limbus is seen below the iris (limbus.h), the lower lid lies
  // below it: in those columns no edge farther inside the circle than the
  // rays' tolerance and the blur's reach is its margin (the iris pattern's
  // and the catchlight's edges lie there). A column counts when the five rays
  // nearest it all see the limbus, and every column over the iris when most
  // rays within 30° of straight down do: then the lid at most touches the
  // iris. Not on an iris too small for hypotheses: there the rays' 2 px
  // tolerance is a fifth of the radius or more, and a lid cutting the iris
  // near its bottom passes it (on the shared faces, irises of 12-25 px, the
  // rule moved lower lids off).
  std::vector<char>& seen_below = search.seen_below;
  seen_below.assign(cols.size(), 0);
  if (options.hypotheses > 1) {
    const std::array<bool, 181> seen = detail::LimbusSeenBelow(patch, c - origin, r);
    const bool bottom_seen = 2 * std::count(seen.begin() + 60, seen.begin() + 121, true) > 61;
    for (size_t j = 0; j < cols.size(); ++j) {
      const double dx = cols[j] + origin.x - c.x;
      if (std::abs(dx) >= r) continue;
      const int a = static_cast<int>(std::lround(std::acos(dx / r) * 180 / kPi));
      bool all = true;
      for (int k = a - 2; k <= a + 2; ++k)
        all = all && k >= 0 && k <= 180 && seen[static_cast<size_t>(k)];
      seen_below[j] = bottom_seen || all;
    }
  }
  const double seen_inside_max = r - std::max(2.0, 0.04 * r) - limbus_band;
  // Inside this distance from the iris centre a lower-lid edge is the lid
  // cutting the iris, not the limbus (whose blur reaches a few pixels in, more
  // on an upsampled or defocused eye).
  const double inside_limbus = r - std::max(limbus_band, 0.05 * r);

  // How far below a bright-above edge a dark-above one makes it the top of a
  // dark band (the lash line's upper side, not a margin); also how far above
  // the globe edge the lash band's centre is sought (margin "lash").
  const int band_reach = static_cast<int>(std::ceil(std::max(0.15 * r, 2.5 * sigma + 2)));
  const int band_side = std::max(1, static_cast<int>(std::lround(0.05 * r)));

  // Rows either side of a lid path taken out before its next hypothesis.
  const int suppress = std::max(3, static_cast<int>(std::lround(0.1 * r)));
  // A traced sample is an outlier over this many px from the median row of
  // its kept neighbours within 0.1 R.
  const int outlier_reach = std::max(3, static_cast<int>(std::lround(0.1 * r / step)));
  const double outlier_tol = std::max(1.0, 0.03 * r);
  std::array<double, 2> choice_ratio{0, 0};  // per lid, for LidQuality
  search.patch = patch;
  search.gy = gy;
  search.origin = origin;
  search.c = c;
  search.r = r;
  search.pad = pad;
  search.max_jump = max_jump;
  search.suppress = suppress;
  search.outlier_reach = outlier_reach;
  search.outlier_tol = outlier_tol;
  search.pupil_r = pupil_r;
  search.upper_pupil_r = upper_pupil_r;
  search.lid_over_pupil = lid_over_pupil;
  search.limbus_band = limbus_band;
  search.seen_inside_max = seen_inside_max;
  search.inside_limbus = inside_limbus;
  search.band_reach = band_reach;
  search.band_side = band_side;
  search.lower_rises = reach_r.lower_rises;
  const auto evidence = [&search](Lid lid, bool inside, bool pupil_open = false,
                                  bool band_tops = false) {
    return detail::LidScore(search, lid, inside, pupil_open, band_tops);
  };
  const auto prepare = [&](Lid lid, const cv::Mat& score) {
    return detail::PrepareEvidence(search, options, lid, score);
  };
  const auto choose_path = [&](Lid lid, const LidEvidence& e, const std::vector<int>* above) {
    return detail::ChooseLidPath(search, options, lid, e, above, up_anchors, crossings,
                                 &choice_ratio[lid == Lid::kUpper ? 0 : 1]);
  };
  const auto trace = [&](const LidEvidence& e, const std::vector<double>& guide, size_t first,
                         size_t last, const std::vector<int>* above,
                         const std::vector<Anchor>& anchors) {
    return detail::TraceMargin(search, options, iris.confidence, e, guide, first, last, above,
                               anchors);
  };

  const LidEvidence up_e = prepare(Lid::kUpper, evidence(Lid::kUpper, false));
  if (!up_e.reason.empty()) return not_found("upper lid: " + up_e.reason);
  const LidEvidence lo_e = prepare(Lid::kLower, evidence(Lid::kLower, true));
  if (!lo_e.reason.empty()) return not_found("lower lid: " + lo_e.reason);
  // The fissure template (fissure.h), seeded by the two chosen paths.
  detail::FissureEvidence fe;
  fe.upper = up_e.unit.clone();
  fe.lower = lo_e.unit.clone();
  for (int x : cols) fe.x.push_back(x);
  fe.center = c - origin;
  fe.radius = r;
  fe.upper_typical_r = options.upper_typical_r;
  fe.upper_spread_r = options.upper_spread_r;
  fe.upper_ptotic_r = options.upper_ptotic_r;
  fe.lower_typical_r = options.lower_typical_r;
  fe.lower_spread_r = options.lower_spread_r;
  fe.upper_row_min = up_e.lo.front();
  fe.upper_row_max = up_e.hi.front();
  fe.lower_row_min = lo_e.lo.front();
  fe.lower_row_max = lo_e.hi.front();
  fe.edge_cost = options.fissure_edge_cost;
  fe.past_left = reach_left;
  fe.past_right = reach_right;
  fe.pin_px = std::max(1.5, 0.03 * r);
  for (const Anchor& a : up_anchors)
    fe.upper_pins.push_back({double(cols[a.j]), double(a.lo), double(a.hi)});
  size_t centre_j = 0;
  for (size_t j = 0; j < cols.size(); ++j) {
    if (std::abs(cols[j] + origin.x - c.x) < std::abs(cols[centre_j] + origin.x - c.x))
      centre_j = j;
  }
  // Seeded by the chosen paths: only the evidence within 0.25 R of each counts
  // for the template, which decides where the lids meet and smooths them.
  const std::vector<int> up_path = choose_path(Lid::kUpper, up_e, nullptr);
  if (up_path.empty()) return not_found("upper lid: no room for the lid between the search limits");
  const std::vector<int> lo_path = choose_path(Lid::kLower, lo_e, &up_path);
  if (lo_path.empty()) return not_found("lower lid: no room for the lid between the search limits");
  const int seed_band = std::max(3, static_cast<int>(std::lround(0.25 * r)));
  for (size_t j = 0; j < cols.size(); ++j) {
    const int jc = static_cast<int>(j);
    for (int y = 0; y < fe.upper.rows; ++y) {
      if (std::abs(y - up_path[j]) > seed_band) fe.upper.at<float>(y, jc) = 0;
      if (std::abs(y - lo_path[j]) > seed_band) fe.lower.at<float>(y, jc) = 0;
    }
  }
  std::vector<detail::FissureShape> starts;
  {
    const double yu = up_path[centre_j], yl = lo_path[centre_j];
    for (double half : {1.8, 2.5}) {
      detail::FissureShape s;
      s.x_left = std::max(fe.x.front(), fe.center.x - half * r);
      s.x_right = std::min(fe.x.back(), fe.center.x + half * r);
      s.y_left = s.y_right = 0.5 * (yu + yl);
      s.upper_h = std::max(0.05 * r, s.y_left - yu);
      s.lower_h = std::max(0.05 * r, yl - s.y_left);
      starts.push_back(s);
    }
  }
  const detail::FissureShape shape = detail::FitFissure(fe, starts);
  if (shape.score <= -1e29) return not_found("lids not found: no fissure fits the lids' edges");
  size_t first = cols.size(), last = 0;
  std::vector<double> guide_up(cols.size()), guide_lo(cols.size());
  for (size_t j = 0; j < cols.size(); ++j) {
    guide_up[j] = shape.UpperAt(cols[j]);
    guide_lo[j] = shape.LowerAt(cols[j]);
    // The template's canthi may fall short of the true ones (fissure.h), so
    // the margins are traced 0.3 R beyond them (the arcs' ends held there);
    // where the lids meet, or their edges fade, still ends them below.
    if (cols[j] > shape.x_left - 0.3 * r && cols[j] < shape.x_right + 0.3 * r) {
      first = std::min(first, j);
      last = std::max(last, j);
    }
  }
  if (first > last) return not_found("lids not found: no fissure fits the lids' edges");
  // Past a canthus the template stopped short of, the margins are traced on
  // along the chosen paths while the fissure shows the globe and closes in
  // (fissure.h). Not on an iris too small for hypotheses: there the single
  // path is the strongest, and the fissure's inside and the lids' bands
  // either side are a pixel or two, the blur's scale.
  const std::array<long, 2> runs_on =
      options.hypotheses > 1
          ? detail::FissureRunsOn(patch, cols, up_path, lo_path, shape, c - origin, r)
          : std::array<long, 2>{-1, -1};
  for (size_t side = 0; side < 2; ++side) {
    if (runs_on[side] < 0) continue;
    const size_t end = static_cast<size_t>(runs_on[side]);
    // The lower margin from the template's canthus out to the end; the upper
    // one from the limbus out: the template's arcs close in on their canthus
    // over the columns before it, and the upper margin, traced within a band
    // of its arc, was drawn down the limbus to meet the lower one there (on
    // the clinical close-ups whose fissure runs on). The lower margin keeps
    // its arc up to the canthus: its chosen path beside the iris is the
    // weaker guide (the lower lids got worse with it).
    const double limbus_x = side == 0 ? fe.center.x - r : fe.center.x + r;
    for (size_t j = 0; j < cols.size(); ++j) {
      const bool beyond = side == 0 ? j >= end : j <= end;
      if (!beyond) continue;
      if (side == 0 ? cols[j] < limbus_x : cols[j] > limbus_x) guide_up[j] = up_path[j];
      if (side == 0 ? cols[j] < shape.x_left : cols[j] > shape.x_right) guide_lo[j] = lo_path[j];
    }
    if (side == 0)
      first = std::min(first, end);
    else
      last = std::max(last, end);
  }
  // Where the lower lid rises across the iris to the canthus the iris lies
  // at, the template's lower arc does not follow it (the lid bends up to the
  // canthus more sharply than an arc, and the arc's height prior at the iris
  // centre's column holds it low): from the chosen path's lowest point on to
  // that canthus, once the path leaves the arc's band, the path guides the
  // trace instead. A side whose path stays in the arc's band keeps the arc,
  // and the band's offset its fit at both of the lid's exits from the iris.
  std::array<bool, 2> off_arc{false, false};
  if (reach_r.lower_rises[0] || reach_r.lower_rises[1]) {
    const size_t low =
        static_cast<size_t>(std::max_element(lo_path.begin(), lo_path.end()) - lo_path.begin());
    const double band = options.template_band_r * r;
    for (size_t side = 0; side < 2; ++side) {
      if (!reach_r.lower_rises[side]) continue;
      for (size_t k = 0; k < cols.size(); ++k) {
        const size_t j = side == 0 ? cols.size() - 1 - k : k;
        if (side == 0 ? j > low : j < low) continue;
        off_arc[side] = off_arc[side] || std::abs(lo_path[j] - guide_lo[j]) > band;
        if (off_arc[side]) guide_lo[j] = lo_path[j];
      }
    }
  }
  Trace up = trace(up_e, guide_up, first, last, nullptr, up_anchors);
  if (!up.ok) return not_found("upper lid: " + up.reason);
  // A lash band of one thickness beside the iris (here, or in the eye's other
  // photos) runs on over it, and a band's top there is not the margin. Where
  // none is seen, the dark band over the iris may as well be its top in the
  // lid's shadow: the upper margin is traced again, and retraced over the
  // iris, with the band tops counted (see evidence); the smooth lid through
  // its trace beside the iris chooses between a band's top and its foot. The
  // hypotheses and the fissure template do not count them: over the lid's
  // whole width a band's top, as strong as the margin, moved the template's
  // lower arc too (on the clinical close-ups the lower lids got worse).
  const bool band_beside =
      LashBandThickness(gy, cols, origin, c, r, band_reach, up) > 0 || options.upper_band_px > 0;
  LidEvidence up_tops;
  if (!band_beside) {
    up_tops = prepare(Lid::kUpper, evidence(Lid::kUpper, false, false, true));
    if (!up_tops.reason.empty()) return not_found("upper lid: " + up_tops.reason);
    up = trace(up_tops, guide_up, first, last, nullptr, up_anchors);
    if (!up.ok) return not_found("upper lid: " + up.reason);
  }
  const LidEvidence& up_over = band_beside ? up_e : up_tops;
  // The strongest path only on a small iris (measure.h).
  if (options.hypotheses > 1) {
    // A low lid that covers a seen pupil's top: the trace beside the pupil
    // (within 0.2 R of its outline) lies below the pupil's top, and the top of
    // the outline is hidden in some columns. The retrace then reads the lid's
    // edge over the pupil too (evidence above, in the same units) and may run
    // down to the iris centre's row.
    bool covers = false;
    if (top_hidden_somewhere) {
      const cv::Point2d pp = iris.pupil_center_px;
      const double pr = iris.pupil_radius_px;
      int beside = 0, below = 0;  // samples there, and those below the pupil's top
      for (size_t j = up.first; j <= up.last; ++j) {
        const double dx = std::abs(up.samples[j].x - pp.x);
        if (dx < pr || dx > pr + 0.2 * r) continue;
        ++beside;
        below += up.samples[j].y > pp.y - pr;
      }
      covers = beside >= 4 && 2 * below > beside;  // the median lies below
    }
    const cv::Mat open =
        covers ? cv::Mat(evidence(Lid::kUpper, false, true, !band_beside) / up_over.norm)
               : up_over.unit;
    // The lid's limbus crossings, when the trace passes through both (within
    // 0.06 R, about the pins' hold along a lid as steep as it is there),
    // widen the retrace's span (margin_fit.h). A crossing the trace does not
    // pass is no evidence for the lid: a wide-open eye's lid shadow crosses
    // the limbus too.
    std::array<cv::Point2d, 2> passed{cv::Point2d(NAN, NAN), cv::Point2d(NAN, NAN)};
    if (crossings.found[0] && crossings.found[1]) {
      bool both = true;
      for (size_t k = 0; k < 2; ++k) {
        const cv::Point2d q = crossings.px[k] + origin;
        double nearest = 1e30;
        for (const Sample& s : up.samples)
          if (s.kept) nearest = std::min(nearest, std::hypot(s.x - q.x, s.y - q.y));
        both = both && nearest <= std::max(2.0, 0.06 * r);
      }
      if (both) passed = {crossings.px[0] + origin, crossings.px[1] + origin};
    }
    RetraceOverIris(open, gy, cols, origin, c, r, covers ? 0.0 : upper_pupil_r, max_jump,
                    options.slope_penalty, suppress, options.hypotheses + 1, options.min_edge_share,
                    passed, &up);
    // Over an iris as dark as the lash band, the edge found is the band's top.
    out.upper_band_px =
        LowerOverDarkIris(gy, cols, origin, c, r, band_reach, options.upper_band_px, &up);
    // A lid that covers the pupil's top: across the pupil it is the smooth
    // curve through its crossings of the pupil's outline (margin_fit.h).
    if (covers && iris.pupil_radius_px >= 4) {
      const detail::LimbusCrossings x =
          detail::FindPupilCrossings(patch, iris.pupil_center_px - origin, iris.pupil_radius_px);
      if (x.found[0] && x.found[1])
        BridgePupil(x.px[0] + origin, x.px[1] + origin, iris.pupil_center_px.x,
                    options.tip_window_r * r, &up);
    }
  }
  std::vector<int> up_rows(cols.size());
  for (size_t j = 0; j < cols.size(); ++j)
    up_rows[j] = static_cast<int>(std::lround(up.samples[j].y - origin.y));
  Trace lo = trace(lo_e, guide_lo, first, last, &up_rows, {});
  if (!lo.ok) return not_found("lower lid: " + lo.reason);
  // Where the trace within the template's band keeps no margin on one side
  // of the pupil's column (within the tip's window), the lid there strays
  // farther from the template's arc than its band: at side gaze the lower
  // lid rises steeply to the canthus the iris lies at and cuts the iris
  // across, a bend the two arcs do not make. It is traced again in a band
  // twice as wide; a lid its template fits keeps its first trace.
  if (!detail::SeenAtPupilLine(lo, iris, options)) {
    LidOptions wider = options;
    wider.template_band_r *= 2;
    Trace again = detail::TraceMargin(search, wider, iris.confidence, lo_e, guide_lo, first, last,
                                      &up_rows, {});
    if (again.ok && detail::SeenAtPupilLine(again, iris, options)) lo = again;
  }
  detail::LowerBandSearch band_search{gy,    cols,    origin,        c,        r,
                                      sigma, pupil_r, inside_limbus, max_jump, suppress};
  band_search.lower_rises = off_arc;
  if (!detail::PlaceLowerMargin(band_search, options, true, &lo, &out.lower.band_px)) {
    const LidEvidence plain = prepare(Lid::kLower, evidence(Lid::kLower, false));
    if (!plain.reason.empty()) return not_found("lower lid: " + plain.reason);
    lo = trace(plain, guide_lo, first, last, &up_rows, {});
    if (!lo.ok) return not_found("lower lid: " + lo.reason);
    detail::PlaceLowerMargin(band_search, options, false, &lo, &out.lower.band_px);
  }

  // margin "lash": the upper margin on the lash line's dark band, its darkest
  // row just above the globe edge (a parabola through the three samples around
  // the minimum of the smoothed photo).
  if (options.margin == "lash") {
    const int reach = band_reach;
    for (size_t j = 0; j < cols.size(); ++j) {
      Sample& s = up.samples[j];
      if (!s.kept) continue;
      const int y1 = static_cast<int>(std::lround(s.y - origin.y));
      int best = -1;
      float best_v = 1e30f;
      for (int y = std::max(1, y1 - reach); y <= std::min(patch.rows - 2, y1); ++y) {
        const float v = patch.at<float>(y, cols[j]);
        if (v < best_v) {
          best_v = v;
          best = y;
        }
      }
      if (best <= std::max(1, y1 - reach) || best >= y1) continue;  // no dark band above the edge
      const double gm = patch.at<float>(best - 1, cols[j]), gp = patch.at<float>(best + 1, cols[j]);
      const double den = gm - 2 * best_v + gp;
      s.y = best + (den > 0 ? std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5) : 0.0) + origin.y;
    }
  }

  // Where the lids meet, the fissure ends: walking outward from the iris
  // centre, the first column with the lids closer than max(1.5 px, 0.05 R)
  // (or both lids missing for a while) cuts both margins. Not within the
  // iris's own columns: the iris lies inside the fissure, so lids that come
  // together over it are a lid on the wrong edge, not a canthus. A lid's own
  // edge fading has already ended it (its trace's extent).
  {
    size_t mid = 0;
    for (size_t j = 0; j < cols.size(); ++j) {
      if (std::abs(cols[j] + origin.x - c.x) < std::abs(cols[mid] + origin.x - c.x)) mid = j;
    }
    const double meet = std::max(1.5, 0.05 * r);
    const int max_gap = std::max(3, static_cast<int>(std::lround(0.12 * r / step)));
    for (int dir : {-1, 1}) {
      bool cut = false;
      int missing = 0;
      for (long j = static_cast<long>(mid); j >= 0 && j < static_cast<long>(cols.size());
           j += dir) {
        Sample& a = up.samples[static_cast<size_t>(j)];
        Sample& b = lo.samples[static_cast<size_t>(j)];
        if (!cut) {
          const double out_r = std::abs(cols[static_cast<size_t>(j)] + origin.x - c.x) / r;
          if (a.kept && b.kept) {
            missing = 0;
            if (b.y - a.y < meet && out_r >= 1) cut = true;
          } else if (!a.kept && !b.kept && out_r >= kEdgeGapFromR && ++missing > max_gap) {
            cut = true;  // both gone: past the fissure
          }
        }
        if (cut) a.kept = b.kept = false;
      }
    }
  }

  detail::MeasureMargin(true, up, iris, options, choice_ratio[0],
                        static_cast<int>(up_anchors.size()), &out.upper);
  detail::MeasureMargin(false, lo, iris, options, choice_ratio[1], 0, &out.lower);
  if (out.upper.found && out.lower.found)
    out.upper.quality.fissure_r = out.lower.quality.fissure_r =
        (out.lower.pupil_line_px.y - out.upper.pupil_line_px.y) / r;
  if (const std::string closed = detail::DoubtBeyondAnOpenEye(grey, c, r, sigma, options, &out);
      !closed.empty())
    return not_found(closed);
  if (out.upper.found && out.lower.found) {
    for (int e = 0; e < 2; ++e) {
      const cv::Point2d a = e == 0 ? out.upper.contour_px.front() : out.upper.contour_px.back();
      const cv::Point2d b = e == 0 ? out.lower.contour_px.front() : out.lower.contour_px.back();
      out.canthus_px[static_cast<size_t>(e)] = 0.5 * (a + b);
    }
    // The lids meet at the canthi: each contour is cut at them and ends on
    // them (one margin's trace may run a few columns past the other's).
    for (LidMargin* m : {&out.upper, &out.lower}) {
      std::vector<cv::Point2d> cut{out.canthus_px[0]};
      for (const cv::Point2d& p : m->contour_px)
        if (p.x > out.canthus_px[0].x && p.x < out.canthus_px[1].x) cut.push_back(p);
      cut.push_back(out.canthus_px[1]);
      m->contour_px = std::move(cut);
    }
  }
  for (LidMargin* m : {&out.upper, &out.lower})
    if (m->found) m->confidence = LidConfidence(m->quality, r);
  return out;
}

// How much farther the second look at side gaze reaches on the far side, in
// iris radii. There the iris lies near one canthus and the other can lie 4 R
// from the iris centre (a rendered eye at 30°), past the first reach
// (half_width_r); a wider reach on every eye let the lower lid's path run on
// along the skin past the canthi of wide-open eyes (rendered "wide" row: lower
// tip 95th 0.056 → 0.229 mm at 4 R).
constexpr double kReachMoreR = 1.0;
// Where the lids meet within this many iris radii of the iris centre, the
// iris lies at that canthus (0.1-0.6 R of sclera and caruncle beside it): the
// eye looks that way.
constexpr double kNearCanthusR = 1.6;

// The reach for a second look at side gaze, given where the first look's
// lids met (each canthus's distance beside the iris centre along the head's
// horizontal, in iris radii): where they met within kNearCanthusR on one side
// only, the iris lies at that canthus, and the other side reaches kReachMoreR
// farther, while on the near side the lower lid may rise across the iris to
// that canthus (LidSearch::lower_rises). {h, h}: no second look.
SideReachR SideGazeReach(const std::array<double, 2>& canthi_r, double h) {
  SideReachR wider{h, h};
  if (canthi_r[0] > kNearCanthusR && canthi_r[1] <= kNearCanthusR) {
    wider.left += kReachMoreR;
    wider.lower_rises[1] = true;
  }
  if (canthi_r[1] > kNearCanthusR && canthi_r[0] <= kNearCanthusR) {
    wider.right += kReachMoreR;
    wider.lower_rises[0] = true;
  }
  return wider;
}

// Whether the second look (canthi `again_r`, found with reach `wider`) is
// kept over the first (`first_r`): when it found both lids and its far
// canthus moved out by over 0.1 R. Otherwise the first look's fissure stands:
// wider, the template may settle on a shorter fissure instead (on clinical
// close-ups, second looks put that canthus 1.3-1.7 R out where the first put
// it at 3.2 R).
bool FarCanthusMovedOut(const EyeLids& again, const std::array<double, 2>& first_r,
                        const std::array<double, 2>& again_r, SideReachR wider, double h) {
  if (!again.upper.found || !again.lower.found) return false;
  return (wider.left > h && again_r[0] > first_r[0] + 0.1) ||
         (wider.right > h && again_r[1] > first_r[1] + 0.1);
}

// Each canthus's distance beside the iris centre c, in iris radii r (image
// left, right), in a level photo.
std::array<double, 2> CanthiBesideR(const EyeLids& lids, cv::Point2d c, double r) {
  return {(c.x - lids.canthus_px[0].x) / r, (lids.canthus_px[1].x - c.x) / r};
}

}  // namespace

EyeLids FindLids(const cv::Mat& grey, const IrisResult& iris, const LidOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("LidOptions: " + why);
  if (!iris.found || !(iris.radius_px > 0)) throw std::invalid_argument("FindLids: iris not found");
  if (grey.type() != CV_8UC1) throw std::invalid_argument("FindLids: expected an 8-bit grey photo");
  const double h = options.half_width_r, r = iris.radius_px;
  const cv::Point2d c = iris.center_px;
  // At the options' reach, then at side gaze once more, reaching farther on
  // the far side (SideGazeReach).
  if (options.head_roll_deg == 0) {
    EyeLids out = FindLidsLevel(grey, iris, options, {h, h});
    if (!out.upper.found || !out.lower.found) return out;
    const std::array<double, 2> first_r = CanthiBesideR(out, c, r);
    const SideReachR wider = SideGazeReach(first_r, h);
    if (wider.left == h && wider.right == h) return out;
    EyeLids again = FindLidsLevel(grey, iris, options, wider);
    return FarCanthusMovedOut(again, first_r, CanthiBesideR(again, c, r), wider, h) ? again : out;
  }
  // The eye region turned about the iris centre c until the head is level:
  // level pixel p shows photo pixel c + Rot(roll)·(p − o), o the level copy's
  // centre. Large enough for the search window (its reach across, the lids'
  // ranges up and down) at any roll.
  const double roll = options.head_roll_deg * CV_PI / 180;
  const double cs = std::cos(roll), sn = std::sin(roll);
  LidOptions level_options = options;
  level_options.head_roll_deg = 0;
  const auto find_level = [&](SideReachR reach) {
    LidOptions sized = options;
    sized.half_width_r = std::max(reach.left, reach.right);
    const int half = static_cast<int>(std::ceil(detail::LidSearchReachR(sized).across * r)) + 8;
    const cv::Point2d o(half, half);
    const cv::Matx23d level_to_photo(cs, -sn, c.x - cs * o.x + sn * o.y,  //
                                     sn, cs, c.y - sn * o.x - cs * o.y);
    cv::Mat level;
    cv::warpAffine(grey, level, level_to_photo, cv::Size(2 * half + 1, 2 * half + 1),
                   cv::INTER_CUBIC | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    const auto to_level = [&](const cv::Point2d& p) {
      const cv::Point2d d = p - c;
      return o + cv::Point2d(cs * d.x + sn * d.y, -sn * d.x + cs * d.y);
    };
    const auto to_photo = [&](const cv::Point2d& p) {
      const cv::Point2d d = p - o;
      return c + cv::Point2d(cs * d.x - sn * d.y, sn * d.x + cs * d.y);
    };
    IrisResult level_iris = iris;
    level_iris.center_px = o;
    level_iris.pupil_center_px = to_level(iris.pupil_center_px);
    for (cv::Point2d& p : level_iris.limbus_px) p = to_level(p);
    EyeLids out = FindLidsLevel(level, level_iris, level_options, reach);
    const std::array<double, 2> beside = CanthiBesideR(out, o, r);
    for (LidMargin* m : {&out.upper, &out.lower}) {
      for (cv::Point2d& p : m->contour_px) p = to_photo(p);
      m->tip_px = to_photo(m->tip_px);
      m->pupil_line_px = to_photo(m->pupil_line_px);
    }
    for (cv::Point2d& p : out.canthus_px) p = to_photo(p);
    for (cv::Point2d& p : out.limbus_crossing_px) p = to_photo(p);
    return std::make_pair(out, beside);
  };
  auto [out, first_r] = find_level({h, h});
  if (!out.upper.found || !out.lower.found) return out;
  const SideReachR wider = SideGazeReach(first_r, h);
  if (wider.left == h && wider.right == h) return out;
  auto [again, again_r] = find_level(wider);
  return FarCanthusMovedOut(again, first_r, again_r, wider, h) ? again : out;
}

}  // namespace lidcal::measure
