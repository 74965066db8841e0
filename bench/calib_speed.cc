// Speed of board detection on a 12-megapixel photo, side by side in one run:
// lidcal's detector against plain full-resolution findChessboardCornersSB and
// plain AprilTag at quad_decimate = 1. Each benchmark also reports its corner
// RMS against the rendered truth (counter corner_rms_px).
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>

#include "apriltag_adapter.h"
#include "lidcal/calib/calib.h"
#include "lidcal/render/truth.h"

using namespace lidcal;

namespace {

render::SessionSpec Spec12Mp(bool april) {
  render::SessionSpec spec;
  spec.seed = 77;
  spec.camera.px_per_mm = 36;
  spec.camera.field_width_mm = 4000 / 36.0;  // 4000 x 3000 px
  spec.camera.field_height_mm = 3000 / 36.0;
  if (april) {
    spec.board.type = BoardSpec::Type::kAprilTagGrid;
    spec.board.apriltag_grid = {"tag36h11", 6, 4, 5.0, 1.5, 0};
  }
  return spec;
}

const render::RenderedBoard& Board(bool april) {
  static const render::RenderedBoard checker = render::RenderBoardPhoto(Spec12Mp(false));
  static const render::RenderedBoard grid = render::RenderBoardPhoto(Spec12Mp(true));
  return april ? grid : checker;
}

void BM_Checkerboard_Lidcal(benchmark::State& state) {
  const auto& b = Board(false);
  calib::BoardDetection d;
  for (auto _ : state) d = calib::DetectBoard(b.grey, Spec12Mp(false).board);
  state.counters["corner_rms_px"] = render::CornerRmsPx(d.image_px, b.truth);
  state.counters["points"] = static_cast<double>(d.image_px.size());
}

void BM_Checkerboard_PlainSB_FullRes(benchmark::State& state) {
  const auto& b = Board(false);
  std::vector<cv::Point2f> c;
  for (auto _ : state) {
    c.clear();
    cv::findChessboardCornersSB(b.grey, cv::Size(9, 6), c,
                                cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
  }
  state.counters["corner_rms_px"] =
      render::CornerRmsPx(std::vector<cv::Point2d>(c.begin(), c.end()), b.truth);
  state.counters["points"] = static_cast<double>(c.size());
}

void BM_AprilGrid_Lidcal(benchmark::State& state) {
  const auto& b = Board(true);
  calib::BoardDetection d;
  for (auto _ : state) d = calib::DetectBoard(b.grey, Spec12Mp(true).board);
  state.counters["corner_rms_px"] = render::CornerRmsPx(d.image_px, b.truth);
  state.counters["points"] = static_cast<double>(d.image_px.size());
}

void BM_AprilGrid_PlainDecimate1(benchmark::State& state) {
  const auto& b = Board(true);
  const apriltag::Family family("tag36h11");
  apriltag::DetectorOptions o;
  o.quad_decimate = 1;
  const apriltag::Detector detector(family, o);
  std::vector<apriltag::TagDetection> tags;
  for (auto _ : state) tags = detector.Detect(b.grey);
  std::vector<cv::Point2d> pts;
  for (const auto& t : tags) pts.insert(pts.end(), t.corners_px.begin(), t.corners_px.end());
  state.counters["corner_rms_px"] = render::CornerRmsPx(pts, b.truth);
  state.counters["points"] = static_cast<double>(pts.size());
}

}  // namespace

BENCHMARK(BM_Checkerboard_Lidcal)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_Checkerboard_PlainSB_FullRes)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_AprilGrid_Lidcal)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_AprilGrid_PlainDecimate1)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_MAIN();
