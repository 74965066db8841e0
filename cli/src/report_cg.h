// The CG lids beside the photos, for report.html: for each gaze photo and eye,
// the photo's crop and the rig's deformed mesh drawn at the same pixels with
// the renderer's rasteriser (render/mesh_view.h), the measured and the
// predicted lid margins drawn over both.
//
// Alignment: the mesh's x and y (its head axes, mm) are mm on the board plane
// (calibration.json), turned by the head's roll when the session was measured
// rolled; each eye is placed so that the midpoint of its two lid tips at rest
// (the rig's feature points) lies on the midpoint of the lid tips measured in
// the 0° photo, and moved with the head's shift in each photo.
//
// The predicted margin is the 0° photo's measured margin moved by the rig:
// each of its points is lifted onto the rest mesh, moved by the muscles at the
// photo's gaze (Σ k_m(θ) · field_m), and drawn back into the photo. The
// predicted tip is the 0° tip moved by the rig's displacement of the lid's
// feature point, as validate predicts it.
#pragma once

#include <array>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <opencv2/core.hpp>

#include "lidcal/core/json_io.h"

namespace lidcal::cli {

struct CgEye {
  cv::Mat photo;     // the photo's crop (BGR), margins drawn; empty when unavailable
  cv::Mat cg;        // the CG view of the same pixels, margins drawn; empty when unavailable
  std::string note;  // why a view is missing, else empty
  double scale = 1;  // crop px per photo px
  // Measured and predicted tip, crop px at that scale; NaN when absent.
  static constexpr double kAbsent = std::numeric_limits<double>::quiet_NaN();
  cv::Point2d measured_tip[2] = {{kAbsent, kAbsent}, {kAbsent, kAbsent}};  // [upper, lower]
  cv::Point2d predicted_tip[2] = {{kAbsent, kAbsent}, {kAbsent, kAbsent}};
};

class CgViews {
 public:
  // `rig_path`: rig.json (its "mesh" relative to it); `photos_dir`: where
  // measurements.json's photo files are. Never throws for a missing or
  // unusable mesh or photo: available() is false (or an eye's note says why).
  CgViews(const std::filesystem::path& rig_path, const std::filesystem::path& photos_dir,
          const Json& calibration, const Json& measurements);
  ~CgViews();
  bool available() const;
  const std::string& why() const;  // when not available
  // Both eyes ([0] right, [1] left) of measurements.json's images[image],
  // each drawn at most `max_width_px` wide: the photo is read and the mesh
  // deformed once for both.
  std::array<CgEye, 2> Eyes(size_t image, int max_width_px) const;

 private:
  struct State;
  CgEye EyeIn(const Json& image, const cv::Mat& photo,
              const std::vector<Eigen::Vector3d>& moved_head, double gaze_deg, int side,
              int max_width_px) const;
  std::unique_ptr<State> s_;
  std::string why_;
};

}  // namespace lidcal::cli
