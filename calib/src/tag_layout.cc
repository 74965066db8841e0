#include "tag_layout.h"

#include <algorithm>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include <opencv2/calib3d.hpp>

namespace lidcal::calib::detail {
namespace {

constexpr double kFits = 0.9;  // share of tags in place for a layout to explain them

// Share of `tags` (ids from first_id, all ≥ 0) that one homography puts at
// their cells of a grid with `cols` columns; nullopt when the cells seen do not
// span two rows and two columns (no homography to tell the layouts apart).
std::optional<double> LayoutShare(const std::vector<TagSeen>& tags, int first_id, int cols,
                                  double tolerance_px) {
  std::vector<cv::Point2f> cell, px;
  std::set<int> row_set, col_set;
  for (const TagSeen& t : tags) {
    const int k = t.id - first_id;
    cell.emplace_back(static_cast<float>(k % cols), static_cast<float>(k / cols));
    px.emplace_back(static_cast<float>(t.center_px.x), static_cast<float>(t.center_px.y));
    row_set.insert(k / cols);
    col_set.insert(k % cols);
  }
  if (row_set.size() < 2 || col_set.size() < 2 || cell.size() < 4) return std::nullopt;
  std::vector<unsigned char> mask;
  const cv::Mat h = cv::findHomography(cell, px, cv::RANSAC, tolerance_px, mask, 2000, 0.999);
  if (h.empty()) return 0.0;
  const auto in = std::count(mask.begin(), mask.end(), static_cast<unsigned char>(1));
  return static_cast<double>(in) / static_cast<double>(cell.size());
}

std::string Range(int lo, int hi) {
  return lo == hi ? std::to_string(lo) : std::to_string(lo) + "-" + std::to_string(hi);
}

// The tags whose id appears once (a repeated id is ambiguous and not used
// anyway), from `min_id` on.
std::vector<TagSeen> UniqueFrom(const std::vector<TagSeen>& all, int min_id) {
  std::map<int, int> count;
  for (const TagSeen& t : all) ++count[t.id];
  std::vector<TagSeen> tags;
  for (const TagSeen& t : all)
    if (count[t.id] == 1 && t.id >= min_id) tags.push_back(t);
  return tags;
}

// RANSAC tolerance: 0.3 of the median tag side, at least 1 px.
double Tolerance(const std::vector<TagSeen>& tags) {
  std::vector<double> sizes;
  for (const TagSeen& t : tags) sizes.push_back(t.size_px);
  std::nth_element(sizes.begin(), sizes.begin() + static_cast<long>(sizes.size() / 2), sizes.end());
  return std::max(1.0, 0.3 * sizes[sizes.size() / 2]);
}

// The column count in [2, max_cols] (at most 400) whose layout puts the most
// tags in place (ties: the smaller count); 0 columns and share -1 when none
// spans two rows and two columns.
std::pair<int, double> BestColumns(const std::vector<TagSeen>& tags, int first_id, int max_cols,
                                   double tolerance) {
  int best_cols = 0;
  double best = -1;
  for (int c = 2; c <= std::min(max_cols, 400); ++c) {
    const std::optional<double> s = LayoutShare(tags, first_id, c, tolerance);
    if (s && *s > best + 1e-9) {
      best = *s;
      best_cols = c;
    }
  }
  return {best_cols, best};
}

}  // namespace

std::vector<TagSeen> TagsSeen(const std::vector<apriltag::TagDetection>& tags) {
  std::vector<TagSeen> seen;
  for (const apriltag::TagDetection& t : tags) {
    double side = 0;
    for (size_t c = 0; c < 4; ++c) side += cv::norm(t.corners_px[c] - t.corners_px[(c + 1) % 4]);
    seen.push_back({t.id,
                    0.25 * (t.corners_px[0] + t.corners_px[1] + t.corners_px[2] + t.corners_px[3]),
                    side / 4});
  }
  return seen;
}

std::string CheckTagLayout(const std::vector<TagSeen>& all, const AprilTagGridSpec& spec) {
  const std::vector<TagSeen> tags = UniqueFrom(all, spec.first_id);
  const int last_id = spec.first_id + spec.cols * spec.rows - 1;
  std::vector<int> outside;
  for (const TagSeen& t : tags)
    if (t.id > last_id) outside.push_back(t.id);
  std::sort(outside.begin(), outside.end());
  if (tags.size() < 4) return "";
  const double tolerance = Tolerance(tags);
  int max_k = 0, min_id = tags[0].id, max_id = tags[0].id;
  for (const TagSeen& t : tags) {
    max_k = std::max(max_k, t.id - spec.first_id);
    min_id = std::min(min_id, t.id);
    max_id = std::max(max_id, t.id);
  }
  const std::optional<double> declared = LayoutShare(tags, spec.first_id, spec.cols, tolerance);
  if (declared && *declared >= kFits && outside.empty()) return "";  // the usual case, quickly
  const auto [best_cols, best] = BestColumns(tags, spec.first_id, max_k + 1, tolerance);
  const std::string declared_text = "declared cols " + std::to_string(spec.cols) + ", rows " +
                                    std::to_string(spec.rows) + " (board.cols, board.rows)";
  // (When the tags seen fill one row or column of the declared grid, their
  // places cannot tell the layouts apart: a partly hidden board is not judged.)
  const bool other_fits = declared && *declared < kFits && best_cols != spec.cols && best >= kFits;
  if (!other_fits && outside.empty()) return "";
  std::string seen = "tags " + Range(min_id, max_id) + " seen";
  if (best >= kFits) {
    const int rows = max_k / best_cols + 1;
    seen += " in " + std::to_string(best_cols) + " columns and " + std::to_string(rows) + " rows";
  }
  if (!outside.empty()) {
    seen += " (" + std::to_string(outside.size()) + " of them outside the declared grid's ids " +
            Range(spec.first_id, last_id) + ")";
  }
  return seen + "; " + declared_text;
}

GridSeen InferTagGrid(const std::vector<TagSeen>& all) {
  GridSeen g;
  const std::vector<TagSeen> tags = UniqueFrom(all, std::numeric_limits<int>::min());
  if (tags.size() < 4) return g;
  int lo = tags[0].id, hi = tags[0].id;
  for (const TagSeen& t : tags) {
    lo = std::min(lo, t.id);
    hi = std::max(hi, t.id);
  }
  g.first_id = lo;
  const auto [cols, share] = BestColumns(tags, lo, hi - lo + 1, Tolerance(tags));
  if (share <= 0) return g;  // no layout puts a tag in place
  g.cols = cols;
  g.share = share;
  g.rows = (hi - lo) / g.cols + 1;
  return g;
}

}  // namespace lidcal::calib::detail
