// lidcal calib on the real photos in ../shared/data (research-only; never copied
// into the repo). Prints: OpenCV's 13 left*.jpg (detection, intrinsics against
// OpenCV's reference fx = 535.92 px), AprilGrid tag counts against the upstream
// tests' expected counts, and the NASA photos' tags against the upstream
// detector output. Usage: calib_real [DATA_DIR]
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apriltag_adapter.h"
#include "lidcal/calib/calib.h"
#include "lidcal/core/image_io.h"

using namespace lidcal;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  const fs::path data = argc > 1 ? fs::path(argv[1]) : fs::path(LIDCAL_SHARED_DATA);
  if (!fs::exists(data / "board_opencv_chessboard")) {
    std::printf("real photos not found in %s (see ../shared/data/SOURCES.md); nothing measured\n",
                data.c_str());
    return 0;
  }
  // 1. OpenCV chessboard set.
  BoardSpec checker;
  checker.checkerboard = {9, 6, 25.0};
  std::vector<calib::BoardDetection> views;
  int found = 0;
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    char name[32];
    std::snprintf(name, sizeof(name), "left%02d.jpg", i);
    views.push_back(
        calib::DetectBoard(ToGrey(LoadImage(data / "board_opencv_chessboard" / name)), checker));
    found += views.back().found;
  }
  for (bool fix : {false, true}) {
    calib::CalibOptions o;
    o.fix_aspect_ratio = fix;
    const calib::Calibration c = calib::Calibrate(views, checker, o);
    if (!c.camera) {
      std::printf("left*.jpg: %d/13 detected, no intrinsics (%s)\n", found, c.reason.c_str());
      continue;
    }
    std::printf(
        "left*.jpg: %d/13 detected; %s: fx %.2f fy %.2f cx %.2f cy %.2f k1 %.3f (reference fx "
        "535.92, %+.2f %%), RMS %.3f px (reference 0.39)\n",
        found, fix ? "fx = fy" : "free aspect", c.camera->K(0, 0), c.camera->K(1, 1),
        c.camera->K(0, 2), c.camera->K(1, 2), c.camera->dist[0],
        100 * (c.camera->K(0, 0) / 535.92 - 1), c.camera->rms_px);
  }
  // 2. AprilGrid photos: tags of tag36h11 seen (any id).
  std::printf("\n| AprilGrid photo | size | tags found | expected |\n|---|---|---|---|\n");
  const std::pair<const char*, int> grids[] = {{"iphone", 66},     {"EuRoC", 36},    {"TUM_VI", 36},
                                               {"right", 36},      {"r45", 36},      {"top", 36},
                                               {"two_boards", 72}, {"top_right", -1}};
  for (const auto& [name, expected] : grids) {
    // The 36-tag photos show a 6 x 6 Kalibr grid (ids 0-35); for the others the
    // layout is not documented: a 12 x 12 spec accepts every id up to 143.
    BoardSpec grid;
    grid.type = BoardSpec::Type::kAprilTagGrid;
    grid.apriltag_grid = {"tag36h11", 12, 12, 8.8, 2.64, 0};
    if (expected == 36 || expected < 0) grid.apriltag_grid.cols = grid.apriltag_grid.rows = 6;
    const Image img = LoadImage(data / "board_aprilgrid" / (std::string(name) + ".png"));
    const calib::BoardDetection d = calib::DetectBoard(ToGrey(img), grid);
    std::printf("| %s | %dx%d %d-bit | %d | %s |\n", name, img.info.width, img.info.height,
                img.info.bit_depth, d.tags_seen,
                expected < 0 ? "(no reference)" : std::to_string(expected).c_str());
  }
  // 3. NASA photos: our tags against the upstream detector output (apriltag's own
  // p[] order and pixel convention, decimate 1, refine_edges off).
  std::printf(
      "\n| NASA photo | upstream tags | ours (same settings) | matched | median corner distance px "
      "|\n|---|---|---|---|---|\n");
  for (const char* stem :
       {"33369213973_9d9bb4cc96_c", "34085369442_304b6bafd9_c", "34139872896_defdb2f8d9_c"}) {
    std::vector<std::array<cv::Point2d, 4>> ref;
    std::ifstream in(data / "board_apriltag_nasa" / (std::string(stem) + ".txt"));
    for (std::string line; std::getline(in, line);) {
      for (char& ch : line) {
        if (ch == '(' || ch == ')' || ch == ',') ch = ' ';
      }
      std::istringstream s(line);
      int id;
      std::array<cv::Point2d, 4> p;
      if (!(s >> id)) continue;
      for (auto& q : p) s >> q.x >> q.y;
      // To lidcal's convention and corner order (TL, TR, BR, BL = p[3], p[2], p[1], p[0]).
      std::array<cv::Point2d, 4> ours;
      for (int k = 0; k < 4; ++k)
        ours[static_cast<size_t>(k)] = p[static_cast<size_t>(3 - k)] - cv::Point2d(0.5, 0.5);
      ref.push_back(ours);
    }
    const Image img = LoadImage(data / "board_apriltag_nasa" / (std::string(stem) + ".jpg"));
    const apriltag::Family family("tag36h11");
    apriltag::DetectorOptions o;
    o.quad_decimate = 1;
    o.refine_edges = false;
    o.max_hamming = 2;  // the library default the upstream output was made with
    const apriltag::Detector det(family, o);
    const auto tags = det.Detect(ToGrey(img));
    std::vector<double> dist;
    int matched = 0;
    for (const auto& r : ref) {
      double best = 1e9;
      const apriltag::TagDetection* hit = nullptr;
      for (const auto& t : tags) {
        const double dd = cv::norm(t.corners_px[0] - r[0]);
        if (dd < best) {
          best = dd;
          hit = &t;
        }
      }
      if (!hit || best > 3) continue;
      ++matched;
      for (int k = 0; k < 4; ++k)
        dist.push_back(
            cv::norm(hit->corners_px[static_cast<size_t>(k)] - r[static_cast<size_t>(k)]));
    }
    std::sort(dist.begin(), dist.end());
    std::printf("| %s | %zu | %zu | %d | %.4f |\n", stem, ref.size(), tags.size(), matched,
                dist.empty() ? NAN : dist[dist.size() / 2]);
  }
  return 0;
}
