// DeclaredLinesOffTheBoard (tag_layout.h): whether a declared tag grid's
// missing rows or columns lie off the board's paper.

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <utility>

#include <opencv2/calib3d.hpp>

#include "tag_layout.h"

namespace lidcal::calib::detail {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Bilinear sample of an 8-bit image; NAN outside it.
double SampleAt(const cv::Mat& grey, const cv::Point2d& p) {
  if (!(p.x >= 0 && p.y >= 0 && p.x <= grey.cols - 1.001 && p.y <= grey.rows - 1.001)) return NAN;
  const int x0 = static_cast<int>(p.x), y0 = static_cast<int>(p.y);
  const double fx = p.x - x0, fy = p.y - y0;
  const unsigned char* r0 = grey.ptr<unsigned char>(y0);
  const unsigned char* r1 = grey.ptr<unsigned char>(y0 + 1);
  return (r0[x0] * (1 - fx) + r0[x0 + 1] * fx) * (1 - fy) +
         (r1[x0] * (1 - fx) + r1[x0 + 1] * fx) * fy;
}

cv::Point2d Apply(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1);
  return {q[0] / q[2], q[1] / q[2]};
}

std::string Range(int lo, int hi) {
  return lo == hi ? std::to_string(lo) : std::to_string(lo) + "-" + std::to_string(hi);
}

// One side of the block of tags seen, beyond which a declared line is missing.
struct Side {
  bool rows;          // a missing row (the side is horizontal on the board)
  int last, missing;  // board-frame line indices (mm rows top to bottom, columns left to right)
  int dir;            // +1: towards larger mm x or y
};

// Where, along a ray from a tag's outer edge, the paper ends: the distance in
// mm, or nullopt when the ray shows no paper edge there: no drop of min_drop from the
// paper's level, the photo's border, or a tag (black, then a white cell; or
// black from tag_start_mm on, where the next line's tags would begin, the rest
// of the tag hidden).
std::optional<double> PaperEnd(const cv::Mat& grey, const cv::Matx33d& px_from_mm,
                               const cv::Point2d& start_mm, const cv::Point2d& dir_mm,
                               double reach_mm, double step_mm, double window_mm, double paper,
                               double black, double min_drop, double tag_start_mm,
                               double tag_start_tolerance_mm) {
  const double contrast = paper - black;
  std::vector<double> v;
  for (double t = 0; t <= reach_mm; t += step_mm) {
    const double g = SampleAt(grey, Apply(px_from_mm, start_mm + t * dir_mm));
    if (std::isnan(g)) return std::nullopt;
    v.push_back(g);
  }
  const int n = static_cast<int>(v.size());
  const int half = std::max(1, static_cast<int>(std::lround(0.5 * window_mm / step_mm)));
  if (n < 4 * half + 2) return std::nullopt;
  int best = -1;
  double drop = 0;
  for (int i = half; i + half < n; ++i) {
    const double d = v[static_cast<size_t>(i - half)] - v[static_cast<size_t>(i + half)];
    if (d > drop) {
      drop = d;
      best = i;
    }
  }
  if (best < 0 || drop < min_drop) return std::nullopt;
  // Beyond the edge no tag (its black border, then a white cell in it: a tag
  // there that was not decoded); before it, paper.
  double darkest = 255, whitest_after_dark = 0, before = 0;
  int before_n = 0;
  for (int i = best + half; i < n; ++i) {
    const double g = v[static_cast<size_t>(i)];
    if (g < darkest) {
      darkest = g;
      whitest_after_dark = 0;
    }
    whitest_after_dark = std::max(whitest_after_dark, g);
  }
  for (int i = half; i + half < best; ++i, ++before_n) before += v[static_cast<size_t>(i)];
  const bool tag_black = darkest <= black + 0.25 * contrast;
  if (tag_black && whitest_after_dark >= paper - 0.25 * contrast) return std::nullopt;
  // Black from where the next line's tags would begin: the top of such a tag,
  // the rest of it hidden.
  if (tag_black && std::abs(best * step_mm - tag_start_mm) <= tag_start_tolerance_mm)
    return std::nullopt;
  if (before_n > 0 && before / before_n < paper - 0.3 * contrast) return std::nullopt;
  return best * step_mm;
}

}  // namespace

std::string DeclaredLinesOffTheBoard(const cv::Mat& grey, const AprilTagGridSpec& spec,
                                     bool rows_from_bottom,
                                     const std::vector<cv::Point2d>& image_px,
                                     const std::vector<cv::Point2d>& board_mm,
                                     const std::vector<int>& tag_ids) {
  if (image_px.size() < 8 || image_px.size() != board_mm.size() ||
      tag_ids.size() != image_px.size())
    return "";
  const double s = spec.tag_mm, gap = spec.gap_mm, pitch = s + gap;
  if (!(s > 0) || !(gap > 0)) return "";
  // Tags seen, by their board-frame cell (mm row i, column j).
  std::map<std::pair<int, int>, int> cell_id;
  for (size_t k = 0; k < board_mm.size(); k += 4) {
    const cv::Point2d& c = board_mm[k];  // the tag's top-left corner on the board
    cell_id[{static_cast<int>(std::lround(c.y / pitch)),
             static_cast<int>(std::lround(c.x / pitch))}] = tag_ids[k];
  }
  std::vector<unsigned char> mask;
  const cv::Mat h = cv::findHomography(board_mm, image_px, cv::RANSAC, 3.0, mask);
  if (h.empty()) return "";
  const cv::Matx33d px_from_mm(h);
  int i0 = spec.rows, i1 = -1, j0 = spec.cols, j1 = -1;
  for (const auto& [cell, id] : cell_id) {
    i0 = std::min(i0, cell.first);
    i1 = std::max(i1, cell.first);
    j0 = std::min(j0, cell.second);
    j1 = std::max(j1, cell.second);
  }
  if (i1 - i0 < 1 || j1 - j0 < 1) return "";
  const auto seen = [&](int i, int j) { return cell_id.count({i, j}) > 0; };
  const auto corner = [&](int i, int j) { return cv::Point2d(j * pitch, i * pitch); };
  // Paper: the gaps between neighbouring tags seen; black: their borders.
  std::vector<double> paper_v, black_v;
  for (const auto& [cell, id] : cell_id) {
    const auto [i, j] = cell;
    const cv::Point2d o = corner(i, j);
    if (seen(i, j + 1))
      paper_v.push_back(SampleAt(grey, Apply(px_from_mm, o + cv::Point2d(s + 0.5 * gap, 0.5 * s))));
    if (seen(i + 1, j))
      paper_v.push_back(SampleAt(grey, Apply(px_from_mm, o + cv::Point2d(0.5 * s, s + 0.5 * gap))));
    for (const cv::Point2d& m : {cv::Point2d(0.5 * s, 0.06 * s), cv::Point2d(0.5 * s, 0.94 * s),
                                 cv::Point2d(0.06 * s, 0.5 * s), cv::Point2d(0.94 * s, 0.5 * s)})
      black_v.push_back(SampleAt(grey, Apply(px_from_mm, o + m)));
  }
  paper_v.erase(
      std::remove_if(paper_v.begin(), paper_v.end(), [](double g) { return std::isnan(g); }),
      paper_v.end());
  black_v.erase(
      std::remove_if(black_v.begin(), black_v.end(), [](double g) { return std::isnan(g); }),
      black_v.end());
  if (paper_v.size() < 2 || black_v.size() < 8) return "";
  const double paper = Median(paper_v), black = Median(black_v);
  // A paper edge is a clear drop, though light skin or a wall beyond the paper
  // may be nearly as bright as it: 8 % of the board's contrast.
  const double min_drop = 0.08 * (paper - black);
  if (paper - black < 30) return "";
  // The photo's scale at the block's centre, px per mm.
  const cv::Point2d mid_mm = 0.5 * (corner(i0, j0) + corner(i1, j1) + cv::Point2d(s, s));
  const double px_per_mm = cv::norm(Apply(px_from_mm, mid_mm + cv::Point2d(0.5, 0)) -
                                    Apply(px_from_mm, mid_mm - cv::Point2d(0.5, 0)));
  if (gap * px_per_mm < 3) return "";  // too small to see the paper between tags
  const double step = std::min(0.02 * pitch, 0.5 / px_per_mm);
  const double window = std::max(2.0 / px_per_mm, 0.05 * pitch);
  const double tolerance = std::max(0.04 * pitch, 1.0 / px_per_mm);

  std::vector<Side> sides;
  if (i1 < spec.rows - 1) sides.push_back({true, i1, i1 + 1, +1});
  if (i0 > 0) sides.push_back({true, i0, i0 - 1, -1});
  if (j1 < spec.cols - 1) sides.push_back({false, j1, j1 + 1, +1});
  if (j0 > 0) sides.push_back({false, j0, j0 - 1, -1});
  const cv::Rect2d inside(2, 2, grey.cols - 4, grey.rows - 4);
  for (const Side& side : sides) {
    const int lo = side.rows ? j0 : i0, hi = side.rows ? j1 : i1;
    // The missing line's tags must lie inside the photo (else it cannot tell).
    bool in_photo = true;
    for (int a = lo; a <= hi && in_photo; ++a) {
      const cv::Point2d o = side.rows ? corner(side.missing, a) : corner(a, side.missing);
      for (const cv::Point2d& c :
           {o, o + cv::Point2d(s, 0), o + cv::Point2d(s, s), o + cv::Point2d(0, s)})
        in_photo = in_photo && inside.contains(Apply(px_from_mm, c));
    }
    if (!in_photo) continue;
    // Rays outward from each tag of the last line seen, at a quarter, half and
    // three quarters of its side.
    const cv::Point2d dir = side.rows ? cv::Point2d(0, side.dir) : cv::Point2d(side.dir, 0);
    std::vector<double> ends;          // where the paper ends, mm from the tags
    std::vector<cv::Point2d> unended;  // the starts of the rays that show no end
    int rays = 0;
    for (int a = lo; a <= hi; ++a) {
      const int i = side.rows ? side.last : a, j = side.rows ? a : side.last;
      if (!seen(i, j)) continue;
      const cv::Point2d o = corner(i, j);
      for (const double f : {0.25, 0.5, 0.75}) {
        ++rays;
        const double edge = side.dir > 0 ? s : 0;
        const cv::Point2d start =
            side.rows ? cv::Point2d(o.x + f * s, o.y + edge) : cv::Point2d(o.x + edge, o.y + f * s);
        if (const auto t = PaperEnd(grey, px_from_mm, start, dir, gap + s, step, window, paper,
                                    black, min_drop, gap, 0.25 * gap + 2 / px_per_mm))
          ends.push_back(*t);
        else
          unended.push_back(start);
      }
    }
    // Most rays end (the others may cross something dark beyond the paper: a
    // brow, lashes, the pupil), all at one distance: one straight edge
    // parallel to the grid.
    if (rays < 3 || 3 * ends.size() < 2 * static_cast<size_t>(rays)) continue;
    const double at = Median(ends);
    std::vector<double> dev;
    for (const double x : ends) dev.push_back(std::abs(x - at));
    if (1.4826 * Median(dev) > tolerance) continue;
    // No ray shows paper going on past that edge.
    const double past = at + std::max(3 * tolerance, window);
    bool paper_goes_on = false;
    for (const cv::Point2d& start : unended) {
      const double g = SampleAt(grey, Apply(px_from_mm, start + past * dir));
      paper_goes_on = paper_goes_on || !(g < paper - 0.1 * (paper - black));
    }
    if (paper_goes_on) continue;
    if (at >= gap + 0.5 * s) continue;  // the line's tags would be mostly on the paper
    // Name the lines by the ids' rows (Kalibr counts them from the bottom).
    const auto id_row = [&](int i) { return rows_from_bottom ? spec.rows - 1 - i : i; };
    const auto line_ids = [&](int line) {
      const int first = side.rows ? spec.first_id + id_row(line) * spec.cols : -1;
      return side.rows ? " (ids " + Range(first, first + spec.cols - 1) + ")" : std::string();
    };
    const int last_no = side.rows ? id_row(side.last) + 1 : side.last + 1;
    const int missing_no = side.rows ? id_row(side.missing) + 1 : side.missing + 1;
    const char* where =
        side.rows ? (side.dir > 0 ? "below" : "above") : (side.dir > 0 ? "right of" : "left of");
    const char* line = side.rows ? "row" : "column";
    int min_id = cell_id.begin()->second, max_id = min_id;
    for (const auto& [cell, id] : cell_id) {
      min_id = std::min(min_id, id);
      max_id = std::max(max_id, id);
    }
    char mm[32];
    std::snprintf(mm, sizeof mm, "%.1f", at);
    return std::string(side.rows ? "board.rows" : "board.cols") + ": the board's paper ends " + mm +
           " mm " + where + " " + line + " " + std::to_string(last_no) + line_ids(side.last) +
           ", where the declared " + line + " " + std::to_string(missing_no) +
           line_ids(side.missing) + " would be: tags " + Range(min_id, max_id) + " seen in " +
           std::to_string(j1 - j0 + 1) + " columns and " + std::to_string(i1 - i0 + 1) +
           " rows; declared cols " + std::to_string(spec.cols) + ", rows " +
           std::to_string(spec.rows);
  }
  return "";
}

}  // namespace lidcal::calib::detail
