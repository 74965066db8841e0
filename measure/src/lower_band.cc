// The lower margin placed on the lower lid's bright band (lower_band.h).
#include "lower_band.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "median.h"
#include "path.h"

namespace lidcal::measure::detail {

bool PlaceLowerMargin(const LowerBandSearch& search, const LidOptions& options, bool allow_direct,
                      Trace* lo, double* band_px) {
  const cv::Mat& gy = search.gy;
  const std::vector<int>& cols = search.cols;
  const cv::Point2d origin = search.origin, c = search.c;
  const double r = search.r, sigma = search.sigma, pupil_r = search.pupil_r;
  const double inside_limbus = search.inside_limbus;
  const int max_jump = search.max_jump, suppress = search.suppress;
  const int reach = static_cast<int>(std::ceil(std::max(0.12 * r, 2.5 * sigma + 2)));
  // Where the lid rises across the iris to one canthus, its offset is fitted
  // at the other side's exit only (ScleraOffset's far_only).
  int far_only = -1;
  if (search.lower_rises[0] != search.lower_rises[1]) far_only = search.lower_rises[0] ? 1 : 0;
  std::vector<double> widths;
  std::vector<double> top(cols.size(), NAN);
  // The band's top over the iris: a smooth path (Viterbi, as for the lids)
  // through the dark-above edges within `reach` above the lower side, so that
  // the pupil's or the iris pattern's lower edges cannot pull single columns.
  std::vector<size_t> over;
  std::vector<bool> is_direct(cols.size(), false);
  for (size_t j = 0; j < cols.size(); ++j) {
    const Sample& s = lo->samples[j];
    if (!s.kept || std::abs(s.x - c.x) >= r) continue;
    if (allow_direct && std::hypot(s.x - c.x, s.y - c.y) < inside_limbus) {
      top[j] = s.y;  // on the iris's edge against the lid: the margin itself
      is_direct[j] = true;
    } else {
      over.push_back(j);
    }
  }
  std::vector<int> top_path;
  if (over.size() >= 5) {
    cv::Mat score(gy.rows, static_cast<int>(over.size()), CV_32F, cv::Scalar(0));
    std::vector<int> tlo(over.size()), thi(over.size()), tcols(over.size());
    std::vector<double> peak;
    for (size_t i = 0; i < over.size(); ++i) {
      const size_t j = over[i];
      const int y1 = static_cast<int>(std::lround(lo->samples[j].y - origin.y));
      tcols[i] = cols[j];
      tlo[i] = std::max(1, y1 - reach);
      thi[i] = std::max(tlo[i], y1 - 1);
      float m = 0;
      for (int y = tlo[i]; y <= thi[i]; ++y) {
        const double dx = cols[j] + origin.x - c.x, dy = y + origin.y - c.y;
        if (std::hypot(dx, dy) < pupil_r) continue;
        const float v = std::max(0.0f, gy.at<float>(y, cols[j]));
        score.at<float>(y, static_cast<int>(i)) = v;
        m = std::max(m, v);
      }
      peak.push_back(m);
    }
    const double norm = Median(peak);
    if (norm > 1e-3) {
      // Hypotheses as for the lids; the top is the nearest the lower side
      // (the deepest) whose support reaches inner_support_share of the best:
      // the pupil's lower edge can be stronger, but it lies higher.
      score /= norm;
      cv::Mat masked = score.clone();
      std::vector<std::vector<int>> paths;
      std::vector<double> support, depth;
      for (int h = 0; h < std::max(1, options.hypotheses); ++h) {
        std::vector<int> p = BestPath(masked, tcols, tlo, thi, max_jump, options.slope_penalty);
        if (p.empty()) break;
        double along = 0, deep = 0;
        for (size_t i = 0; i < p.size(); ++i) {
          float v = 0;
          for (int y = std::max(0, p[i] - 1); y <= std::min(score.rows - 1, p[i] + 1); ++y)
            v = std::max(v, score.at<float>(y, static_cast<int>(i)));
          along += v;
          deep += p[i] - thi[i];
          for (int y = std::max(0, p[i] - suppress); y <= std::min(score.rows - 1, p[i] + suppress);
               ++y)
            masked.at<float>(y, static_cast<int>(i)) = 0;
        }
        support.push_back(along / static_cast<double>(p.size()));
        depth.push_back(deep / static_cast<double>(p.size()));
        paths.push_back(std::move(p));
      }
      if (!paths.empty()) {
        const double top_support = *std::max_element(support.begin(), support.end());
        size_t pick = 0;
        for (size_t h = 0; h < paths.size(); ++h) {
          if (support[h] >= options.inner_support_share * top_support &&
              (support[pick] < options.inner_support_share * top_support || depth[h] > depth[pick]))
            pick = h;
        }
        top_path = paths[pick];
      }
    }
    for (size_t i = 0; i < top_path.size(); ++i) {
      const size_t j = over[i];
      const Sample& s = lo->samples[j];
      const int y1 = static_cast<int>(std::lround(s.y - origin.y));
      const float neg = -gy.at<float>(y1, cols[j]);
      int best = -1;
      float best_v = 0;
      for (int y = std::max(1, top_path[i] - 2); y <= std::min(y1 - 1, top_path[i] + 2); ++y) {
        const float v = gy.at<float>(y, cols[j]);
        if (v > best_v && v >= gy.at<float>(y - 1, cols[j]) && v >= gy.at<float>(y + 1, cols[j])) {
          best_v = v;
          best = y;
        }
      }
      if (best < 0 || best_v < 0.3f * neg) continue;
      const double gm = gy.at<float>(best - 1, cols[j]), gp = gy.at<float>(best + 1, cols[j]);
      const double den = gm - 2 * best_v + gp;
      const double y0 =
          best + (den < 0 ? std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5) : 0.0) + origin.y;
      if (std::hypot(s.x - c.x, y0 - c.y) > r - 2 * sigma - 1) continue;  // not over the iris
      top[j] = y0;
      widths.push_back(s.y - y0);
    }
  }
  double band = NAN;
  bool measured_band = widths.size() >= 5;
  if (measured_band) {
    band = Median(widths);
    const double joint = ScleraOffset(lo->samples, top, c.x, r, far_only);
    if (std::isfinite(joint) && joint > 0 && joint < band + 1) band = joint;
  } else if (std::count(is_direct.begin(), is_direct.end(), true) >= 5) {
    const double joint = ScleraOffset(lo->samples, top, c.x, r, far_only);
    // An offset over 0.12 R (0.7 mm) is far more than a wet line's width:
    // the points inside the limbus were the limbus's own blur over sclera
    // that shows below the iris, not the lid cutting it.
    if (joint > 0.12 * r) return false;
    if (std::isfinite(joint)) {
      band = std::max(0.0, joint);
      measured_band = true;
    } else if (options.lower_band_px >= 0) {
      band = options.lower_band_px;
    }
  } else if (options.lower_band_px >= 0) {
    band = options.lower_band_px;
  } else if (const double beside = BandTopOverSclera(
                 gy, cols, origin, c, r, static_cast<int>(std::ceil(1.5 * sigma)) + 1, reach, *lo);
             beside > 0) {
    // No iris against the lid and no other photo's band: the band's top seen
    // over the sclera, where the band is darker than the sclera above it.
    // For this photo only: a band measured against the iris is the better
    // hint for the session's other photos.
    band = beside;
  }
  *band_px = measured_band ? band : NAN;
  if (!std::isnan(band) && options.margin == "globe") {
    for (size_t j = 0; j < cols.size(); ++j) {
      Sample& s = lo->samples[j];
      s.y = std::isnan(top[j]) ? s.y - band : top[j];
    }
  } else if (!std::isnan(band)) {
    // margin "lash": the band's lower side everywhere, also where the
    // margin was found on the iris's edge.
    for (size_t j = 0; j < cols.size(); ++j)
      if (is_direct[j]) lo->samples[j].y += band;
  }
  return true;
}

}  // namespace lidcal::measure::detail
