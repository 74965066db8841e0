// Accuracy of the measure stage on rendered sessions with exact truth. For every
// configuration of a sweep (scale, skin tone, lashes, lid shadow, blur, noise,
// JPEG quality, head motion; eye shape, iris colour and limbus, greyscale and
// near-infrared, side gaze, head roll, eyeliner, glasses glare, skin creases,
// an epicanthic fold, an arched upper lid, a ring light's corneal spots, and all of these drawn
// per subject) a whole session is
// rendered, its board photo calibrated (lidcal::calib) and its gaze photos measured (MeasureSession
// with the manifest's ROIs, and again with automatic eye finding). Prints, per configuration:
// vertical tip error (mm, |measured − true|, upper and lower separately), displacement error (mm,
// vertical), pupil centre error (px), head shift error (px) and lids not measured; then the whole
// sweep's summary, and the reasons of the lids not measured, per configuration, with their counts.
// The measure issue's goals: tip median ≤ 0.05 mm, 95th ≤ 0.15 mm; displacement median ≤ 0.05 mm;
// pupil ≤ 0.5 px. Each row at 10-40 px/mm says which of the tip, displacement and missing-lid bars
// it misses (the sweep's summary alone hides a failing row), and the count of rows meeting them all
// follows. An eye counts as found automatically when its pupil lies within 1/7 mm of the truth (2
// px at 14 px/mm, never under 2 px). A second table gives each row's tip errors with every photo
// measured alone (a session of that photo as its 0° photo, with its ROIs, as lidcal measure --image
// measures a photo): no band carried over from the session's other photos. A row above 40 px/mm is
// reported, marked so, and not pooled. LIDCAL_BENCH_ONLY=TEXT runs only the rows whose label
// contains it; LIDCAL_BENCH_DETAIL=1 prints every lid's error on stderr; LIDCAL_BENCH_WRITE=DIR
// writes each rendered session to DIR/<config>_<seed>/, for lidcal measure.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "confidence_table.h"
#include "lid_quality.h"
#include "lidcal/calib/calib.h"
#include "lidcal/core/image_io.h"
#include "lidcal/measure/measure.h"
#include "lidcal/render/render.h"
#include "reason_kind.h"

using namespace lidcal;

namespace {

struct Config {
  Config() = default;
  explicit Config(const char* row) : name(row) {}
  const char* name = "";
  double px_per_mm = 14;
  render::FaceOptions face;      // skin tone, lashes, lid shadow, appearance
  render::PhotoEffects effects;  // blur, noise, JPEG, greyscale
  double head_mm = 0.3;
  double roll_deg = 0;
};

double Q(std::vector<double> v, double f) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(f * static_cast<double>(v.size())))];
}

struct Errors {
  std::vector<double> upper_mm, lower_mm, disp_mm, pupil_px, shift_px;
  std::vector<double> upper_signed_mm, lower_signed_mm;  // measured − true, y down
  // Each photo measured alone (no hints from the session's other photos), as
  // lidcal measure --image measures a photo: |tip dy| mm, and the lids missed.
  std::vector<double> alone_upper_mm, alone_lower_mm;
  int alone_missing = 0;
  // The fissure's ends in the sessions (eyes with both lids found): distance
  // from the true medial and lateral canthi, mm.
  std::vector<double> canthus_mm;
  int lids = 0, missing = 0, auto_found = 0, auto_total = 0;
  std::map<std::string, int> reasons;  // lids not measured, by reason (numbers dropped)
  // Per measured lid: its confidence and its tip's |dy| in photo pixels.
  std::vector<std::pair<double, double>> confidence_err_px;
  void Add(const Errors& o) {
    confidence_err_px.insert(confidence_err_px.end(), o.confidence_err_px.begin(),
                             o.confidence_err_px.end());
    for (const auto& [k, n] : o.reasons) reasons[k] += n;
    for (auto [a, b] : {std::pair{&upper_mm, &o.upper_mm},
                        {&lower_mm, &o.lower_mm},
                        {&disp_mm, &o.disp_mm},
                        {&pupil_px, &o.pupil_px},
                        {&shift_px, &o.shift_px},
                        {&upper_signed_mm, &o.upper_signed_mm},
                        {&lower_signed_mm, &o.lower_signed_mm},
                        {&alone_upper_mm, &o.alone_upper_mm},
                        {&alone_lower_mm, &o.alone_lower_mm},
                        {&canthus_mm, &o.canthus_mm}})
      a->insert(a->end(), b->begin(), b->end());
    alone_missing += o.alone_missing;
    lids += o.lids;
    missing += o.missing;
    auto_found += o.auto_found;
    auto_total += o.auto_total;
  }
};

// The measure issue's bars that `e` misses, e.g. "upper 95th 1.66 > 0.15 mm";
// empty when it meets them all: tip median ≤ 0.05 mm and 95th ≤ 0.15 mm for
// each lid, displacement median ≤ 0.05 mm, no lid missing.
std::string MissedBars(const Errors& e) {
  std::string out;
  const auto bar = [&out](const char* what, double v, double limit) {
    if (v <= limit) return;  // NAN (nothing measured) misses
    char b[96];
    std::snprintf(b, sizeof b, "%s%s %.3f > %.2f mm", out.empty() ? "" : "; ", what, v, limit);
    out += b;
  };
  bar("upper median", Q(e.upper_mm, 0.5), 0.05);
  bar("upper 95th", Q(e.upper_mm, 0.95), 0.15);
  bar("lower median", Q(e.lower_mm, 0.5), 0.05);
  bar("lower 95th", Q(e.lower_mm, 0.95), 0.15);
  if (!e.disp_mm.empty()) bar("displacement median", Q(e.disp_mm, 0.5), 0.05);
  if (e.missing > 0) out += (out.empty() ? "" : "; ") + std::to_string(e.missing) + " lids missing";
  return out;
}

// One table row; `verdict` is its bars column.
void Print(const char* name, const Errors& e, const std::string& verdict) {
  std::printf(
      "| %s | %.3f / %.3f | %.3f / %.3f | %+.3f / %+.3f | %.3f / %.3f | %.3f | %.2f / %.2f | %.3f "
      "| "
      "%d/%d | %d/%d | %s |\n",
      name, Q(e.upper_mm, 0.5), Q(e.upper_mm, 0.95), Q(e.lower_mm, 0.5), Q(e.lower_mm, 0.95),
      Q(e.upper_signed_mm, 0.5), Q(e.lower_signed_mm, 0.5), Q(e.disp_mm, 0.5), Q(e.disp_mm, 0.95),
      e.disp_mm.empty() ? NAN : Q(e.disp_mm, 1.0), Q(e.pupil_px, 0.5), Q(e.pupil_px, 1.0),
      Q(e.shift_px, 0.95), e.missing, e.lids, e.auto_found, e.auto_total, verdict.c_str());
  std::fflush(stdout);
}

Errors Run(const Config& c, std::uint64_t seed) {
  render::SessionSpec spec;
  spec.seed = seed;
  spec.camera.px_per_mm = c.px_per_mm;
  spec.camera.roll_deg = c.roll_deg;
  spec.face = c.face;
  spec.effects = c.effects;
  spec.head_motion_mm = c.head_mm;
  const render::RenderedSession s = render::RenderSession(spec);
  if (const char* dir = std::getenv("LIDCAL_BENCH_WRITE")) {
    // Keep the session for a look with lidcal measure: DIR/<config>_<seed>/.
    std::string name = c.name;
    for (char& ch : name)
      if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    const std::filesystem::path out =
        std::filesystem::path(dir) / (name + "_" + std::to_string(seed));
    std::filesystem::create_directories(out);
    render::WriteSession(s, out.string());
  }
  const auto image = [&](const std::string& name) {
    for (const auto& f : s.images)
      if (f.name == name) return ToGrey(DecodeImage(f.bytes, f.name));
    std::abort();
  };
  // Calibrate the board photo, as lidcal calib does.
  const BoardSpec board = ParseBoardSpec(JsonView(s.manifest["board"], "session.json"), nullptr);
  const calib::BoardDetection det =
      calib::DetectBoard(image(s.manifest["board"]["image"].get<std::string>()), board);
  const calib::Calibration cal = calib::Calibrate({det}, board);
  Errors e;
  if (!cal.ok) {
    std::printf("calibration failed: %s\n", cal.reason.c_str());
    return e;
  }
  const calib::PlaneMm plane(cal.board_mm_from_px, cal.board_center_px, cal.camera);
  std::vector<measure::SessionPhoto> photos;
  for (const auto& im : s.manifest["images"]) {
    const std::string f = im["file"].get<std::string>();
    photos.push_back({f, im["gaze_deg"].get<double>(), im.value("role", "fit"), image(f)});
  }
  std::array<std::optional<cv::Rect>, 2> rois;
  for (size_t k = 0; k < 2; ++k) {
    const auto& r = s.manifest["eyes"][k == 0 ? "right" : "left"]["roi"];
    rois[k] = cv::Rect(r[0].get<int>(), r[1].get<int>(), r[2].get<int>(), r[3].get<int>());
  }
  const measure::SessionMeasurement m = measure::MeasureSession(photos, rois, &plane);
  const measure::SessionMeasurement a = measure::MeasureSession(photos, {}, &plane);
  // A found lid's tip error against the truth's eye `te`, px (measured − true, y down).
  const auto tip_dy_px = [](const measure::LidMargin& lm, const OrderedJson& te, size_t l) {
    return lm.tip_px.y - te[l == 0 ? "upper" : "lower"]["tip_px"][1].get<double>();
  };
  for (size_t i = 0; i < photos.size(); ++i) {
    const OrderedJson& t = s.truth["images"][i];
    const measure::PhotoMeasurement& p = m.photos[i];
    // As lidcal measure --image does: a session of this photo alone, as its 0° photo
    // (so a rolled head is levelled on its own pupils).
    const measure::SessionMeasurement alone =
        measure::MeasureSession({{photos[i].file, 0.0, "fit", photos[i].grey}}, rois, &plane);
    for (size_t k = 0; k < 2; ++k) {
      const measure::EyeMeasurement& eye = alone.photos[0].eyes[k];
      const OrderedJson& te = t["eyes"][k == 0 ? "right" : "left"];
      for (size_t l = 0; l < 2; ++l) {
        const measure::LidMargin& lm = l == 0 ? eye.lids.upper : eye.lids.lower;
        if (!eye.found || !lm.found) {
          ++e.alone_missing;
          continue;
        }
        const double err_px = tip_dy_px(lm, te, l);
        (l == 0 ? e.alone_upper_mm : e.alone_lower_mm).push_back(std::abs(err_px) * cal.mm_per_px);
        if (std::getenv("LIDCAL_BENCH_DETAIL"))
          std::fprintf(stderr, "seed %llu %s alone %s %s: tip error %+.3f mm, band %.2f px\n",
                       static_cast<unsigned long long>(seed), photos[i].file.c_str(),
                       k == 0 ? "right" : "left", l == 0 ? "upper" : "lower",
                       err_px * cal.mm_per_px, lm.band_px);
      }
    }
    const cv::Point2d ts(t["head_shift_px"][0].get<double>(), t["head_shift_px"][1].get<double>());
    if (i > 0) e.shift_px.push_back(cv::norm(p.head_shift_px - ts));
    for (size_t k = 0; k < 2; ++k) {
      const char* side = k == 0 ? "right" : "left";
      const OrderedJson& te = t["eyes"][side];
      const cv::Point2d pupil(te["pupil_px"][0].get<double>(), te["pupil_px"][1].get<double>());
      ++e.auto_total;
      // Found when its pupil lies within 1/7 mm of the truth (2 px at the
      // samples' 14 px/mm), and never under 2 px.
      if (a.photos[i].eyes[k].found && cv::norm(a.photos[i].eyes[k].iris.pupil_center_px - pupil) <
                                           std::max(2.0, (1.0 / 7.0) / cal.mm_per_px))
        ++e.auto_found;
      const measure::EyeMeasurement& eye = p.eyes[k];
      if (eye.found) e.pupil_px.push_back(cv::norm(eye.iris.pupil_center_px - pupil));
      if (eye.found && eye.lids.upper.found && eye.lids.lower.found) {
        for (const auto& [found, key] : {std::pair{eye.medial_canthus_px, "medial_canthus_px"},
                                         std::pair{eye.lateral_canthus_px, "lateral_canthus_px"}}) {
          const cv::Point2d truth(te[key][0].get<double>(), te[key][1].get<double>());
          e.canthus_mm.push_back(cv::norm(found - truth) * cal.mm_per_px);
        }
      }
      if (eye.found && std::getenv("LIDCAL_BENCH_DETAIL"))
        std::fprintf(stderr, "seed %llu %s %s pupil error (%+.2f, %+.2f) px, radius %.1f px\n",
                     static_cast<unsigned long long>(seed), photos[i].file.c_str(), side,
                     eye.iris.pupil_center_px.x - pupil.x, eye.iris.pupil_center_px.y - pupil.y,
                     eye.iris.radius_px);
      for (size_t l = 0; l < 2; ++l) {
        ++e.lids;
        const measure::LidMargin& lm = l == 0 ? eye.lids.upper : eye.lids.lower;
        if (!eye.found || !lm.found) {
          ++e.missing;
          e.reasons[std::string(c.name) + ": " +
                    bench::ReasonKind(eye.found ? lm.reason : eye.reason, 140)]++;
          if (std::getenv("LIDCAL_BENCH_DETAIL"))
            std::fprintf(stderr, "seed %llu %s %s %s: not measured: %s\n",
                         static_cast<unsigned long long>(seed), photos[i].file.c_str(), side,
                         l == 0 ? "upper" : "lower", (eye.found ? lm.reason : eye.reason).c_str());
          continue;
        }
        const double err_px = tip_dy_px(lm, te, l);
        (l == 0 ? e.upper_mm : e.lower_mm).push_back(std::abs(err_px) * cal.mm_per_px);
        (l == 0 ? e.upper_signed_mm : e.lower_signed_mm).push_back(err_px * cal.mm_per_px);
        e.confidence_err_px.emplace_back(lm.confidence, std::abs(err_px));
        if (std::getenv("LIDCAL_BENCH_QUALITY"))
          std::fprintf(stderr, "quality rendered %s seed%llu %s %s abs_px %.3f %s\n", c.name,
                       static_cast<unsigned long long>(seed), photos[i].file.c_str(),
                       l == 0 ? "upper" : "lower", std::abs(err_px),
                       bench::QualityLine(lm, eye.iris.radius_px).c_str());
        if (std::getenv("LIDCAL_BENCH_DETAIL"))
          std::fprintf(stderr,
                       "seed %llu %s gaze %+.1f %s %s: tip error %+.3f mm (x %.1f px from pupil), "
                       "band %.2f px, conf %.2f\n",
                       static_cast<unsigned long long>(seed), photos[i].file.c_str(),
                       photos[i].gaze_deg, side, l == 0 ? "upper" : "lower", err_px * cal.mm_per_px,
                       lm.tip_px.x - eye.iris.center_px.x, lm.band_px, lm.confidence);
      }
    }
  }
  for (size_t d = 0; d < m.displacements.size(); ++d) {
    const OrderedJson& td = s.truth["displacements"][d];
    for (size_t k = 0; k < 2; ++k) {
      for (size_t l = 0; l < 2; ++l) {
        const std::string key =
            std::string(k == 0 ? "right" : "left") + (l == 0 ? "_upper_mm" : "_lower_mm");
        if (m.displacements[d].mm[k][l])
          e.disp_mm.push_back(std::abs(m.displacements[d].mm[k][l]->y - td[key][1].get<double>()));
      }
    }
  }
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 2;
  std::vector<Config> configs;
  for (double s : {10.0, 14.0, 24.0}) {
    Config c{"scale"};
    c.px_per_mm = s;
    configs.push_back(c);
  }
  for (const char* tone : {"light", "medium", "tan", "dark"}) {
    Config c{tone};
    c.face.skin_tone = tone;
    configs.push_back(c);
  }
  Config c;
  c = Config{"dense long lashes"};
  c.face.lash_density_per_mm = 5;
  c.face.lash_length_mm = 10;
  configs.push_back(c);
  c = Config{"sparse short lashes"};
  c.face.lash_density_per_mm = 1.5;
  c.face.lash_length_mm = 4;
  configs.push_back(c);
  c = Config{"hanging lashes 30%"};
  c.face.lash_hang_fraction = 0.3;
  configs.push_back(c);
  c = Config{"no lash line"};  // pale lash roots: the lid skin meets the globe
  c.face.lash_line = 0;
  configs.push_back(c);
  c = Config{"lid shadow 0.5"};
  c.face.lid_shadow = 0.5;
  configs.push_back(c);
  c = Config{"no lid shadow"};
  c.face.lid_shadow = 0;
  configs.push_back(c);
  c = Config{"blur 1.5 px"};
  c.effects.blur_sigma_px = 1.5;
  configs.push_back(c);
  c = Config{"noise 4"};
  c.effects.read_noise = 4;
  configs.push_back(c);
  c = Config{"JPEG 60"};
  c.effects.jpeg_quality = 60;
  configs.push_back(c);
  c = Config{"head motion 0.5 mm"};
  c.head_mm = 0.5;
  configs.push_back(c);
  c = Config{"scale 8"};
  c.px_per_mm = 8;
  configs.push_back(c);
  // Below the toolkit's range, toward the real annotated faces (0.5-2.4 px/mm):
  // where the error grows and where detection fails.
  for (double s : {6.0, 4.0, 3.0, 2.0}) {
    c = Config{"low scale"};
    c.px_per_mm = s;
    configs.push_back(c);
  }
  // The eyes people have (render::FaceOptions), at the default scale.
  for (const char* shape : {"wide", "narrow", "hooded", "ptotic"}) {
    c = Config{shape};
    c.face.eye_shape = shape;
    configs.push_back(c);
  }
  c = Config{"dark iris"};
  c.face.iris_colour = "dark";
  configs.push_back(c);
  c = Config{"blue iris, soft limbus"};
  c.face.iris_colour = "blue";
  c.face.limbus_softness = 1;
  configs.push_back(c);
  c = Config{"grey iris, soft limbus"};
  c.face.iris_colour = "grey";
  c.face.limbus_softness = 1;
  configs.push_back(c);
  c = Config{"greyscale"};
  c.effects.greyscale = true;
  configs.push_back(c);
  c = Config{"near-infrared"};
  c.face.illumination = "nir";
  c.effects.greyscale = true;
  configs.push_back(c);
  c = Config{"side gaze 20 deg"};
  c.face.side_gaze_deg = 20;
  configs.push_back(c);
  c = Config{"side gaze 30 deg"};
  c.face.side_gaze_deg = 30;
  configs.push_back(c);
  c = Config{"head roll 20 deg"};
  c.roll_deg = 20;
  configs.push_back(c);
  c = Config{"eyeliner, mascara"};
  c.face.eyeliner = 1;
  configs.push_back(c);
  c = Config{"glasses glare"};
  c.face.glasses_glare = 0.7;
  configs.push_back(c);
  c = Config{"skin creases"};
  c.face.skin_creases = 1;
  configs.push_back(c);
  c = Config{"epicanthic fold"};
  c.face.epicanthic_fold = 1;
  configs.push_back(c);
  c = Config{"arched upper lid"};
  c.face.upper_lid_arch = 1;
  configs.push_back(c);
  c = Config{"ring light"};
  c.face.ring_light = 1;
  configs.push_back(c);
  c = Config{"varied appearance"};
  c.face.varied = true;
  configs.push_back(c);
  if (!std::getenv("LIDCAL_BENCH_QUICK")) {
    c = Config{"scale 40"};
    c.px_per_mm = 40;
    configs.push_back(c);
    // Above the range, as phone and DSLR macro eye photos are (50-80 px/mm):
    // reported, not held to the bars.
    c = Config{"high scale, varied appearance"};
    c.px_per_mm = 70;
    c.face.varied = true;
    configs.push_back(c);
  }
  std::printf(
      "| config | upper tip err median / 95th mm | lower tip err median / 95th mm | tip bias upper "
      "/ lower mm (median, y down) | displacement "
      "err median / 95th mm | max mm | pupil err median / max px | head shift err 95th px | lids "
      "not measured | eyes found automatically | bars "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  Errors all;
  int rows_in_range = 0, rows_meeting = 0;
  std::vector<std::pair<std::string, Errors>> rows;     // for the photos-alone table
  std::map<std::string, int> reasons;                   // of every row
  const char* only = std::getenv("LIDCAL_BENCH_ONLY");  // run only configs whose name contains it
  for (const Config& cfg : configs) {
    char label[64];
    std::snprintf(label, sizeof label, "%s (%.0f px/mm)", cfg.name, cfg.px_per_mm);
    if (only && !std::strstr(label, only)) continue;
    Errors e;
    for (int k = 0; k < seeds; ++k) e.Add(Run(cfg, 500 + static_cast<std::uint64_t>(k)));
    const bool in_range = cfg.px_per_mm >= 10 && cfg.px_per_mm <= 40;
    const std::string missed = MissedBars(e);
    std::string verdict = missed.empty() ? "meets" : missed;
    if (cfg.px_per_mm < 10) verdict = "(below the range)";
    if (cfg.px_per_mm > 40) verdict = "(above the range) " + verdict;
    Print(label, e, verdict);
    if (in_range) {
      all.Add(e);
      ++rows_in_range;
      if (missed.empty()) ++rows_meeting;
    }
    for (const auto& [k, n] : e.reasons) reasons[k] += n;
    rows.emplace_back(label, e);
  }
  const std::string all_missed = MissedBars(all);
  Print("**all at 10-40 px/mm**", all, all_missed.empty() ? "meets" : all_missed);
  std::printf("\nrows at 10-40 px/mm meeting every bar: %d of %d\n", rows_meeting, rows_in_range);
  // The same photos, each measured alone with its ROIs: no lash band or lower
  // band carried over from the session's other photos.
  std::printf(
      "\n| config, each photo measured alone | upper tip err median / 95th mm | lower tip err "
      "median / 95th mm | lids not measured |\n|---|---|---|---|\n");
  rows.emplace_back("**all at 10-40 px/mm**", all);
  for (const auto& [label, e] : rows)
    std::printf("| %s | %.3f / %.3f | %.3f / %.3f | %d/%d |\n", label.c_str(),
                Q(e.alone_upper_mm, 0.5), Q(e.alone_upper_mm, 0.95), Q(e.alone_lower_mm, 0.5),
                Q(e.alone_lower_mm, 0.95), e.alone_missing, e.lids);
  // The fissure's ends (not a bar: the tips and displacements are what the
  // fit uses, but a contour cut short at a canthus bends its margin there).
  std::printf(
      "\n| config | canthi (sessions, both lids found): error median / 95th mm |\n|---|---|\n");
  for (const auto& [label, e] : rows)
    std::printf("| %s | %.2f / %.2f |\n", label.c_str(), Q(e.canthus_mm, 0.5),
                Q(e.canthus_mm, 0.95));
  // The measure issue's confidence bar, on the rendered lids at 10-40 px/mm
  // (a lid's error here is its tip's |dy|, the figure the fit uses).
  bench::ConfidenceTally confidence;
  for (const auto& [lid_confidence, err_px] : all.confidence_err_px)
    confidence.Add(lid_confidence, err_px);
  confidence.Print(" (lids at 10-40 px/mm, error = abs tip dy)");
  if (!reasons.empty()) {
    std::printf("\n| lids not measured: config: reason | count |\n|---|---|\n");
    for (const auto& [k, n] : reasons) std::printf("| %s | %d |\n", k.c_str(), n);
  }
  return 0;
}
