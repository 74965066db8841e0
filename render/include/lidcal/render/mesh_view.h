// A face mesh seen from the camera, drawn with the renderer's plane
// rasteriser (exact area integration at edges): how the report shows the CG
// lids beside the photos.
//
// The view is orthographic along −z onto a plane whose (x, y) are mm on the
// board plane (x toward the image right, y up, z toward the camera), and the
// plane maps to image pixels by a homography. At the lids, a few mm deep at
// 300 mm or more from the camera, the parallax orthography ignores is under
// 1 % of a lid's displacement.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace lidcal::render {

// A triangle mesh in the view's frame, with the front-most surface at a plane
// point found through a uniform grid of triangle bins.
class MeshDepth {
 public:
  // `positions_mm`: x, y, z per vertex; `triangles`: 3 vertex indices each
  // (out-of-range indices are skipped).
  MeshDepth(std::vector<cv::Vec3d> positions_mm, const std::vector<std::uint32_t>& triangles);
  struct Hit {
    double z_mm = 0;
    cv::Vec3d normal;  // interpolated vertex normal, unit, facing +z
  };
  // The front-most (largest z) surface at plane point (x, y), if any.
  std::optional<Hit> At(double x_mm, double y_mm) const;

 private:
  std::vector<cv::Vec3d> p_;
  std::vector<cv::Vec3d> n_;  // vertex normals
  std::vector<std::array<std::uint32_t, 3>> tri_;
  cv::Vec2d lo_, cell_;
  int cols_ = 0, rows_ = 0;
  std::vector<std::vector<std::uint32_t>> bins_;
};

// An eyeball: a sphere with the iris and pupil as caps around the gaze
// direction (pitched up by gaze_deg from +z).
struct MeshViewEye {
  cv::Vec3d center_mm;
  double radius_mm = 12;
  double gaze_deg = 0;
};

struct MeshViewOptions {
  cv::Vec3d light_dir = {-0.3, 0.5, 1.0};  // toward the light; normalised
  double ambient = 0.25;
  double iris_radius_mm = 5.9;  // a typical adult iris
  double pupil_radius_mm = 2.0;
  int supersamples = 13;  // 13, 21, 34, 55 or 89 at edges
  bool IsValid(std::string* why) const;
};

// The mesh and eyeballs drawn into an 8-bit BGR image of `size`, where image
// pixel = px_from_plane · (x, y, 1). Skin is grey with Lambert shading; the
// sclera, iris and pupil are drawn where an eyeball is in front of the skin.
// Deterministic. Throws std::invalid_argument for invalid options.
cv::Mat RenderMeshView(const MeshDepth& mesh, const std::vector<MeshViewEye>& eyes,
                       const cv::Matx33d& px_from_plane, cv::Size size,
                       const MeshViewOptions& options = {});

}  // namespace lidcal::render
