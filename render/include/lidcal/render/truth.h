// Helpers for comparing detections with a rendered board's truth (used by the
// tests and the benchmark programs).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "lidcal/core/json_io.h"
#include "lidcal/render/render.h"

namespace lidcal::render {

// A board photo alone (spec.board_only is set) as 8-bit grey, with the
// truth.json "board" block.
struct RenderedBoard {
  cv::Mat grey;
  OrderedJson truth;
};
RenderedBoard RenderBoardPhoto(SessionSpec spec);

// Every true point of the board in pixels: checkerboard corners, or the four
// black-border corners of every tag.
std::vector<cv::Point2d> TrueBoardPointsPx(const OrderedJson& board_truth);

// RMS distance from each found point to the nearest true point (NaN for none).
double CornerRmsPx(const std::vector<cv::Point2d>& found, const OrderedJson& board_truth);

}  // namespace lidcal::render
