// An image turned about its centre on a canvas that holds all of it: the eye
// locator's levelled copy of a rolled head, and the benches' and tests' rolled
// copies of real photos.
#pragma once

#include <opencv2/core.hpp>

namespace lidcal {

struct TurnedImage {
  cv::Mat image;
  cv::Matx23d from_original;  // original px → turned px
  cv::Point2d operator()(const cv::Point2d& original_px) const;
};

// `image` turned by `deg` about the centre of its pixel grid, counter-clockwise
// on screen (OpenCV's sense; y down), bilinear, on a canvas widened to hold
// all of it. The canvas's corners carry the edge pixels on (replicated), so
// they make no edges of their own. deg 0 returns the image itself (shared)
// and the identity.
TurnedImage TurnOnWidenedCanvas(const cv::Mat& image, double deg);

}  // namespace lidcal
