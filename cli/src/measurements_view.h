// Lenient readers of measurements.json's parts for the commands that draw or
// compare (report, validate): a missing or malformed field reads as absent,
// since measure wrote the file and validated it on reading.
#pragma once

#include <optional>

#include <opencv2/core.hpp>

#include "lidcal/core/json_io.h"

namespace lidcal::cli {

// A [x, y] pair of numbers, or nothing.
inline std::optional<cv::Point2d> PointOf(const Json& j) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number()) return std::nullopt;
  return cv::Point2d(j[0].get<double>(), j[1].get<double>());
}

// object[key] as a [x, y] pair, or nothing.
inline std::optional<cv::Point2d> PointOf(const Json& object, const char* key) {
  if (!object.is_object() || !object.contains(key)) return std::nullopt;
  return PointOf(object[key]);
}

// images[i].eyes.<side> ("right" or "left"), or null.
inline const Json* EyeOf(const Json& image, const char* side) {
  if (!image.is_object() || !image.contains("eyes") || !image["eyes"].is_object() ||
      !image["eyes"].contains(side) || !image["eyes"][side].is_object())
    return nullptr;
  return &image["eyes"][side];
}

}  // namespace lidcal::cli
