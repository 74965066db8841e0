// The calibration board on the eyelid plane, in front of the face.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "face.h"
#include "lidcal/core/session.h"
#include "raster.h"

namespace lidcal::render {

enum BoardRegion : int { kBoardWhite = 8, kBoardBlack = 9 };

// Board mm ↔ plane mm: plane = R(rotation) · (board − pattern_centre) + offset.
struct BoardPlacement {
  double rotation_rad = 0;
  cv::Vec2d offset_plane_mm{0, 0};
};

class BoardScene : public PlaneScene {
 public:
  BoardScene(const BoardSpec& spec, const BoardPlacement& placement, const FaceScene& background);

  int Classify(const cv::Vec2d& plane_mm) const override;
  cv::Vec3f Color(int region, const cv::Vec2d& plane_mm) const override;

  // Homography plane mm from board mm.
  cv::Matx33d PlaneFromBoard() const;
  // Centre of the pattern (board mm): the corner grid's or the tag grid's centre.
  cv::Vec2d PatternCenterMm() const { return pattern_center_; }
  // Checkerboard inner corners (board mm), row-major; or each tag's black-border
  // corners (top-left, top-right, bottom-right, bottom-left in the board frame).
  std::vector<cv::Vec2d> CheckerCornersMm() const;
  std::vector<std::pair<int, std::array<cv::Vec2d, 4>>> TagCornersMm() const;

 private:
  cv::Vec2d BoardFromPlane(const cv::Vec2d& p) const;
  BoardSpec spec_;
  BoardPlacement placement_;
  const FaceScene& background_;
  cv::Vec2d pattern_center_;
  cv::Vec2d paper_lo_, paper_hi_;  // board mm
  // Tag patterns as the AprilTag library draws them (0 black, 255 white).
  int tag_total_width_ = 0, tag_width_at_border_ = 0;
  std::vector<std::vector<std::uint8_t>> tag_cells_;
  double cell_mm_ = 0, spacing_mm_ = 0, tag_offset_mm_ = 0;
};

}  // namespace lidcal::render
