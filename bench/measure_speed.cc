// Speed of the measure stage on one 12-megapixel gaze photo (a rendered eye
// region at 44 px/mm: 4928 x 2376 px), with the manifest's ROIs and with
// automatic eye finding; and the head registration of a second photo.
// The measure issue's goal: 150 ms per photo.
#include <benchmark/benchmark.h>

#include "lidcal/core/image_io.h"
#include "lidcal/measure/measure.h"
#include "lidcal/render/render.h"

using namespace lidcal;

namespace {

struct Photos {
  std::vector<measure::SessionPhoto> photos;
  std::array<std::optional<cv::Rect>, 2> rois;
};

const Photos& Session12Mp() {
  static const Photos p = [] {
    render::SessionSpec spec;
    spec.seed = 7;
    spec.camera.px_per_mm = 44;
    spec.fit_gaze_deg = {0, 15};
    spec.validation_gaze_deg = {};
    spec.head_motion_mm = 0.3;
    spec.supersamples = 13;
    const render::RenderedSession s = render::RenderSession(spec);
    Photos out;
    for (const auto& im : s.manifest["images"]) {
      const std::string f = im["file"].get<std::string>();
      for (const auto& file : s.images) {
        if (file.name == f)
          out.photos.push_back(
              {f, im["gaze_deg"].get<double>(), "fit", ToGrey(DecodeImage(file.bytes, file.name))});
      }
    }
    for (size_t k = 0; k < 2; ++k) {
      const auto& r = s.manifest["eyes"][k == 0 ? "right" : "left"]["roi"];
      out.rois[k] = cv::Rect(r[0].get<int>(), r[1].get<int>(), r[2].get<int>(), r[3].get<int>());
    }
    return out;
  }();
  return p;
}

void BM_MeasurePhotoWithRois(benchmark::State& state) {
  const Photos& p = Session12Mp();
  const std::array<cv::Rect, 2> rois = {*p.rois[0], *p.rois[1]};
  for (auto _ : state) benchmark::DoNotOptimize(measure::MeasurePhoto(p.photos[0].grey, rois, {}));
  state.SetLabel(std::to_string(p.photos[0].grey.cols) + "x" +
                 std::to_string(p.photos[0].grey.rows));
}
BENCHMARK(BM_MeasurePhotoWithRois)->Unit(benchmark::kMillisecond);

void BM_MeasurePhotoAutomatic(benchmark::State& state) {
  const Photos& p = Session12Mp();
  for (auto _ : state) benchmark::DoNotOptimize(measure::MeasurePhoto(p.photos[0].grey, {}, {}));
}
BENCHMARK(BM_MeasurePhotoAutomatic)->Unit(benchmark::kMillisecond);

void BM_LocateEyes(benchmark::State& state) {
  const Photos& p = Session12Mp();
  for (auto _ : state) benchmark::DoNotOptimize(measure::LocateEyes(p.photos[0].grey));
}
BENCHMARK(BM_LocateEyes)->Unit(benchmark::kMillisecond);

// Two photos: the 0° one and one registered to it and measured (per photo:
// half of this).
void BM_MeasureSessionTwoPhotos(benchmark::State& state) {
  const Photos& p = Session12Mp();
  for (auto _ : state) benchmark::DoNotOptimize(measure::MeasureSession(p.photos, p.rois, nullptr));
}
BENCHMARK(BM_MeasureSessionTwoPhotos)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
