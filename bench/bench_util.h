// Shared by lidcal's benchmark and accuracy programs.
#pragma once

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

#include "lidcal/calib/calib.h"
#include "lidcal/core/image_io.h"
#include "lidcal/render/render.h"

namespace lidcal::bench {

struct RenderedBoard {
  cv::Mat grey;
  OrderedJson truth;  // truth.json's "board" block
};

inline RenderedBoard RenderBoard(render::SessionSpec spec) {
  spec.board_only = true;
  const render::RenderedSession s = render::RenderSession(spec);
  return {ToGrey(DecodeImage(s.images[0].bytes, s.images[0].name)), s.truth["board"]};
}

inline std::vector<cv::Point2d> TruePoints(const OrderedJson& board) {
  std::vector<cv::Point2d> t;
  if (board.contains("corners_px")) {
    for (const auto& p : board["corners_px"])
      t.emplace_back(p[0].get<double>(), p[1].get<double>());
  } else {
    for (const auto& tag : board["tags"]) {
      for (const auto& p : tag["corners_px"])
        t.emplace_back(p[0].get<double>(), p[1].get<double>());
    }
  }
  return t;
}

// RMS distance from each detected point to the nearest true point.
inline double CornerRmsPx(const std::vector<cv::Point2d>& found, const OrderedJson& board) {
  const std::vector<cv::Point2d> t = TruePoints(board);
  if (found.empty()) return NAN;
  double ss = 0;
  for (const cv::Point2d& p : found) {
    double best = 1e18;
    for (const cv::Point2d& q : t) best = std::min(best, cv::norm(p - q));
    ss += best * best;
  }
  return std::sqrt(ss / static_cast<double>(found.size()));
}

}  // namespace lidcal::bench
