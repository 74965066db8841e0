// A one-eye close-up's lids as the median of three readings
// (close_up_readings.h).
#include "close_up_readings.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "contour.h"
#include "lidcal/measure/lids.h"
#include "median.h"
#include "resample.h"

namespace lidcal::measure::detail {

namespace {

// One other reading's lids, mapped back to the photo's pixels.
struct Reading {
  bool found = false;
  std::array<LidMargin, 2> lids;  // upper, lower
};

// Its eye is the found one nearest the photo's own (at `iris_px`, radius
// `radius_px`), and only when its iris centre lies within that radius of it:
// another disc is another eye, not a reading of this one.
Reading ReadingOf(const PhotoMeasurement& other, const cv::Point2d& iris_px, double radius_px,
                  const std::function<cv::Point2d(const cv::Point2d&)>& back, bool mirrored) {
  Reading out;
  const EyeMeasurement* eye = nullptr;
  double best = radius_px;
  for (const EyeMeasurement& e : other.eyes) {
    if (!e.found) continue;
    const double d = cv::norm(back(e.iris.center_px) - iris_px);
    if (d < best) {
      best = d;
      eye = &e;
    }
  }
  if (!eye) return out;
  out.found = true;
  out.lids = {eye->lids.upper, eye->lids.lower};
  for (LidMargin& m : out.lids) {
    for (cv::Point2d& p : m.contour_px) p = back(p);
    if (mirrored) std::reverse(m.contour_px.begin(), m.contour_px.end());
    m.tip_px = back(m.tip_px);
  }
  return out;
}

}  // namespace

void MedianOfCloseUpReadings(const cv::Mat& grey,
                             const std::function<PhotoMeasurement(const cv::Mat&)>& measure_once,
                             PhotoMeasurement* m) {
  bool any = false;
  for (const EyeMeasurement& e : m->eyes) any = any || e.lids.upper.found || e.lids.lower.found;
  if (!any) return;
  cv::Mat mirrored, reduced;
  cv::flip(grey, mirrored, 1);
  cv::resize(grey, reduced, cv::Size(), kCloseUpReadingScale, kCloseUpReadingScale, cv::INTER_AREA);
  const PhotoMeasurement pm = measure_once(mirrored), pr = measure_once(reduced);
  const double flip_x = grey.cols - 1;
  const auto from_mirrored = [flip_x](const cv::Point2d& p) {
    return cv::Point2d(flip_x - p.x, p.y);
  };
  const auto from_reduced = [](const cv::Point2d& p) { return Unscale(p, kCloseUpReadingScale); };
  for (EyeMeasurement& eye : m->eyes) {
    if (!eye.found) continue;
    const cv::Point2d c = eye.iris.center_px;
    const double radius = eye.iris.radius_px;
    const std::array<Reading, 2> others{ReadingOf(pm, c, radius, from_mirrored, true),
                                        ReadingOf(pr, c, radius, from_reduced, false)};
    for (size_t l = 0; l < 2; ++l) {
      LidMargin& lid = l == 0 ? eye.lids.upper : eye.lids.lower;
      if (!lid.found) continue;
      // The other readings that found this lid.
      std::vector<const LidMargin*> read;
      for (const Reading& r : others)
        if (r.found && r.lids[l].found) read.push_back(&r.lids[l]);
      // The readings' heights at column x, the photo's own (`own_y`) first.
      const auto heights_at = [&](double x, double own_y) {
        std::vector<double> ys{own_y};
        for (const LidMargin* r : read)
          if (const double y = HeightAt(r->contour_px, x); std::isfinite(y)) ys.push_back(y);
        return ys;
      };
      std::vector<double> tip_x{lid.tip_px.x}, tip_y{lid.tip_px.y};
      for (const LidMargin* r : read) {
        tip_x.push_back(r->tip_px.x);
        tip_y.push_back(r->tip_px.y);
      }
      const double pupil_y = MiddleMedian(heights_at(lid.pupil_line_px.x, lid.pupil_line_px.y));
      std::vector<cv::Point2d> contour = lid.contour_px;
      // The readings' spread about their median near the iris
      // (LidQuality::readings_spread_r).
      std::vector<double> spread_r;
      for (cv::Point2d& p : contour) {
        const std::vector<double> ys = heights_at(p.x, p.y);
        p.y = MiddleMedian(ys);
        if (ys.size() < 2 || std::abs(p.x - c.x) > kCompareR * radius) continue;
        double largest = 0;
        for (double y : ys) largest = std::max(largest, std::abs(y - p.y));
        spread_r.push_back(largest / radius);
      }
      lid.contour_px = std::move(contour);
      lid.tip_px = cv::Point2d(MiddleMedian(tip_x), MiddleMedian(tip_y));
      lid.pupil_line_px.y = pupil_y;
      if (!spread_r.empty()) lid.quality.readings_spread_r = Median(spread_r);
      lid.confidence = LidConfidence(lid.quality, radius);
    }
  }
}

}  // namespace lidcal::measure::detail
