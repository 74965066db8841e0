// lidcal::calib against rendered boards with exact truth, and (when present)
// the real photos in ../shared/data.
#include "lidcal/calib/calib.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lidcal/core/image_io.h"
#include "lidcal/render/render.h"
#include "lidcal/render/truth.h"
#include "test_util.h"

namespace lidcal::calib {
namespace {

using render::RenderedBoard;

RenderedBoard Render(const render::SessionSpec& spec) { return render::RenderBoardPhoto(spec); }

render::SessionSpec AprilSpec() {
  render::SessionSpec spec;
  spec.board.type = BoardSpec::Type::kAprilTagGrid;
  spec.board.apriltag_grid = {"tag36h11", 6, 4, 5.0, 1.5, 0};
  return spec;
}

double CornerRms(const BoardDetection& d, const OrderedJson& truth) {
  return render::CornerRmsPx(d.image_px, truth);
}

TEST(Calib, CheckerboardScaleWithinATenthOfAPercent) {
  render::SessionSpec spec;
  spec.seed = 21;
  const RenderedBoard b = Render(spec);
  const BoardDetection d = DetectBoard(b.grey, spec.board);
  ASSERT_TRUE(d.found) << d.reason;
  EXPECT_EQ(d.image_px.size(), 54u);
  const double rms = CornerRms(d, b.truth);
  const Calibration c = Calibrate({d}, spec.board);
  ASSERT_TRUE(c.ok) << c.reason;
  const double truth = b.truth["mm_per_px"].get<double>();
  const double rel = c.mm_per_px / truth - 1;
  std::printf("checkerboard: corner RMS %.4f px, mm_per_px %.7f vs %.7f (%+.4f %%), sigma %.2g\n",
              rms, c.mm_per_px, truth, 100 * rel, c.mm_per_px_sigma);
  EXPECT_LT(rms, 0.05);
  EXPECT_LT(std::abs(rel), 1e-3);
  EXPECT_GT(c.mm_per_px_sigma, 0);
  EXPECT_LT(c.mm_per_px_sigma, 1e-3 * truth);
}

TEST(Calib, LargePhotoIsDetectedReducedAndRefinedAtFullResolution) {
  render::SessionSpec spec;
  spec.seed = 22;
  spec.camera.px_per_mm = 36;  // 4032 x 1944
  const RenderedBoard b = Render(spec);
  CalibOptions o;
  ASSERT_GT(b.grey.cols, o.detect_max_side_px);
  const BoardDetection d = DetectBoard(b.grey, spec.board, o);
  ASSERT_TRUE(d.found) << d.reason;
  const double rms = CornerRms(d, b.truth);
  const Calibration c = Calibrate({d}, spec.board);
  const double rel = c.mm_per_px / b.truth["mm_per_px"].get<double>() - 1;
  std::printf("checkerboard 36 px/mm: corner RMS %.4f px, mm_per_px error %+.4f %%\n", rms,
              100 * rel);
  EXPECT_LT(rms, 0.05);
  EXPECT_LT(std::abs(rel), 1e-3);
}

TEST(Calib, AprilTagGridScaleAndHalfHiddenBoard) {
  render::SessionSpec spec = AprilSpec();
  spec.seed = 23;
  RenderedBoard b = Render(spec);
  BoardDetection d = DetectBoard(b.grey, spec.board);
  ASSERT_TRUE(d.found) << d.reason;
  EXPECT_EQ(d.image_px.size(), 96u);
  EXPECT_EQ(d.tags_seen, 24);
  const double rms = CornerRms(d, b.truth);
  Calibration c = Calibrate({d}, spec.board);
  ASSERT_TRUE(c.ok) << c.reason;
  const double truth = b.truth["mm_per_px"].get<double>();
  std::printf("apriltag: corner RMS %.4f px, mm_per_px error %+.4f %%\n", rms,
              100 * (c.mm_per_px / truth - 1));
  EXPECT_LT(rms, 0.1);
  EXPECT_LT(std::abs(c.mm_per_px / truth - 1), 1e-3);
  // Hide the right half of the board: the rest still calibrates.
  const double cx = b.truth["pattern_center_px"][0].get<double>();
  cv::rectangle(b.grey, cv::Point(static_cast<int>(cx), 0), cv::Point(b.grey.cols, b.grey.rows),
                cv::Scalar(128), cv::FILLED);
  d = DetectBoard(b.grey, spec.board);
  ASSERT_TRUE(d.found);
  EXPECT_GE(d.image_px.size(), 40u);
  EXPECT_LE(d.image_px.size(), 56u);
  c = Calibrate({d}, spec.board);
  ASSERT_TRUE(c.ok) << c.reason;
  EXPECT_LT(std::abs(c.mm_per_px / truth - 1), 2e-3);
}

TEST(Calib, OneBadCornerIsRejected) {
  render::SessionSpec spec;
  spec.seed = 24;
  const RenderedBoard b = Render(spec);
  BoardDetection d = DetectBoard(b.grey, spec.board);
  ASSERT_TRUE(d.found);
  d.image_px[20] += cv::Point2d(6, -4);
  const Calibration c = Calibrate({d}, spec.board);
  ASSERT_TRUE(c.ok);
  EXPECT_EQ(c.views[0].inliers, 53);
  EXPECT_LT(c.views[0].reprojection_rms_px, 0.1);
  EXPECT_LT(std::abs(c.mm_per_px / b.truth["mm_per_px"].get<double>() - 1), 1e-3);
}

TEST(Calib, Outcomes) {
  const cv::Mat blank(600, 800, CV_8UC1, cv::Scalar(200));
  render::SessionSpec spec;
  BoardDetection d = DetectBoard(blank, spec.board);
  EXPECT_FALSE(d.found);
  EXPECT_NE(d.reason.find("no 9x6 checkerboard"), std::string::npos) << d.reason;
  Calibration c = Calibrate({d}, spec.board);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.reason, d.reason);

  const render::SessionSpec april = AprilSpec();
  d = DetectBoard(blank, april.board);
  EXPECT_FALSE(d.found);
  EXPECT_NE(d.reason.find("saw 0 tag36h11 tag(s)"), std::string::npos) << d.reason;

  // One tag: four points are too few.
  BoardDetection one;
  one.found = true;
  one.image_size = cv::Size(800, 600);
  one.board_mm = {{0, 0}, {5, 0}, {5, 5}, {0, 5}};
  one.image_px = {{100, 100}, {170, 100}, {170, 170}, {100, 170}};
  c = Calibrate({one}, april.board);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.reason.find("too few points: 4"), std::string::npos) << c.reason;

  // Points along one line.
  BoardDetection line = one;
  line.board_mm.clear();
  line.image_px.clear();
  for (int i = 0; i < 10; ++i) {
    line.board_mm.emplace_back(4.0 * i, 0.001 * (i % 2));
    line.image_px.emplace_back(100 + 56.0 * i, 200 + 0.01 * (i % 2));
  }
  c = Calibrate({line}, spec.board);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.reason.find("degenerate"), std::string::npos) << c.reason;

  CalibOptions bad;
  bad.min_points = 2;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("min_points"), std::string::npos);
}

TEST(Calib, IntrinsicsFromTiltedViews) {
  std::vector<BoardDetection> views;
  double f_true = 0;
  const double tilts[][2] = {{0, 0}, {18, 0}, {-18, 6}, {6, 18}, {-8, -18}};
  for (int i = 0; i < 5; ++i) {
    render::SessionSpec spec;
    spec.seed = 30 + static_cast<std::uint64_t>(i);
    spec.camera.px_per_mm = 10;
    spec.camera.tilt_x_deg = tilts[i][0];
    spec.camera.tilt_y_deg = tilts[i][1];
    f_true = spec.camera.px_per_mm * spec.camera.distance_mm;
    const RenderedBoard b = Render(spec);
    views.push_back(DetectBoard(b.grey, spec.board));
    ASSERT_TRUE(views.back().found) << i << ": " << views.back().reason;
  }
  const Calibration c = Calibrate(views, render::SessionSpec().board);
  ASSERT_TRUE(c.ok);
  ASSERT_TRUE(c.camera.has_value()) << (c.warnings.empty() ? "" : c.warnings[0]);
  std::printf("intrinsics: fx %.2f fy %.2f (true %.2f), RMS %.3f px\n", c.camera->K(0, 0),
              c.camera->K(1, 1), f_true, c.camera->rms_px);
  EXPECT_LT(std::abs(c.camera->K(0, 0) / f_true - 1), 0.02);
  EXPECT_LT(c.camera->rms_px, 0.1);
}

TEST(CalibRealPhotos, OpenCvChessboardSetGivesTheReferenceIntrinsics) {
  const std::filesystem::path dir =
      std::filesystem::path(testing::Env("LIDCAL_SHARED_DATA")) / "board_opencv_chessboard";
  if (!std::filesystem::exists(dir / "left01.jpg")) {
    GTEST_SKIP() << "real photos not present (" << dir.string()
                 << "); see ../shared/data/SOURCES.md";
  }
  BoardSpec board;
  board.checkerboard = {9, 6, 25.0};
  std::vector<BoardDetection> views;
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    char name[32];
    std::snprintf(name, sizeof(name), "left%02d.jpg", i);
    views.push_back(DetectBoard(ToGrey(LoadImage(dir / name)), board));
    EXPECT_TRUE(views.back().found) << name << ": " << views.back().reason;
  }
  const Calibration c = Calibrate(views, board);
  ASSERT_TRUE(c.ok && c.camera.has_value());
  std::printf("OpenCV left*.jpg: fx %.2f fy %.2f (reference 535.92), RMS %.3f px\n",
              c.camera->K(0, 0), c.camera->K(1, 1), c.camera->rms_px);
  EXPECT_LT(std::abs(c.camera->K(0, 0) / 535.92 - 1), 0.01);
  EXPECT_LE(c.camera->rms_px, 0.45);
}

}  // namespace
}  // namespace lidcal::calib

namespace lidcal::calib {
namespace {

// The real AprilGrid photos (../shared/data, read in place).
std::filesystem::path AprilGridDir() {
  return std::filesystem::path(testing::Env("LIDCAL_SHARED_DATA")) / "board_aprilgrid";
}

// The 36-tag AprilGrid photos' board: 6 x 6 Kalibr tags (ids 0-35), 88 mm
// tags with 26.4 mm gaps (Kalibr's tagSpacing 0.3).
BoardSpec KalibrGrid6x6() {
  BoardSpec grid;
  grid.type = BoardSpec::Type::kAprilTagGrid;
  grid.apriltag_grid = {"tag36h11", 6, 6, 88, 26.4, 0};
  return grid;
}

TEST(CalibRealPhotos, KalibrAprilGridsAreFound) {
  const std::filesystem::path dir = AprilGridDir();
  if (!std::filesystem::exists(dir / "EuRoC.png")) {
    GTEST_SKIP() << "real photos not present (" << dir.string()
                 << "); see ../shared/data/SOURCES.md";
  }
  BoardSpec grid;
  grid.type = BoardSpec::Type::kAprilTagGrid;
  grid.apriltag_grid = {"tag36h11", 12, 12, 8.8, 2.64, 0};
  // Expected counts from the upstream tests. Their layouts are not documented:
  // a 12 x 12 spec accepts every id up to 143. The 36-tag photos are checked
  // with their 6 x 6 spec below.
  for (const auto& [name, count] : {std::pair{"iphone", 66}, {"two_boards", 72}}) {
    const BoardDetection d =
        DetectBoard(ToGrey(LoadImage(dir / (std::string(name) + ".png"))), grid);
    EXPECT_EQ(d.tags_seen, count) << name;
    EXPECT_EQ(d.tag_layout, "kalibr") << name;
  }
}

// For every tag whose eight grid neighbours were all found: how far its
// corners lie from where a homography of the neighbours' corners puts them
// (px). Lens distortion barely bends a 3 x 3 patch of tags, so this stays
// small when ids are mapped to the right board positions and corners are
// accurate, and grows to tens of pixels when the id layout is wrong.
std::vector<double> LocalGridResidualsPx(const BoardDetection& d, const AprilTagGridSpec& spec) {
  std::map<int, std::vector<size_t>> points_of;
  for (size_t i = 0; i < d.tag_ids.size(); ++i)
    points_of[d.tag_ids[i] - spec.first_id].push_back(i);
  std::vector<double> residuals;
  for (const auto& [k, own] : points_of) {
    std::vector<cv::Point2d> mm, px;
    int neighbours = 0;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int r = k / spec.cols + dr, c = k % spec.cols + dc;
        if ((dr == 0 && dc == 0) || r < 0 || c < 0 || r >= spec.rows || c >= spec.cols) continue;
        const auto it = points_of.find(r * spec.cols + c);
        if (it == points_of.end()) continue;
        ++neighbours;
        for (size_t i : it->second) {
          mm.push_back(d.board_mm[i]);
          px.push_back(d.image_px[i]);
        }
      }
    }
    if (neighbours < 8) continue;
    const cv::Mat H = cv::findHomography(mm, px, 0);
    for (size_t i : own) {
      std::vector<cv::Point2d> p = {d.board_mm[i]};
      cv::perspectiveTransform(p, p, H);
      residuals.push_back(cv::norm(p[0] - d.image_px[i]));
    }
  }
  return residuals;
}

TEST(CalibRealPhotos, KalibrGridIdsMapToTheirBoardPositions) {
  const std::filesystem::path dir = AprilGridDir();
  if (!std::filesystem::exists(dir / "EuRoC.png")) {
    GTEST_SKIP() << "real photos not present (" << dir.string()
                 << "); see ../shared/data/SOURCES.md";
  }
  const BoardSpec grid = KalibrGrid6x6();
  // Tags expected: the upstream tests' counts (top_right has none; all 36).
  for (const auto& [name, count] : {std::pair{"EuRoC", 36},
                                    {"TUM_VI", 36},
                                    {"right", 36},
                                    {"r45", 36},
                                    {"top", 33},
                                    {"top_right", 36}}) {
    const BoardDetection d =
        DetectBoard(ToGrey(LoadImage(dir / (std::string(name) + ".png"))), grid);
    ASSERT_TRUE(d.found) << name;
    EXPECT_EQ(d.tag_layout, "kalibr") << name;
    EXPECT_GE(d.tag_ids.size() / 4, static_cast<size_t>(count)) << name;
    EXPECT_LE(d.tags_seen, 36) << name;
    std::vector<double> r = LocalGridResidualsPx(d, grid.apriltag_grid);
    ASSERT_GE(r.size(), 16u) << name;
    std::sort(r.begin(), r.end());
    std::printf("%s: %zu tags, local grid residual median %.3f px, max %.3f px (%zu corners)\n",
                name, d.tag_ids.size() / 4, r[r.size() / 2], r.back(), r.size());
    // Tag side over tag pitch along the rows (top and bottom edges): 88 / 114.4
    // by the board; corners biased toward the tag's centre make it smaller.
    std::map<int, std::array<cv::Point2d, 4>> corners;
    for (size_t i = 0; i < d.tag_ids.size(); ++i) corners[d.tag_ids[i]][i % 4] = d.image_px[i];
    std::vector<double> ratio;
    for (const auto& [id, c] : corners) {
      const auto right = corners.find(id + 1);
      if (id % 6 == 5 || right == corners.end()) continue;
      ratio.push_back(cv::norm(c[1] - c[0]) / cv::norm(right->second[0] - c[0]));
      ratio.push_back(cv::norm(c[2] - c[3]) / cv::norm(right->second[3] - c[3]));
    }
    std::sort(ratio.begin(), ratio.end());
    const double ratio_error = ratio[ratio.size() / 2] / (88 / 114.4) - 1;
    std::printf("%s: tag side / pitch median %+.2f %% from the board's\n", name, 100 * ratio_error);
    // EuRoC's lens is nearly pinhole; the 1024 x 1024 fisheye views bend even
    // a 3 x 3 patch by a few pixels. A wrong id layout gives 32-50 px.
    const bool fisheye = std::string(name) != "EuRoC";
    EXPECT_LT(r[r.size() / 2], fisheye ? 6.0 : 0.5) << name;
    EXPECT_LT(r.back(), fisheye ? 8.0 : 1.5) << name;
    EXPECT_LT(std::abs(ratio_error), fisheye ? 0.02 : 0.005) << name;
  }
}

TEST(CalibRealPhotos, HiddenAprilGridTagsAreNotMadeUp) {
  // EuRoC with tag 14 painted over (the paper's grey) and tag 21's inside
  // replaced by a mirror image of tag 20's: the grid-guided recovery predicts
  // both positions and must keep neither (one shows no pattern, the other not
  // id 21's).
  const std::filesystem::path dir = AprilGridDir();
  if (!std::filesystem::exists(dir / "EuRoC.png")) {
    GTEST_SKIP() << "real photos not present (" << dir.string()
                 << "); see ../shared/data/SOURCES.md";
  }
  const BoardSpec grid = KalibrGrid6x6();
  cv::Mat grey = ToGrey(LoadImage(dir / "EuRoC.png"));
  const BoardDetection all = DetectBoard(grey, grid);
  ASSERT_EQ(all.tag_ids.size(), 36u * 4);
  std::map<int, std::vector<cv::Point>> quad;
  for (size_t i = 0; i < all.tag_ids.size(); ++i)
    quad[all.tag_ids[i]].push_back(cv::Point(all.image_px[i]));
  // Paper grey from the white gap next to tag 14.
  const cv::Point gap = (quad[14][1] + quad[15][0]) / 2;
  cv::fillConvexPoly(grey, quad[14], cv::Scalar(grey.at<uchar>(gap)));
  // Tag 20's inside (all but a one-cell rim), mirrored, pasted over tag 21's.
  std::vector<cv::Point2f> from, to;
  for (size_t c = 0; c < 4; ++c) {
    from.emplace_back(quad[20][c ^ 1]);  // corners 1, 0, 3, 2: left and right swapped
    to.emplace_back(quad[21][c]);
  }
  cv::Mat warped;
  cv::warpPerspective(grey, warped, cv::getPerspectiveTransform(from, to), grey.size());
  std::vector<cv::Point> inner;
  const cv::Point2f centre = 0.25f * (to[0] + to[1] + to[2] + to[3]);
  for (const cv::Point2f& p : to) inner.emplace_back(centre + 0.8f * (p - centre));
  cv::Mat mask = cv::Mat::zeros(grey.size(), CV_8U);
  cv::fillConvexPoly(mask, inner, cv::Scalar(255));
  warped.copyTo(grey, mask);
  const BoardDetection d = DetectBoard(grey, grid);
  ASSERT_TRUE(d.found) << d.reason;
  EXPECT_EQ(std::count(d.tag_ids.begin(), d.tag_ids.end(), 14), 0);
  EXPECT_EQ(std::count(d.tag_ids.begin(), d.tag_ids.end(), 21), 0);
  std::string missing;
  for (int id = 0; id < 36; ++id)
    if (std::count(d.tag_ids.begin(), d.tag_ids.end(), id) == 0)
      missing += " " + std::to_string(id);
  EXPECT_EQ(d.tag_ids.size(), 34u * 4) << "missing:" << missing;
}

// A 6x4 grid declared otherwise decodes every tag, but the tags' places give
// it away: calib says what the photo shows instead of a sheared board frame.
TEST(Calib, AprilTagGridThatDoesNotMatchItsDeclarationIsRejected) {
  render::SessionSpec spec = AprilSpec();
  spec.seed = 24;
  RenderedBoard b = Render(spec);
  const std::pair<std::pair<int, int>, const char*> wrong[] = {
      {{7, 5}, "tags 0-23 seen in 6 columns and 4 rows; declared cols 7, rows 5"},
      {{4, 6}, "tags 0-23 seen in 6 columns and 4 rows; declared cols 4, rows 6"},
      {{5, 4}, "outside the declared grid's ids 0-19"},
      {{12, 2}, "tags 0-23 seen in 6 columns and 4 rows; declared cols 12, rows 2"}};
  for (const auto& [grid, message] : wrong) {
    BoardSpec declared = spec.board;
    declared.apriltag_grid.cols = grid.first;
    declared.apriltag_grid.rows = grid.second;
    const BoardDetection d = DetectBoard(b.grey, declared);
    EXPECT_FALSE(d.found) << grid.first << "x" << grid.second;
    EXPECT_NE(d.reason.find(message), std::string::npos) << d.reason;
  }
  // The right declaration, with a third of the board hidden, still passes.
  const double cx = b.truth["pattern_center_px"][0].get<double>();
  cv::rectangle(b.grey, cv::Point(static_cast<int>(cx) + 20, 0),
                cv::Point(b.grey.cols, b.grey.rows), cv::Scalar(128), cv::FILLED);
  const BoardDetection d = DetectBoard(b.grey, spec.board);
  EXPECT_TRUE(d.found) << d.reason;
}

// A row declared but never seen, where the board found puts it inside the
// photo: when the board's paper ends before it, the grid is declared too large
// (exit 5 from calib, naming board.rows). A row of the right grid hidden by
// something ends in no such edge: the scale still comes out, with a warning
// naming the row.
TEST(Calib, TagGridDeclaredWithARowTooManyIsRejectedAndAHiddenRowWarns) {
  render::SessionSpec spec = AprilSpec();
  spec.seed = 26;
  RenderedBoard b = Render(spec);
  BoardSpec declared = spec.board;
  declared.apriltag_grid.rows = 5;
  const BoardDetection wrong = DetectBoard(b.grey, declared);
  EXPECT_FALSE(wrong.found);
  EXPECT_NE(wrong.reason.find("board.rows: the board's paper ends"), std::string::npos)
      << wrong.reason;
  EXPECT_NE(wrong.reason.find("below row 4 (ids 18-23), where the declared row 5 (ids 24-29) "
                              "would be: tags 0-23 seen in 6 columns and 4 rows; declared cols 6, "
                              "rows 5"),
            std::string::npos)
      << wrong.reason;
  const Calibration right = Calibrate({DetectBoard(b.grey, spec.board)}, spec.board);
  ASSERT_TRUE(right.ok) << right.reason;
  for (const std::string& w : right.warnings) EXPECT_EQ(w.find("was seen"), std::string::npos) << w;
  // Row 4 of the right grid hidden by a lid-like shape (a curved, uneven
  // edge): found, with a warning.
  const auto corner = [&](int id, int c) {
    for (const auto& t : b.truth["tags"])
      if (t["id"].get<int>() == id)
        return cv::Point2d(t["corners_px"][c][0].get<double>(),
                           t["corners_px"][c][1].get<double>());
    ADD_FAILURE() << "tag " << id << " not in the truth";
    return cv::Point2d();
  };
  const cv::Point2d left = corner(18, 0), right_end = corner(23, 1);
  const double side_px = cv::norm(corner(18, 1) - left), gap_px = 0.3 * side_px;
  std::vector<cv::Point> lid;
  for (int k = 0; k <= 40; ++k) {
    const double f = k / 40.0;
    const cv::Point2d p = left + f * (right_end - left);
    const double wave =
        -0.6 * gap_px + (0.6 * gap_px + 0.15 * side_px) * 0.5 * (1 + std::sin(9 * f));
    lid.emplace_back(static_cast<int>(p.x + (f - 0.5) * 0.6 * side_px),
                     static_cast<int>(p.y + wave));
  }
  lid.emplace_back(static_cast<int>(right_end.x + 0.3 * side_px),
                   static_cast<int>(right_end.y + 3 * side_px));
  lid.emplace_back(static_cast<int>(left.x - 0.3 * side_px),
                   static_cast<int>(left.y + 3 * side_px));
  cv::fillPoly(b.grey, std::vector<std::vector<cv::Point>>{lid}, cv::Scalar(150));
  const BoardDetection hidden = DetectBoard(b.grey, spec.board);
  ASSERT_TRUE(hidden.found) << hidden.reason;
  EXPECT_EQ(
      std::count_if(hidden.tag_ids.begin(), hidden.tag_ids.end(), [](int id) { return id >= 18; }),
      0);
  const Calibration c = Calibrate({hidden}, spec.board);
  ASSERT_TRUE(c.ok) << c.reason;
  bool named = false;
  for (const std::string& w : c.warnings)
    named = named || w.find("row 4 (ids 18-23)") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(Calib, CheckerboardHintNamesTheWholeGridSeen) {
  render::SessionSpec spec;  // a 9x6 board
  spec.seed = 25;
  const RenderedBoard b = Render(spec);
  // (Declared 6x9, it is found: a checkerboard turned by 90°.)
  for (const auto& [cols, rows] : {std::pair{8, 5}, {10, 7}}) {
    BoardSpec declared = spec.board;
    declared.checkerboard.cols = cols;
    declared.checkerboard.rows = rows;
    const BoardDetection d = DetectBoard(b.grey, declared);
    ASSERT_FALSE(d.found);
    const std::string seen = cols < rows ? "a 6x9 grid" : "a 9x6 grid";
    EXPECT_NE(d.reason.find(seen + " of inner corners is visible"), std::string::npos) << d.reason;
  }
}

TEST(CalibRealPhotos, NasaTagsMatchTheUpstreamDetector) {
  const std::filesystem::path dir =
      std::filesystem::path(testing::Env("LIDCAL_SHARED_DATA")) / "board_apriltag_nasa";
  if (!std::filesystem::exists(dir / "33369213973_9d9bb4cc96_c.jpg")) {
    GTEST_SKIP() << "real photos not present (" << dir.string()
                 << "); see ../shared/data/SOURCES.md";
  }
  // Every tag in these photos has id 0: a 1 x 1 "grid" counts them all.
  BoardSpec one;
  one.type = BoardSpec::Type::kAprilTagGrid;
  one.apriltag_grid = {"tag36h11", 2, 1, 10, 1, 0};
  // The upstream reference (refine_edges off) has 25 tags in the second photo;
  // with the library's edge refinement on, as lidcal runs it, one small oblique
  // tag no longer decodes.
  const std::pair<const char*, int> expected[] = {{"33369213973_9d9bb4cc96_c", 12},
                                                  {"34085369442_304b6bafd9_c", 24},
                                                  {"34139872896_defdb2f8d9_c", 10}};
  for (const auto& [stem, count] : expected) {
    const BoardDetection d =
        DetectBoard(ToGrey(LoadImage(dir / (std::string(stem) + ".jpg"))), one);
    EXPECT_EQ(d.tags_seen, count) << stem;
    EXPECT_EQ(d.tag_layout, "standard");
  }
}

}  // namespace
}  // namespace lidcal::calib

namespace lidcal::calib {
namespace {

TEST(PlaneMm, ImageAlignedFrameRoundTripsAndKeepsLengths) {
  // A board rotated by 30° and mirrored, 0.1 mm/px, with and without a lens.
  const double c = std::cos(0.5236), s = std::sin(0.5236);
  const cv::Matx33d mm_from_px(0.1 * c, 0.1 * s, -20, 0.1 * s, -0.1 * c, 15, 1e-6, -2e-6, 1);
  CameraModel cam;
  cam.image_size = cv::Size(1600, 1200);
  cam.K = cv::Matx33d(1500, 0, 800, 0, 1500, 600, 0, 0, 1);
  cam.dist = {-0.1, 0.02, 0.001, -0.0005, 0.0};
  for (const bool lens : {false, true}) {
    const PlaneMm frame(mm_from_px, {810, 590},
                        lens ? std::optional<CameraModel>(cam) : std::nullopt);
    const cv::Point2d a(3.25, -1.5), b(3.25, 0.5);
    EXPECT_NEAR(cv::norm(frame.FromPx(frame.ToPx(a)) - a), 0, 1e-6);
    if (!lens) {
      EXPECT_NEAR(cv::norm(frame.FromPx({810, 590})), 0, 1e-12);
      // Up in mm is up in the image, right is right.
      const cv::Point2d pa = frame.ToPx(a), pb = frame.ToPx(b);
      EXPECT_LT(pb.y, pa.y);
      EXPECT_GT(frame.ToPx({1, 0}).x, frame.ToPx({0, 0}).x);
      EXPECT_NEAR(cv::norm(pb - pa) * 0.1, 2.0, 0.02);  // 2 mm at ~0.1 mm/px
    }
  }
}

}  // namespace
}  // namespace lidcal::calib
