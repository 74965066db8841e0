// Iris/pupil centre accuracy on rendered sessions with exact truth: for every
// gaze photo and eye (manifest ROIs), the distance between lidcal's pupil
// centre and the true one, the same for the iris (limbus) centre alone, how
// often the pupil's own outline was seen, and the iris radius error, over scale
// and seeds. Prints a table (the measure issue's goal for the pupil: 0.5 px).
#include <algorithm>
#include <cstdio>

#include "lidcal/core/image_io.h"
#include "lidcal/measure/iris.h"
#include "lidcal/render/render.h"

using namespace lidcal;

int main() {
  std::printf(
      "| px/mm | photos x eyes | found | pupil seen | pupil centre error median / 95th / max px "
      "| limbus centre error median / 95th / max px | radius error median / max px |\n"
      "|---|---|---|---|---|---|---|\n");
  for (double scale : {10.0, 14.0, 24.0, 40.0}) {
    std::vector<double> errs, limbus_errs, rerrs;
    int total = 0, found = 0, pupil_seen = 0;
    for (int seed = 0; seed < 3; ++seed) {
      render::SessionSpec spec;
      spec.seed = 300 + static_cast<std::uint64_t>(seed);
      spec.camera.px_per_mm = scale;
      spec.head_motion_mm = 0.3;
      const render::RenderedSession s = render::RenderSession(spec);
      for (size_t i = 0; i < s.truth["images"].size(); ++i) {
        const OrderedJson& t = s.truth["images"][i];
        const std::string file = t["file"].get<std::string>();
        cv::Mat grey;
        for (const auto& f : s.images) {
          if (f.name == file) grey = ToGrey(DecodeImage(f.bytes, f.name));
        }
        for (const char* side : {"right", "left"}) {
          const auto& r = s.manifest["eyes"][side]["roi"];
          const cv::Rect roi(r[0].get<int>(), r[1].get<int>(), r[2].get<int>(), r[3].get<int>());
          const measure::IrisResult iris = measure::FindIris(grey, roi);
          ++total;
          if (!iris.found) continue;
          ++found;
          const cv::Point2d truth(t["eyes"][side]["pupil_px"][0].get<double>(),
                                  t["eyes"][side]["pupil_px"][1].get<double>());
          errs.push_back(cv::norm(iris.pupil_center_px - truth));
          limbus_errs.push_back(cv::norm(iris.center_px - truth));
          pupil_seen += iris.pupil_found ? 1 : 0;
          rerrs.push_back(
              std::abs(iris.radius_px - t["eyes"][side]["iris_radius_px"].get<double>()));
        }
      }
    }
    std::sort(errs.begin(), errs.end());
    std::sort(limbus_errs.begin(), limbus_errs.end());
    std::sort(rerrs.begin(), rerrs.end());
    const auto q = [](const std::vector<double>& v, double f) {
      return v.empty() ? NAN
                       : v[std::min(v.size() - 1,
                                    static_cast<size_t>(f * static_cast<double>(v.size())))];
    };
    std::printf("| %.0f | %d | %d | %d | %.3f / %.3f / %.3f | %.3f / %.3f / %.3f | %.3f / %.3f |\n",
                scale, total, found, pupil_seen, q(errs, 0.5), q(errs, 0.95),
                errs.empty() ? NAN : errs.back(), q(limbus_errs, 0.5), q(limbus_errs, 0.95),
                limbus_errs.empty() ? NAN : limbus_errs.back(), q(rerrs, 0.5),
                rerrs.empty() ? NAN : rerrs.back());
    std::fflush(stdout);
  }
  return 0;
}
