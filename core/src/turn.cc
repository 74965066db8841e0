#include "lidcal/core/turn.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace lidcal {

cv::Point2d TurnedImage::operator()(const cv::Point2d& p) const {
  const cv::Matx23d& m = from_original;
  return {m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2), m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2)};
}

TurnedImage TurnOnWidenedCanvas(const cv::Mat& image, double deg) {
  TurnedImage t;
  t.from_original = cv::Matx23d(1, 0, 0, 0, 1, 0);
  if (deg == 0) {
    t.image = image;
    return t;
  }
  cv::Mat m = cv::getRotationMatrix2D(
      cv::Point2f(static_cast<float>(image.cols - 1) / 2, static_cast<float>(image.rows - 1) / 2),
      deg, 1.0);
  const double c = std::abs(m.at<double>(0, 0)), s = std::abs(m.at<double>(0, 1));
  const int w = static_cast<int>(std::ceil(image.cols * c + image.rows * s)),
            h = static_cast<int>(std::ceil(image.cols * s + image.rows * c));
  m.at<double>(0, 2) += (w - image.cols) / 2.0;
  m.at<double>(1, 2) += (h - image.rows) / 2.0;
  cv::warpAffine(image, t.image, m, cv::Size(w, h), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  t.from_original = cv::Matx23d(m.ptr<double>());
  return t;
}

}  // namespace lidcal
