// Plane-to-image rasterisation with exact area integration, and photo effects.
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "lidcal/render/render.h"

namespace lidcal::render {

// A 2-D scene on the eyelid plane (plane mm). Classify returns a region id in
// [0, kMaxRegions); Color returns linear RGB in [0, 1] for a region at a point
// (called at the centroid of the region's samples inside one pixel).
class PlaneScene {
 public:
  static constexpr int kMaxRegions = 16;
  virtual ~PlaneScene() = default;
  virtual int Classify(const cv::Vec2d& plane_mm) const = 0;
  virtual cv::Vec3f Color(int region, const cv::Vec2d& plane_mm) const = 0;
};

// The pinhole camera: image px from plane mm, and its inverse.
struct Camera {
  cv::Matx33d px_from_plane;
  cv::Matx33d plane_from_px;
  int width = 0;
  int height = 0;
};
Camera MakeCamera(const CameraOptions& options);

cv::Vec2d Apply(const cv::Matx33d& h, const cv::Vec2d& p);

// Renders `scene` into a CV_32FC3 RGB image (values in [0, 1]).
cv::Mat Rasterize(const PlaneScene& scene, const Camera& camera, int supersamples);

// Vignetting, blur, noise, quantisation and encoding. Returns the file bytes
// (JPEG, or PNG when effects.jpeg_quality == 0).
std::string FinishPhoto(const cv::Mat& rgb, const PhotoEffects& effects, std::uint64_t seed);

}  // namespace lidcal::render
