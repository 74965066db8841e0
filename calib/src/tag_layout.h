// Private to lidcal::calib: what a photo's decoded AprilTags (and corners)
// say about the board's grid, and whether they fit the one declared.
//
// A grid declared with the wrong number of columns, or with rows and columns
// swapped, still decodes every tag: only the tags' places betray it. Each tag
// id k (from first_id) sits at column k mod C and row k div C of a grid with C
// columns, so for the right C one homography maps those grid cells onto the
// tags' centres in the photo, and for a wrong C it cannot (ids that are
// neighbours on the board land rows apart). CheckTagLayout fits that homography
// (RANSAC, to 0.3 of the median tag size) for the declared column count and
// for every other one the ids allow, and says what the photo shows when another
// count explains the tags and the declared one does not, or when ids outside
// the declared grid are seen. A correct board partly hidden is fine: the tags
// seen still sit where their ids say.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "apriltag_adapter.h"
#include "lidcal/core/session.h"

namespace lidcal::calib::detail {

struct TagSeen {
  int id = 0;
  cv::Point2d center_px;
  double size_px = 0;  // mean side length
};

// Centre and mean side of each decoded tag.
std::vector<TagSeen> TagsSeen(const std::vector<apriltag::TagDetection>& tags);

// Empty when the tags fit `spec` (or are too few to tell); otherwise the
// one-line reason, e.g. "tags 0-23 seen in 6 columns and 4 rows; declared
// cols 7, rows 5 (board.cols, board.rows)".
std::string CheckTagLayout(const std::vector<TagSeen>& tags, const AprilTagGridSpec& spec);

// The grid the tags themselves show: the column count whose cells one
// homography maps onto the most tags (ids from the smallest seen), and that
// share. 0 columns when fewer than 4 tags or no count spans two rows.
struct GridSeen {
  int first_id = 0, cols = 0, rows = 0;
  double share = 0;
};
GridSeen InferTagGrid(const std::vector<TagSeen>& tags);

// The whole checkerboard inner-corner grid findChessboardCornersSB sees in
// `grey` (CALIB_CB_LARGER from a 3x3 start, fast then exhaustive), the longer
// side first; nullopt when none (identify.cc).
std::optional<cv::Size> VisibleCornerGrid(const cv::Mat& grey);

}  // namespace lidcal::calib::detail

namespace lidcal::calib::detail {

// A declared grid's whole rows or columns with no tag seen, lying inside the
// photo where the board found puts them, are either hidden or not on the board
// at all (the grid declared too large). They are not on the board when the
// board's paper visibly ends before them. Rays run out from the last line of
// tags seen (three per tag), each sampling the photo until where the missing
// line's tags would end; a ray ends where the grey drops clearly (8 % of the
// tags' contrast) from the paper's level (the gaps between tags), unless a
// tag shows there: black and then a white cell, or black from where the line's
// tags would begin. The line is off the board when two thirds of the rays end,
// all at one distance (within 0.04 of the grid's pitch, at least 1 px: one
// straight edge parallel to the grid), before the middle of where its tags
// would be, and no other ray shows paper going on past that edge. Something
// hiding a line (a lid, a finger, a shadow) does not end in such an edge.
// Empty when no declared line is missing, when the photo cannot tell, or when
// a missing line may be hidden; otherwise the one-line reason, naming the field
// (board.rows or board.cols), e.g. "board.rows: the board's paper ends 2.1 mm
// below row 4 (ids 18-23), where the declared row 5 (ids 24-29) would be: tags
// 0-23 seen in 6 columns and 4 rows; declared cols 6, rows 5".
// `image_px` / `board_mm` / `tag_ids` are the detection's points (4 per tag);
// `rows_from_bottom`: Kalibr's id order.
std::string DeclaredLinesOffTheBoard(const cv::Mat& grey, const AprilTagGridSpec& spec,
                                     bool rows_from_bottom,
                                     const std::vector<cv::Point2d>& image_px,
                                     const std::vector<cv::Point2d>& board_mm,
                                     const std::vector<int>& tag_ids);

}  // namespace lidcal::calib::detail
