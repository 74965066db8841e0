// Accuracy of lidcal calib on rendered boards with exact truth: corner error and
// mm_per_px error over a sweep of scale, blur, board rotation, perspective,
// noise and JPEG quality, next to plain full-resolution findChessboardCornersSB.
// Prints a table; exits 0 (a benchmark reports, it does not judge).
#include <cstdio>

#include <opencv2/calib3d.hpp>

#include "lidcal/calib/calib.h"
#include "lidcal/render/truth.h"

using namespace lidcal;

int main() {
  std::printf(
      "| board | px/mm | blur px | jpeg | seeds | corner RMS px (max over seeds) | plain SB RMS px "
      "| mm_per_px error %% (max abs) | sigma/|error| |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  double worst_checker = 0, worst_april = 0, worst_scale = 0;
  for (int type = 0; type < 2; ++type) {
    for (double scale : {8.0, 14.0, 24.0, 40.0}) {
      for (double blur : {0.5, 1.0, 2.0}) {
        const int jpeg = blur < 1.5 ? 92 : 75;
        double max_rms = 0, max_plain = 0, max_err = 0, ratio = 0;
        const int seeds = 2;
        for (int seed = 0; seed < seeds; ++seed) {
          render::SessionSpec spec;
          spec.seed =
              1000 + static_cast<std::uint64_t>(seed) * 7 + static_cast<std::uint64_t>(scale);
          if (type == 1) {
            spec.board.type = BoardSpec::Type::kAprilTagGrid;
            spec.board.apriltag_grid = {"tag36h11", 6, 4, 5.0, 1.5, 0};
          }
          spec.camera.px_per_mm = scale;
          spec.camera.field_width_mm = 72;
          spec.camera.field_height_mm = 54;
          spec.camera.tilt_x_deg = seed ? -4 : 3;
          spec.camera.tilt_y_deg = seed ? 3 : -2;
          spec.board_rotation_deg = 10;
          spec.effects.blur_sigma_px = blur;
          spec.effects.jpeg_quality = jpeg;
          const render::RenderedBoard b = render::RenderBoardPhoto(spec);
          const calib::BoardDetection d = calib::DetectBoard(b.grey, spec.board);
          if (!d.found) {
            max_rms = max_err = INFINITY;
            continue;
          }
          max_rms = std::max(max_rms, render::CornerRmsPx(d.image_px, b.truth));
          const calib::Calibration c = calib::Calibrate({d}, spec.board);
          const double err = c.mm_per_px / b.truth["mm_per_px"].get<double>() - 1;
          max_err = std::max(max_err, std::abs(err));
          ratio = std::max(ratio,
                           std::abs(err) * b.truth["mm_per_px"].get<double>() / c.mm_per_px_sigma);
          if (type == 0) {
            std::vector<cv::Point2f> plain;
            if (cv::findChessboardCornersSB(b.grey, cv::Size(9, 6), plain,
                                            cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY)) {
              std::vector<cv::Point2d> p(plain.begin(), plain.end());
              max_plain = std::max(max_plain, render::CornerRmsPx(p, b.truth));
            }
          }
        }
        (type == 0 ? worst_checker : worst_april) =
            std::max(type == 0 ? worst_checker : worst_april, max_rms);
        worst_scale = std::max(worst_scale, max_err);
        std::printf("| %s | %.0f | %.1f | %d | %d | %.4f | %s | %.4f | %.1f |\n",
                    type ? "apriltag 6x4" : "checker 9x6", scale, blur, jpeg, seeds, max_rms,
                    type ? "-" : cv::format("%.4f", max_plain).c_str(), 100 * max_err, ratio);
        std::fflush(stdout);
      }
    }
  }
  std::printf(
      "\nworst corner RMS: checkerboard %.4f px (goal 0.05), AprilTag %.4f px (goal 0.1); worst "
      "mm_per_px error %.4f %% (goal 0.1 %%)\n",
      worst_checker, worst_april, 100 * worst_scale);
  return 0;
}
