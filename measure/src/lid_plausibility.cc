#include "lid_plausibility.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "median.h"

namespace lidcal::measure::detail {
namespace {

// How fast a lid found beyond an open eye's limits (max_upper_above_r,
// max_fissure_r, or their retracted values) loses plausibility: one spread is
// a tenth of the limit, the uncertainty of the iris radius found on a small or
// blurred eye (half a pixel on a 5 px radius), by which both ratios scale.
constexpr double kLimitSpread = 0.1;

std::string Fixed2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

}  // namespace

std::string DoubtBeyondAnOpenEye(const cv::Mat& grey, cv::Point2d c, double r, double sigma,
                                 const LidOptions& options, EyeLids* out) {
  // Sclera between the limbus and a lid found beyond it (at the pupil line,
  // 0.25 R either side): its mean grey more than 8 levels over the iris's
  // own (the median of its ring 0.55-0.85 R out, within 0.5 R of the
  // centre's row), and that ring itself 8 levels over the pupil (the darkest
  // tenth within 0.25 R of the centre): a pupil taken for the iris has the
  // true iris around it, as bright as sclera against the pupil, and no ring
  // brighter than its centre.
  // False when the gap is under 2 rows.
  const auto sclera_shows = [&](const LidMargin& m, bool above) {
    const int margin_px = static_cast<int>(std::ceil(2 * sigma)) + 2;
    const double limbus_y = above ? c.y - r : c.y + r;
    const double lid_y = m.pupil_line_px.y;
    const int y0 = static_cast<int>(std::lround(above ? lid_y + margin_px : limbus_y + margin_px));
    const int y1 = static_cast<int>(std::lround(above ? limbus_y - margin_px : lid_y - margin_px));
    if (y1 - y0 < 1) return false;
    double gap = 0;
    int n_gap = 0;
    std::vector<double> ring, centre;
    const int x0 = std::max(0, static_cast<int>(std::floor(c.x - r)));
    const int x1 = std::min(grey.cols - 1, static_cast<int>(std::ceil(c.x + r)));
    const int g0 = std::max(0, static_cast<int>(std::ceil(c.x - 0.25 * r)));
    const int g1 = std::min(grey.cols - 1, static_cast<int>(std::floor(c.x + 0.25 * r)));
    for (int y = std::max(0, y0); y <= std::min(grey.rows - 1, y1); ++y)
      for (int x = g0; x <= g1; ++x) gap += grey.at<unsigned char>(y, x), ++n_gap;
    for (int y = std::max(0, static_cast<int>(c.y - 0.5 * r));
         y <= std::min(grey.rows - 1, static_cast<int>(c.y + 0.5 * r)); ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double d = std::hypot(x - c.x, y - c.y);
        if (d > 0.55 * r && d < 0.85 * r) ring.push_back(grey.at<unsigned char>(y, x));
        if (d < 0.25 * r) centre.push_back(grey.at<unsigned char>(y, x));
      }
    }
    if (n_gap == 0 || ring.size() < 10 || centre.size() < 10) return false;
    // The ring's median and the centre's darkest tenth: a catchlight or a
    // glasses' reflection across the eye brightens parts of both, not the
    // pupil's darkest part.
    std::nth_element(centre.begin(), centre.begin() + static_cast<long>(centre.size() / 10),
                     centre.end());
    const double ring_grey = Median(ring), pupil_grey = centre[centre.size() / 10];
    return gap / n_gap > ring_grey + 8 && ring_grey > pupil_grey + 8;
  };
  const bool upper_retracted =
      out->upper.found && out->upper.pupil_line_px.y < c.y - r && sclera_shows(out->upper, true);
  const bool lower_retracted =
      out->lower.found && out->lower.pupil_line_px.y > c.y + r && sclera_shows(out->lower, false);
  const double upper_limit =
      upper_retracted ? options.retracted_upper_above_r : options.max_upper_above_r;
  // Beyond an open eye's limits the lids are kept but doubted (LidMargin::doubt,
  // LidQuality::plausibility): on a small or blurred real eye the iris found is
  // often too small, and the lids right.
  const auto doubt = [](LidMargin* m, double z, const std::string& why) {
    m->quality.plausibility *= std::exp(-0.5 * z * z);
    m->doubt = m->doubt.empty() ? why : m->doubt + "; " + why;
  };
  if (out->upper.found && out->upper.pupil_line_px.y < c.y - upper_limit * r) {
    const double above_r = (c.y - out->upper.pupil_line_px.y) / r;
    char buf[240];
    std::snprintf(
        buf, sizeof buf,
        "the upper lid found lies %.3f iris radii above the iris centre (over %s), so "
        "it or the iris found may be wrong",
        above_r,
        (upper_retracted
             ? "retracted_upper_above_r " + Fixed2(upper_limit) + ", sclera above the iris"
             : "max_upper_above_r " + Fixed2(upper_limit) + ", no sclera above the iris")
            .c_str());
    doubt(&out->upper, (above_r / upper_limit - 1) / kLimitSpread, buf);
  }
  if (out->upper.found && out->lower.found) {
    const double fissure = out->lower.pupil_line_px.y - out->upper.pupil_line_px.y;
    if (fissure < 0) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "the lids found cross: the upper lies %.1f px below the lower at the pupil "
                    "line, so one of them is wrong",
                    -fissure);
      return buf;
    }
    if (fissure < options.min_fissure_r * r) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "eye closed or nearly closed: fissure %.1f px at the pupil line (under %.2f "
                    "iris radii)",
                    fissure, options.min_fissure_r);
      return buf;
    }
    const bool retracted = upper_retracted || lower_retracted;
    const double fissure_limit = retracted ? options.retracted_fissure_r : options.max_fissure_r;
    if (fissure > fissure_limit * r) {
      char buf[240];
      std::snprintf(
          buf, sizeof buf,
          "the fissure found is %.3f iris radii tall at the pupil line (over %s), so "
          "the lids or the iris found may be wrong",
          fissure / r,
          (retracted ? "retracted_fissure_r " + Fixed2(fissure_limit) + ", sclera beyond the iris"
                     : "max_fissure_r " + Fixed2(fissure_limit) + ", no sclera beyond the iris")
              .c_str());
      const double z = (fissure / (fissure_limit * r) - 1) / kLimitSpread;
      doubt(&out->upper, z, buf);
      doubt(&out->lower, z, buf);
    }
    if (out->upper.pupil_line_px.y > c.y) {
      // Lower than the pupil's centre in severe ptosis, or a lid found on
      // the iris's lower edge: doubted in tenths of an iris radius below it.
      const double below_r = (out->upper.pupil_line_px.y - c.y) / r;
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "the upper lid found lies %.3f iris radii below the iris centre, so the eye "
                    "is half-closed or the lid or the iris found may be wrong",
                    below_r);
      doubt(&out->upper, below_r / kLimitSpread, buf);
    }
  }
  return {};
}

}  // namespace lidcal::measure::detail
