// IdentifyBoard (calib.h): what board a photo shows, undeclared.
#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "apriltag_adapter.h"
#include "lidcal/calib/calib.h"
#include "tag_layout.h"

namespace lidcal::calib {

namespace detail {

std::optional<cv::Size> VisibleCornerGrid(const cv::Mat& grey) {
  std::vector<cv::Point2f> corners;
  cv::Mat meta;
  if (!cv::findChessboardCornersSB(grey, cv::Size(3, 3), corners, cv::CALIB_CB_LARGER, meta) &&
      !cv::findChessboardCornersSB(grey, cv::Size(3, 3), corners,
                                   cv::CALIB_CB_LARGER | cv::CALIB_CB_EXHAUSTIVE, meta))
    return std::nullopt;
  return cv::Size(std::max(meta.cols, meta.rows), std::min(meta.cols, meta.rows));
}

}  // namespace detail

IdentifiedBoard IdentifyBoard(const cv::Mat& grey) {
  if (grey.type() != CV_8UC1 || grey.empty())
    throw std::invalid_argument("IdentifyBoard: expected a non-empty CV_8UC1 image");
  IdentifiedBoard out;
  // Both searches on a copy at most 1600 px across: enough for either board
  // at the sizes photographed at the eyelid, and quick on every photo.
  cv::Mat small = grey;
  const int long_side = std::max(grey.cols, grey.rows);
  if (long_side > 1600) {
    const double s = 1600.0 / long_side;
    cv::resize(grey, small, cv::Size(), s, s, cv::INTER_AREA);
  }
  // Tags first: a tag grid's squares can pass for a checkerboard's corners.
  for (const char* name : {"tag36h11", "tagStandard41h12"}) {
    const apriltag::Family family(name);
    apriltag::DetectorOptions o;
    o.quad_decimate = 1;
    const std::vector<apriltag::TagDetection> tags = apriltag::Detector(family, o).Detect(small);
    const std::vector<detail::TagSeen> seen = detail::TagsSeen(tags);
    const detail::GridSeen g = detail::InferTagGrid(seen);
    if (g.cols == 0 || g.share < 0.9) continue;
    out.found = true;
    out.spec.type = BoardSpec::Type::kAprilTagGrid;
    out.spec.apriltag_grid = {name, g.cols, g.rows, 0, 0, g.first_id};
    // Gap over tag side: neighbours in a row lie (1 + gap/tag) tag sides apart.
    std::vector<double> ratio;
    for (const detail::TagSeen& a : seen) {
      for (const detail::TagSeen& b : seen) {
        if (b.id != a.id + 1 || (a.id - g.first_id) / g.cols != (b.id - g.first_id) / g.cols)
          continue;
        ratio.push_back(cv::norm(b.center_px - a.center_px) / (0.5 * (a.size_px + b.size_px)) - 1);
      }
    }
    if (!ratio.empty()) {
      std::nth_element(ratio.begin(), ratio.begin() + static_cast<long>(ratio.size() / 2),
                       ratio.end());
      out.gap_to_tag = std::max(0.0, ratio[ratio.size() / 2]);
    }
    return out;
  }
  if (const std::optional<cv::Size> grid = detail::VisibleCornerGrid(small)) {
    out.found = true;
    out.spec.type = BoardSpec::Type::kCheckerboard;
    out.spec.checkerboard.cols = grid->width;
    out.spec.checkerboard.rows = grid->height;
  }
  return out;
}

}  // namespace lidcal::calib
