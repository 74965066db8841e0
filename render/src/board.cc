#include "board.h"

#include <cmath>

#include "apriltag_adapter.h"
#include "random.h"

namespace lidcal::render {

BoardScene::BoardScene(const BoardSpec& spec, const BoardPlacement& placement,
                       const FaceScene& background)
    : spec_(spec), placement_(placement), background_(background) {
  if (spec.type == BoardSpec::Type::kCheckerboard) {
    const CheckerboardSpec& c = spec.checkerboard;
    pattern_center_ = cv::Vec2d((c.cols - 1) * c.square_mm / 2, (c.rows - 1) * c.square_mm / 2);
    paper_lo_ = cv::Vec2d(-2 * c.square_mm, -2 * c.square_mm);
    paper_hi_ = cv::Vec2d((c.cols + 1) * c.square_mm, (c.rows + 1) * c.square_mm);
  } else {
    const AprilTagGridSpec& g = spec.apriltag_grid;
    const apriltag::Family family(g.family);
    tag_total_width_ = family.total_width();
    tag_width_at_border_ = family.width_at_border();
    for (int i = 0; i < g.cols * g.rows; ++i) tag_cells_.push_back(family.Bitmap(g.first_id + i));
    cell_mm_ = g.tag_mm / tag_width_at_border_;
    spacing_mm_ = g.tag_mm + g.gap_mm;
    tag_offset_mm_ = cell_mm_ * (tag_total_width_ - tag_width_at_border_) / 2.0;
    const double w = (g.cols - 1) * spacing_mm_ + g.tag_mm;
    const double h = (g.rows - 1) * spacing_mm_ + g.tag_mm;
    pattern_center_ = cv::Vec2d(w / 2, h / 2);
    const double margin = tag_offset_mm_ + std::max(g.gap_mm, 2 * cell_mm_);
    paper_lo_ = cv::Vec2d(-margin, -margin);
    paper_hi_ = cv::Vec2d(w + margin, h + margin);
  }
}

cv::Matx33d BoardScene::PlaneFromBoard() const {
  const double c = std::cos(placement_.rotation_rad), s = std::sin(placement_.rotation_rad);
  const cv::Vec2d& o = placement_.offset_plane_mm;
  const cv::Vec2d& m = pattern_center_;
  return cv::Matx33d(c, -s, o[0] - (c * m[0] - s * m[1]), s, c, o[1] - (s * m[0] + c * m[1]), 0, 0,
                     1);
}

cv::Vec2d BoardScene::BoardFromPlane(const cv::Vec2d& p) const {
  const double c = std::cos(placement_.rotation_rad), s = std::sin(placement_.rotation_rad);
  const cv::Vec2d d = p - placement_.offset_plane_mm;
  return cv::Vec2d(c * d[0] + s * d[1], -s * d[0] + c * d[1]) + pattern_center_;
}

int BoardScene::Classify(const cv::Vec2d& plane_mm) const {
  const cv::Vec2d b = BoardFromPlane(plane_mm);
  if (b[0] < paper_lo_[0] || b[1] < paper_lo_[1] || b[0] > paper_hi_[0] || b[1] > paper_hi_[1]) {
    return background_.Classify(plane_mm);
  }
  if (spec_.type == BoardSpec::Type::kCheckerboard) {
    const CheckerboardSpec& c = spec_.checkerboard;
    const double sx = b[0] / c.square_mm, sy = b[1] / c.square_mm;
    if (sx < -1 || sy < -1 || sx >= c.cols || sy >= c.rows) return kBoardWhite;
    const auto ix = static_cast<long>(std::floor(sx)), iy = static_cast<long>(std::floor(sy));
    return ((ix + iy) % 2 == 0) ? kBoardBlack : kBoardWhite;  // square (-1, -1) is black
  }
  const AprilTagGridSpec& g = spec_.apriltag_grid;
  const long col = std::lround((b[0] - g.tag_mm / 2) / spacing_mm_);
  const long row = std::lround((b[1] - g.tag_mm / 2) / spacing_mm_);
  if (col < 0 || row < 0 || col >= g.cols || row >= g.rows) return kBoardWhite;
  const double lx = b[0] - static_cast<double>(col) * spacing_mm_ + tag_offset_mm_;
  const double ly = b[1] - static_cast<double>(row) * spacing_mm_ + tag_offset_mm_;
  const auto cx = static_cast<long>(std::floor(lx / cell_mm_));
  const auto cy = static_cast<long>(std::floor(ly / cell_mm_));
  if (cx < 0 || cy < 0 || cx >= tag_total_width_ || cy >= tag_total_width_) return kBoardWhite;
  const std::vector<std::uint8_t>& tag = tag_cells_[static_cast<size_t>(row * g.cols + col)];
  return tag[static_cast<size_t>(cy * tag_total_width_ + cx)] < 128 ? kBoardBlack : kBoardWhite;
}

cv::Vec3f BoardScene::Color(int region, const cv::Vec2d& plane_mm) const {
  if (region != kBoardWhite && region != kBoardBlack) return background_.Color(region, plane_mm);
  const cv::Vec2d b = BoardFromPlane(plane_mm);
  // Printed paper under a soft light gradient.
  const double light =
      1.0 + 0.004 * (b[0] - pattern_center_[0]) - 0.003 * (b[1] - pattern_center_[1]);
  const double grain = 1.0 + 0.02 * (ValueNoise(b[0] / 0.4, b[1] / 0.4, 991) - 0.5);
  const float k = static_cast<float>(light * grain);
  return region == kBoardWhite ? cv::Vec3f(0.88f, 0.88f, 0.86f) * k
                               : cv::Vec3f(0.07f, 0.07f, 0.075f) * k;
}

std::vector<cv::Vec2d> BoardScene::CheckerCornersMm() const {
  std::vector<cv::Vec2d> out;
  if (spec_.type != BoardSpec::Type::kCheckerboard) return out;
  const CheckerboardSpec& c = spec_.checkerboard;
  for (int r = 0; r < c.rows; ++r) {
    for (int k = 0; k < c.cols; ++k) out.emplace_back(k * c.square_mm, r * c.square_mm);
  }
  return out;
}

std::vector<std::pair<int, std::array<cv::Vec2d, 4>>> BoardScene::TagCornersMm() const {
  std::vector<std::pair<int, std::array<cv::Vec2d, 4>>> out;
  if (spec_.type != BoardSpec::Type::kAprilTagGrid) return out;
  const AprilTagGridSpec& g = spec_.apriltag_grid;
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const double x = c * spacing_mm_, y = r * spacing_mm_, t = g.tag_mm;
      out.push_back(
          {g.first_id + r * g.cols + c,
           {cv::Vec2d(x, y), cv::Vec2d(x + t, y), cv::Vec2d(x + t, y + t), cv::Vec2d(x, y + t)}});
    }
  }
  return out;
}

}  // namespace lidcal::render
