// lidcal::calib — pixel-to-mm calibration from photos of a board held at the
// eyelid plane (DESIGN.md "Calibration").
//
// DetectBoard finds the board's points in one photo: checkerboard inner corners
// (OpenCV's findChessboardCornersSB on a reduced copy of a large photo, then
// refined at full resolution) or AprilTag-grid tag corners (AprilTag 3, any
// family it ships; part of the grid may be hidden or out of frame). Calibrate
// turns the detections into the board-plane homography `board_mm_from_px` of the
// first photo (robust to bad points), the plane's scale `mm_per_px` at the
// board centre with its standard deviation propagated from the corner noise,
// per-photo reprojection RMS, and, given three or more photos in different
// poses, the camera's intrinsics and lens distortion.
//
// Pixel convention (DESIGN.md): origin at the centre of the top-left pixel, x
// right, y down. Board frame: mm, x along the columns, y along the rows, origin
// at the first inner corner (checkerboard) or at the top-left corner of the
// black border of tag `first_id` (AprilTag grid; tag (c, r) has id
// first_id + r * cols + c). A checkerboard's frame may come out rotated by 180°
// (its pattern is symmetric); the scale does not depend on it.
//
// No I/O here: images come in as cv::Mat, results go out as structs.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lidcal/core/json_io.h"
#include "lidcal/core/session.h"

namespace lidcal::calib {

struct CalibOptions {
  // Checkerboards in photos whose long side exceeds this are detected on a copy
  // reduced to it, then every corner is refined on the full-resolution photo.
  int detect_max_side_px = 1000;
  // AprilTag: quads are found on the photo decimated by this factor (edges are
  // refined on the full photo); 0 picks it from the photo size (1 up to 2 MP, 2 up
  // to 8 MP, else 3).
  double apriltag_decimate = 0;
  int apriltag_max_hamming =
      2;  // bit errors corrected (the library default; tag36h11 codes differ in 11+ bits)
  int threads = 1;
  // Points farther than this from the robust homography are outliers.
  double outlier_threshold_px = 1.5;
  // Fewer points than this (after outliers) is "too few points".
  int min_points = 8;
  // Intrinsics are estimated from this many photos with the board found, or more.
  int min_views_for_camera = 3;
  // Fix fx = fy when estimating intrinsics (square pixels).
  bool fix_aspect_ratio = false;

  bool IsValid(std::string* why) const;
  OrderedJson ToJson() const;
};

// The board's points found in one photo.
struct BoardDetection {
  bool found = false;
  std::string reason;  // why not found (when !found)
  cv::Size image_size;
  std::vector<cv::Point2d> image_px;  // detected points
  std::vector<cv::Point2d> board_mm;  // the same points on the board
  std::vector<int> tag_ids;           // AprilTag grid: id of each point's tag (4 per tag)
  int tags_seen = 0;                  // AprilTag: tags of the family seen (any id)
  // AprilTag: "standard" (one-cell black border, ids row-major from the
  // board's top-left) or "kalibr" (Kalibr's AprilGrid: tag36h11 with a two-cell
  // border and ids row-major from the bottom-left, tag 0 at the bottom-left as
  // Kalibr orders its points; tried when no standard tag of the board is found,
  // on the photo, on copies with white dilated so that the grid's corner
  // squares do not touch the tags, on small photos also enlarged and stretched
  // along one axis; tags still missing are then predicted from their found
  // neighbours and kept only when the expected id's pattern is read there).
  std::string tag_layout;
};

// What board a photo shows, with no declaration (lidcal init): a checkerboard
// (the whole inner-corner grid findChessboardCornersSB sees) or a tag36h11 /
// tagStandard41h12 grid (its columns and rows from the tags' places, ids from
// the smallest seen). The sizes in mm cannot be seen and stay 0;
// `gap_to_tag` is the grid's gap over the tag side as the photo shows it (0
// for a checkerboard). `found` false when neither is seen.
struct IdentifiedBoard {
  bool found = false;
  BoardSpec spec;
  double gap_to_tag = 0;
};
IdentifiedBoard IdentifyBoard(const cv::Mat& grey);

// `grey` is 8-bit single-channel. Never throws for "not found": see `reason`.
BoardDetection DetectBoard(const cv::Mat& grey, const BoardSpec& board,
                           const CalibOptions& options = {});

struct ViewResult {
  int points_found = 0;
  int inliers = 0;
  double reprojection_rms_px = 0;  // homography fit, inliers
};

struct CameraModel {
  cv::Size image_size;
  cv::Matx33d K;
  std::vector<double> dist;  // OpenCV order: k1, k2, p1, p2, k3
  double rms_px = 0;         // over all views
  std::vector<double> view_rms_px;
};

struct Calibration {
  bool ok = false;
  std::string reason;             // why not (when !ok)
  std::vector<ViewResult> views;  // one per detection given
  cv::Matx33d board_mm_from_px;   // first photo; undistorted pixels when `camera` is set
  double mm_per_px = 0;           // sqrt(|det J|) of board_mm_from_px at the board centre
  double mm_per_px_sigma = 0;     // 1σ, from the residual corner noise
  cv::Point2d board_center_px;
  std::optional<CameraModel> camera;
  std::vector<std::string> warnings;
};

// Fits the calibration. detections[0] is the first board photo and must be
// found; others that were not found are skipped with a warning.
Calibration Calibrate(const std::vector<BoardDetection>& detections, const BoardSpec& board,
                      const CalibOptions& options = {});

// Millimetres on the board plane in the frame every displacement uses
// (DESIGN.md): origin at the board centre, x toward the image right and y toward
// the image top, both taken at the board centre and made orthonormal, so
// lengths are the plane's true lengths whatever the board's in-plane rotation
// or mirroring. With a camera model, pixels are undistorted first.
class PlaneMm {
 public:
  PlaneMm(const cv::Matx33d& board_mm_from_px, const cv::Point2d& board_center_px,
          const std::optional<CameraModel>& camera = std::nullopt);
  cv::Point2d FromPx(const cv::Point2d& px) const;
  cv::Point2d ToPx(const cv::Point2d& mm) const;

 private:
  cv::Matx33d mm_from_px_, px_from_mm_;
  cv::Point2d origin_mm_, ex_, ey_;  // board mm of the origin and unit axes
  std::optional<CameraModel> camera_;
};

// Reads calibration.json (lidcal.calibration/1). Throws InputError.
struct CalibrationFile {
  cv::Matx33d board_mm_from_px;
  cv::Point2d board_center_px;
  double mm_per_px = 0;
  std::optional<CameraModel> camera;
};
CalibrationFile ParseCalibration(const JsonView& root);

// Centre of the board's pattern in board mm.
cv::Point2d PatternCenterMm(const BoardSpec& board);

// The overlay: detected points (checkerboard corners numbered, tag outlines with
// ids) drawn on a copy of `bgr`.
cv::Mat DrawDetection(const cv::Mat& bgr, const BoardDetection& detection, const BoardSpec& board);

}  // namespace lidcal::calib
