#include "lidcal/render/truth.h"

#include <cmath>

#include "lidcal/core/image_io.h"

namespace lidcal::render {

RenderedBoard RenderBoardPhoto(SessionSpec spec) {
  spec.board_only = true;
  const RenderedSession s = RenderSession(spec);
  return {ToGrey(DecodeImage(s.images[0].bytes, s.images[0].name)), s.truth["board"]};
}

std::vector<cv::Point2d> TrueBoardPointsPx(const OrderedJson& board) {
  std::vector<cv::Point2d> t;
  const auto add = [&t](const OrderedJson& points) {
    for (const auto& p : points) t.emplace_back(p[0].get<double>(), p[1].get<double>());
  };
  if (board.contains("corners_px")) {
    add(board["corners_px"]);
  } else {
    for (const auto& tag : board["tags"]) add(tag["corners_px"]);
  }
  return t;
}

double CornerRmsPx(const std::vector<cv::Point2d>& found, const OrderedJson& board) {
  if (found.empty()) return NAN;
  const std::vector<cv::Point2d> t = TrueBoardPointsPx(board);
  double ss = 0;
  for (const cv::Point2d& p : found) {
    double best = 1e18;
    for (const cv::Point2d& q : t) best = std::min(best, cv::norm(p - q));
    ss += best * best;
  }
  return std::sqrt(ss / static_cast<double>(found.size()));
}

}  // namespace lidcal::render
