#include "lid_recheck.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "contour.h"
#include "lid_search.h"
#include "median.h"
#include "resample.h"

namespace lidcal::measure::detail {

namespace {

// The copy's iris radius at most, px: 17 px across the lash band (0.17 R),
// still well resolved; a larger copy only costs time (on a 12 MP photo's
// 250 px iris, reduced 0.75 times, the second search took 44 ms an eye).
constexpr double kMaxCopyIrisPx = 100;

}  // namespace

void RecheckLids(const cv::Mat& grey, const IrisResult& iris, const LidOptions& options,
                 double max_scale, EyeLids* lids) {
  if (!lids->upper.found && !lids->lower.found) return;
  const double r = iris.radius_px;
  const double scale = std::min(max_scale, kMaxCopyIrisPx / r);
  // The search's window with half a radius to spare for its smoothing and
  // padding.
  const SearchReachR reach = LidSearchReachR(options);
  const double half_w = (reach.across + 0.5) * r;
  const double up = (reach.up + 0.5) * r;
  const double down = (reach.down + 0.5) * r;
  const cv::Rect box =
      cv::Rect(static_cast<int>(std::floor(iris.center_px.x - half_w)),
               static_cast<int>(std::floor(iris.center_px.y - up)),
               static_cast<int>(std::ceil(2 * half_w)), static_cast<int>(std::ceil(up + down))) &
      cv::Rect(0, 0, grey.cols, grey.rows);
  if (box.width < 8 || box.height < 8) return;
  cv::Mat small;
  cv::resize(grey(box), small, cv::Size(), scale, scale, cv::INTER_AREA);
  const cv::Point2d tl(box.tl());
  const auto to_small = [&](const cv::Point2d& p) { return Rescale(p - tl, scale); };
  const auto from_small = [&](const cv::Point2d& p) { return Unscale(p, scale) + tl; };
  IrisResult reduced = MappedIris(iris, to_small, [scale](double v) { return v * scale; });
  // Exactly the copy's radius when the copy is capped: r * (kMaxCopyIrisPx /
  // r) can come out an ulp under it, and the lids' column step (r / 40 px,
  // rounded) then flips between 2 and 3 with the photo's radius bits (the
  // rechecked lids, and the confidence from them, moved on 4 of 67 turned
  // clinical close-ups with an iris mapped through a resampled copy and back).
  if (scale < max_scale) reduced.radius_px = kMaxCopyIrisPx;
  LidOptions reduced_options = options;
  if (reduced_options.lower_band_px >= 0) reduced_options.lower_band_px *= scale;
  if (reduced_options.upper_band_px >= 0) reduced_options.upper_band_px *= scale;
  EyeLids again = FindLids(small, reduced, reduced_options);
  for (LidMargin* a : {&again.upper, &again.lower})
    for (cv::Point2d& p : a->contour_px) p = from_small(p);
  for (int k = 0; k < 2; ++k) {
    LidMargin& m = k == 0 ? lids->upper : lids->lower;
    const LidMargin& a = k == 0 ? again.upper : again.lower;
    if (!m.found || !a.found) continue;
    std::vector<double> moved_r;
    for (const cv::Point2d& p : m.contour_px) {
      if (std::abs(p.x - iris.center_px.x) > kCompareR * r) continue;
      const double y = HeightAt(a.contour_px, p.x);
      if (std::isfinite(y)) moved_r.push_back(std::abs(y - p.y) / r);
    }
    if (!moved_r.empty()) m.quality.rescale_shift_r = Median(moved_r);
  }
}

}  // namespace lidcal::measure::detail
