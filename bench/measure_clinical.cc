// The lid margins on real clinical eye close-ups at the toolkit's scale (about
// 22 px/mm, one eye per photo, greyscale). The photos are third-party patient
// photos with no stated licence: they are never copied into the repository.
// The folder is given as the first argument or in LIDCAL_CLINICAL_DIR; without
// it the bench skips. It must hold the photos and a dlib imglab XML file whose
// boxes carry 8 parts per eye: 1 and 5 near the fissure's ends, 2-4 on the
// upper margin, 6-8 on the lower margin (integer clicks).
//
// For every annotated margin point (x, y): the vertical distance at x between
// the point and the measured margin contour, px. A point is "measured" when its
// lid was found and its contour spans x. Printed: the share of points measured,
// the median and 90th percentile of |distance| per lid and over both, the
// signed median, whether the measure issue's bars are met (points measured
// >= 95 %, median <= 2.5 px, 90th <= 6 px), the reasons of the lids not
// measured with their counts, and the confidence table and its bar (how often
// the low-confidence warning fires on lids within 3 px of the annotation and on
// lids off by more than 6 px). Then per
// annotated point the same figures, and the lids split by whether the iris
// found is right: the graders put points 2 and 4 where the upper margin
// crosses the limbus, so an iris circle passing within 0.1 R of both is right
// (a low lid hides the limbus's top, so this is the iris's own check); and
// how the eyes were found (PhotoMeasurement::eye_source), with the photos
// whose iris is right for each; and the lower lid split by whether the
// graders' three lower points can lie on one lid curve (LowerPointsFormAV); and, on the eyes
// whose iris is right, how far the upper lid's limbus crossings found lie from the graders'
// points 2 and 4, as elevations on the iris circle (also split by the graders' elevation;
// with LIDCAL_BENCH_POINTS one line per crossing). The photo is measured
// as `lidcal measure --image` does (MeasurePhoto, eyes found automatically), and again with
// --margin lash.
//
// Environment: LIDCAL_BENCH_OVERLAY=DIR writes an overlay per photo;
// LIDCAL_BENCH_POINTS prints every point's error on stderr; LIDCAL_BENCH_QUALITY
// prints every measured lid's error with its quality figures (LidQuality) on
// stderr; LIDCAL_BENCH_ONLY=N measures only the first N photos;
// LIDCAL_CLINICAL_SCALE=S (0.25-4) measures each photo resampled S times
// (bicubic up, area-averaged down), and LIDCAL_CLINICAL_ROLL=D (-30 to 30)
// turned D degrees about its centre (counter-clockwise as seen, bicubic, edges
// replicated), as a head rolled that way, and LIDCAL_CLINICAL_MIRROR=1 mirrored
// left to right first (a left eye then looks like a right one); what is
// measured is mapped back, so every figure is against the graders' points in
// the original photos' px. They tell whether the figures hold at another photo
// scale (S = 3: about 66 px/mm, a phone or DSLR macro's), under head roll, and
// when only the photo's orientation changes (a method that does not depend on
// it gives the same figures mirrored; the difference is the part of a change
// in the figures that chance alone can make).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <tuple>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "confidence_table.h"
#include "lid_quality.h"
#include "lidcal/core/image_io.h"
#include "lidcal/measure/measure.h"
#include "polyline.h"
#include "reason_kind.h"

using namespace lidcal;
namespace fs = std::filesystem;
using lidcal::bench::YAt;

namespace {

struct Annotated {
  std::string file;
  std::array<cv::Point2d, 9> part;  // [1..8]
};

std::vector<Annotated> ReadImglab(const fs::path& xml) {
  std::ifstream in(xml);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::vector<Annotated> out;
  const std::regex image_re("<image file='([^']+)'>([\\s\\S]*?)</image>");
  const std::regex part_re("<part name='(\\d+)' x='(-?\\d+)' y='(-?\\d+)'/>");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), image_re);
       it != std::sregex_iterator(); ++it) {
    Annotated a;
    a.file = (*it)[1];
    const std::string body = (*it)[2];
    int n = 0;
    for (auto p = std::sregex_iterator(body.begin(), body.end(), part_re);
         p != std::sregex_iterator(); ++p) {
      const int k = std::stoi((*p)[1]);
      if (k < 1 || k > 8) continue;
      // imglab coordinates are pixel indices: centre of the top-left pixel at 0.
      a.part[static_cast<size_t>(k)] = cv::Point2d(std::stod((*p)[2]), std::stod((*p)[3]));
      ++n;
    }
    if (n == 8) out.push_back(a);
  }
  return out;
}

double Q(std::vector<double> v, double f) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(f * static_cast<double>(v.size())))];
}

struct LidRecord {
  size_t lid;
  bool found;
  double confidence;
  std::vector<double> err;  // signed, px (measured − annotated, y down), points measured
  int points = 3;
};

struct Run {
  std::string name;
  std::array<std::vector<double>, 2> abs_px, signed_px;
  std::array<int, 2> points{0, 0}, measured{0, 0};
  std::map<std::string, int> reasons;
  std::vector<LidRecord> lids;
  int photos = 0, photos_failed = 0;
  // The close-ups measured turned by their canthal line (MeasureSession), the
  // turn in the measured photo, degrees.
  std::vector<double> turned_deg;
  std::array<std::vector<double>, 9> point_abs_px;                // [2..4, 6..8]
  std::array<int, 2> iris_photos{0, 0};                           // [0] iris right, [1] wrong
  std::array<std::array<std::vector<double>, 2>, 2> iris_abs_px;  // [iris][lid]
  std::array<std::array<int, 2>, 2> iris_points{};                // [iris][lid]
  std::map<std::string, std::array<int, 2>> by_source;            // eye_source: photos, iris right
  std::array<int, 2> v_photos{0, 0};                              // [0] one lid curve, [1] V
  std::array<std::vector<double>, 2> v_lower_abs_px;              // lower lid, by the same split
  std::array<int, 2> v_points{0, 0};
  // The upper lid's limbus crossings on eyes whose iris is right: the
  // elevation found minus the graders' (points 2 and 4), degrees; not found.
  std::vector<double> crossing_deg;
  std::vector<double> crossing_graded_deg;  // the graders' elevation of each
  int crossings_missing = 0;
  // The fissure's ends on eyes whose iris is right and whose lids were both
  // found, against the graders' points 1 and 5 ([0] image left, [1] right):
  // the distance, px, and how far the end found lies outward of the graders'
  // (negative: inward, a fissure cut short), iris radii.
  std::array<std::vector<double>, 2> canthus_px, canthus_out_r;
};

// Two annotated points, image left first.
std::array<cv::Point2d, 2> ImageLeftFirst(cv::Point2d p, cv::Point2d q) {
  return p.x < q.x ? std::array<cv::Point2d, 2>{p, q} : std::array<cv::Point2d, 2>{q, p};
}

// The elevation of p on the circle about c, degrees above its centre's row.
double ElevationDeg(cv::Point2d p, cv::Point2d c) {
  const double d = cv::norm(p - c);
  return d > 0 ? std::asin(std::clamp((c.y - p.y) / d, -1.0, 1.0)) * 180 / CV_PI : 0;
}

// Whether the graders' three lower points form a V that no lid passes
// through: point 7 lies below the chord from 6 to 8 by over half of that
// chord's half-width (a lid's arc over ±0.5 iris radii bends about a tenth
// of it). Seen where sclera shows below the iris: points 6 and 8 then sit on
// the limbus, 7 on the lid.
bool LowerPointsFormAV(const Annotated& a) {
  const double half = 0.5 * std::abs(a.part[8].x - a.part[6].x);
  const double sag = a.part[7].y - 0.5 * (a.part[6].y + a.part[8].y);
  return half > 0 && sag > 0.5 * half;
}

void Print(const Run& r) {
  std::printf("\n### %s (%d photos, %d with no eye measured)\n\n", r.name.c_str(), r.photos,
              r.photos_failed);
  std::printf("| lid | points measured | median abs px | 90th px | signed median px |\n");
  std::printf("|---|---|---|---|---|\n");
  std::vector<double> all;
  int pts = 0, meas = 0;
  for (size_t l = 0; l < 2; ++l) {
    std::printf("| %s | %d/%d (%.1f %%) | %.2f | %.2f | %+.2f |\n", l == 0 ? "upper" : "lower",
                r.measured[l], r.points[l], 100.0 * r.measured[l] / std::max(1, r.points[l]),
                Q(r.abs_px[l], 0.5), Q(r.abs_px[l], 0.9), Q(r.signed_px[l], 0.5));
    all.insert(all.end(), r.abs_px[l].begin(), r.abs_px[l].end());
    pts += r.points[l];
    meas += r.measured[l];
  }
  const double share = 100.0 * meas / std::max(1, pts), median = Q(all, 0.5), p90 = Q(all, 0.9);
  std::printf("| both | %d/%d (%.1f %%) | %.2f | %.2f | |\n", meas, pts, share, median, p90);
  const auto verdict = [](bool ok) { return ok ? "meets" : "misses"; };
  std::printf(
      "\nbars: points measured %.1f %% (>= 95 %%: %s); median %.2f px (<= 2.5 px: %s; goal 1.5 "
      "px); 90th %.2f px (<= 6 px: %s)\n",
      share, verdict(share >= 95), median, verdict(median <= 2.5), p90, verdict(p90 <= 6));
  {
    std::vector<double> turn;
    for (double d : r.turned_deg) turn.push_back(std::abs(d));
    std::printf(
        "\nmeasured turned by their canthal line (a close-up tilted past an upright eye's canthal "
        "tilt): %zu of %d photos, median %.1f deg\n",
        turn.size(), r.photos, turn.empty() ? 0.0 : Q(turn, 0.5));
  }
  if (!r.reasons.empty()) {
    std::printf("\n| lids not measured: reason | count |\n|---|---|\n");
    std::vector<std::pair<int, std::string>> by;
    for (const auto& [k, n] : r.reasons) by.emplace_back(-n, k);
    std::sort(by.begin(), by.end());
    for (const auto& [n, k] : by) std::printf("| %s | %d |\n", k.c_str(), -n);
  }
  // Confidence: a lid's error is the median |error| of its measured points.
  bench::ConfidenceTally confidence;
  for (const LidRecord& l : r.lids) {
    if (!l.found || l.err.empty()) continue;
    std::vector<double> a;
    for (double e : l.err) a.push_back(std::abs(e));
    confidence.Add(l.confidence, Q(a, 0.5));
  }
  std::printf(
      "\n| point | measured | median abs px | 90th px | within 3 px |\n|---|---|---|---|---|\n");
  for (size_t p : {2, 3, 4, 6, 7, 8}) {
    const std::vector<double>& v = r.point_abs_px[p];
    const auto within = std::count_if(v.begin(), v.end(), [](double e) { return e <= 3; });
    std::printf(
        "| %zu (%s) | %zu/%d | %.2f | %.2f | %.0f %% |\n", p,
        p == 3   ? "upper, middle"
        : p < 5  ? "upper, at the limbus"
        : p == 7 ? "lower, middle"
                 : "lower, side",
        v.size(), r.photos, Q(v, 0.5), Q(v, 0.9),
        100.0 * static_cast<double>(within) / static_cast<double>(std::max<size_t>(1, v.size())));
  }
  std::printf(
      "\n| iris found | photos | upper: measured, median / 90th px | lower: measured, median / "
      "90th px |\n|---|---|---|---|\n");
  for (size_t i = 0; i < 2; ++i) {
    std::printf("| %s | %d |", i == 0 ? "right (points 2 and 4 within 0.1 R of it)" : "wrong",
                r.iris_photos[i]);
    for (size_t l = 0; l < 2; ++l)
      std::printf(" %zu/%d, %.2f / %.2f |", r.iris_abs_px[i][l].size(), r.iris_points[i][l],
                  Q(r.iris_abs_px[i][l], 0.5), Q(r.iris_abs_px[i][l], 0.9));
    std::printf("\n");
  }
  std::printf(
      "\n| graders' lower points | photos | lower: measured, median / 90th px |\n|---|---|---|\n");
  for (size_t v = 0; v < 2; ++v)
    std::printf("| %s | %d | %zu/%d, %.2f / %.2f |\n",
                v == 0 ? "on one lid curve" : "a V: 6 and 8 on the limbus, 7 on the lid below",
                r.v_photos[v], r.v_lower_abs_px[v].size(), r.v_points[v],
                Q(r.v_lower_abs_px[v], 0.5), Q(r.v_lower_abs_px[v], 0.9));
  std::vector<double> crossing_abs;
  for (double e : r.crossing_deg) crossing_abs.push_back(std::abs(e));
  std::printf(
      "\n| upper lid's limbus crossings (iris right) | found | not found | elevation - graders' "
      "(points 2, 4): signed median, median abs / 90th deg | over 15 deg |\n|---|---|---|---|---|\n"
      "| | %zu | %d | %+.1f, %.1f / %.1f | %zu |\n",
      r.crossing_deg.size(), r.crossings_missing, Q(r.crossing_deg, 0.5), Q(crossing_abs, 0.5),
      Q(crossing_abs, 0.9),
      static_cast<size_t>(std::count_if(crossing_abs.begin(), crossing_abs.end(),
                                        [](double e) { return e > 15; })));
  // The same by the graders' elevation: a lid that crosses higher meets the
  // circle at a shallower angle, so the ring outside the circle, which the
  // crossing is read on, meets it lower.
  std::printf(
      "\n| graders' elevation, deg | crossings | elevation - graders': signed median, median abs "
      "deg |\n|---|---|---|\n");
  for (const auto& [label, lo, hi] : {std::tuple{"under 20", -90.0, 20.0},
                                      {"20 to 35", 20.0, 35.0},
                                      {"35 or more", 35.0, 90.0}}) {
    std::vector<double> e, e_abs;
    for (size_t i = 0; i < r.crossing_deg.size(); ++i) {
      if (r.crossing_graded_deg[i] < lo || r.crossing_graded_deg[i] >= hi) continue;
      e.push_back(r.crossing_deg[i]);
      e_abs.push_back(std::abs(r.crossing_deg[i]));
    }
    std::printf("| %s | %zu | %+.1f, %.1f |\n", label, e.size(), Q(e, 0.5), Q(e_abs, 0.5));
  }
  std::printf(
      "\n| fissure end (iris right, both lids found) | eyes | distance from the graders' point: "
      "median / 90th px | outward of it: signed median R | over 0.25 R inward | over 0.25 R "
      "outward |\n|---|---|---|---|---|---|\n");
  for (size_t side = 0; side < 2; ++side) {
    const std::vector<double>& out = r.canthus_out_r[side];
    std::printf("| image %s | %zu | %.1f / %.1f | %+.2f | %zu | %zu |\n",
                side == 0 ? "left" : "right", out.size(), Q(r.canthus_px[side], 0.5),
                Q(r.canthus_px[side], 0.9), Q(out, 0.5),
                static_cast<size_t>(
                    std::count_if(out.begin(), out.end(), [](double v) { return v < -0.25; })),
                static_cast<size_t>(
                    std::count_if(out.begin(), out.end(), [](double v) { return v > 0.25; })));
  }
  std::printf("\n| eyes found by | photos | iris right |\n|---|---|---|\n");
  for (const auto& [source, n] : r.by_source)
    std::printf("| %s | %d | %d |\n", source.c_str(), n[0], n[1]);
  confidence.Print("");
  std::fflush(stdout);
}

// A photo resampled `scale` times and turned `roll_deg` about its centre, and
// the way back for what is measured in it.
struct Resampled {
  cv::Mat grey;
  double scale;
  cv::Matx23d turn, back;  // about the resampled photo's centre, and its inverse

  bool mirrored;

  Resampled(const cv::Mat& original, double s, double roll_deg, bool mirror)
      : scale(s), mirrored(mirror) {
    grey = original;
    if (scale != 1)
      cv::resize(original, grey, cv::Size(), scale, scale,
                 scale > 1 ? cv::INTER_CUBIC : cv::INTER_AREA);
    turn = cv::getRotationMatrix2D(cv::Point2f(0.5f * static_cast<float>(grey.cols - 1),
                                               0.5f * static_cast<float>(grey.rows - 1)),
                                   roll_deg, 1.0);
    if (mirror) {  // x -> (cols - 1) - x, then the turn
      const double w = grey.cols - 1;
      turn = cv::Matx23d(-turn(0, 0), turn(0, 1), turn(0, 0) * w + turn(0, 2), -turn(1, 0),
                         turn(1, 1), turn(1, 0) * w + turn(1, 2));
    }
    cv::invertAffineTransform(turn, back);
    if (roll_deg != 0 || mirror)
      cv::warpAffine(grey.clone(), grey, turn, grey.size(), cv::INTER_CUBIC, cv::BORDER_REPLICATE);
  }
  static cv::Point2d Apply(const cv::Matx23d& a, const cv::Point2d& p) {
    const cv::Vec2d q = a * cv::Vec3d(p.x, p.y, 1);
    return {q[0], q[1]};
  }
  cv::Point2d Forward(const cv::Point2d& p) const {
    return Apply(turn, (p + cv::Point2d(0.5, 0.5)) * scale - cv::Point2d(0.5, 0.5));
  }
  cv::Point2d Back(const cv::Point2d& p) const {
    return (Apply(back, p) + cv::Point2d(0.5, 0.5)) / scale - cv::Point2d(0.5, 0.5);
  }
  // The eyes' geometry the bench reads, in the original photo.
  measure::PhotoMeasurement Back(measure::PhotoMeasurement m) const {
    for (measure::EyeMeasurement& e : m.eyes) {
      e.iris.center_px = Back(e.iris.center_px);
      e.iris.pupil_center_px = Back(e.iris.pupil_center_px);
      e.iris.radius_px /= scale;
      for (measure::LidMargin* lm : {&e.lids.upper, &e.lids.lower}) {
        for (cv::Point2d& p : lm->contour_px) p = Back(p);
        lm->tip_px = Back(lm->tip_px);
        lm->pupil_line_px = Back(lm->pupil_line_px);
      }
      for (cv::Point2d& p : e.lids.canthus_px) p = Back(p);
      for (cv::Point2d& p : e.lids.limbus_crossing_px) p = Back(p);
      if (!mirrored) continue;
      // Image left and right swap places in a mirrored photo.
      for (measure::LidMargin* lm : {&e.lids.upper, &e.lids.lower})
        std::reverse(lm->contour_px.begin(), lm->contour_px.end());
      std::swap(e.lids.canthus_px[0], e.lids.canthus_px[1]);
      std::swap(e.lids.limbus_crossing_px[0], e.lids.limbus_crossing_px[1]);
      std::swap(e.lids.crossing_found[0], e.lids.crossing_found[1]);
    }
    return m;
  }
};

}  // namespace

int main(int argc, char** argv) {
  const char* env = std::getenv("LIDCAL_CLINICAL_DIR");
  const fs::path dir = argc > 1 ? fs::path(argv[1]) : env ? fs::path(env) : fs::path();
  fs::path xml;
  if (!dir.empty() && fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() != ".xml") continue;
      if (xml.empty() || fs::file_size(e.path()) > fs::file_size(xml)) xml = e.path();
    }
  }
  if (xml.empty()) {
    std::printf(
        "skipped: no clinical eye photos (give their folder, with its imglab XML, as the first "
        "argument or in LIDCAL_CLINICAL_DIR; they are not part of the repository)\n");
    return 0;
  }
  const auto number = [](const char* name, double lo, double hi, double* out) {
    const char* text = std::getenv(name);
    if (!text) return true;
    char* end = nullptr;
    *out = std::strtod(text, &end);
    if (end != text && *end == '\0' && *out >= lo && *out <= hi) return true;
    std::fprintf(stderr, "%s: '%s' is not a number in [%g, %g]\n", name, text, lo, hi);
    return false;
  };
  double scale = 1, roll_deg = 0;
  double mirror = 0;
  if (!number("LIDCAL_CLINICAL_SCALE", 0.25, 4, &scale) ||
      !number("LIDCAL_CLINICAL_ROLL", -30, 30, &roll_deg) ||
      !number("LIDCAL_CLINICAL_MIRROR", 0, 1, &mirror))
    return 2;
  std::vector<Annotated> photos = ReadImglab(xml);
  if (const char* only = std::getenv("LIDCAL_BENCH_ONLY"))
    photos.resize(std::min(photos.size(), static_cast<size_t>(std::atoi(only))));
  std::printf("clinical eye photos: %zu annotated in %s\n", photos.size(),
              xml.filename().string().c_str());
  if (scale != 1 || roll_deg != 0 || mirror != 0)
    std::printf(
        "photos resampled x%.2f (about %.0f px/mm), turned %+.1f deg%s; measured in them, mapped "
        "back to the original photos' px\n",
        scale, 22 * scale, roll_deg, mirror != 0 ? " and mirrored left to right" : "");
  const char* overlay = std::getenv("LIDCAL_BENCH_OVERLAY");
  const bool points = std::getenv("LIDCAL_BENCH_POINTS") != nullptr;
  const bool quality = std::getenv("LIDCAL_BENCH_QUALITY") != nullptr;

  measure::MeasureOptions globe;
  globe.finder.locator = "own";
  measure::MeasureOptions lash = globe;
  lash.lids.margin = "lash";
  std::vector<Run> runs(2);
  runs[0].name = "margin globe (default)";
  runs[1].name = "margin lash";
  for (const Annotated& a : photos) {
    const fs::path path = dir / a.file;
    if (!fs::exists(path)) continue;
    const Image image = LoadImage(path);
    const Resampled resampled(ToGrey(image), scale, roll_deg, mirror != 0);
    const cv::Point2d centre = 0.5 * (a.part[1] + a.part[5]);
    for (size_t k = 0; k < runs.size(); ++k) {
      Run& run = runs[k];
      // As lidcal measure --image measures a photo: a session of it alone.
      const measure::SessionMeasurement session = measure::MeasureSession(
          {{a.file, 0.0, "fit", resampled.grey}}, {}, nullptr, k == 1 ? lash : globe);
      const measure::PhotoMeasurement& raw = session.photos.front();
      if (session.head_roll_deg != 0) run.turned_deg.push_back(session.head_roll_deg);
      const measure::PhotoMeasurement m = resampled.Back(raw);
      ++run.photos;
      // The eye measured nearest the annotated one.
      const measure::EyeMeasurement* eye = nullptr;
      for (size_t e = 0; e < 2; ++e) {
        const measure::EyeMeasurement& c = m.eyes[e];
        if (!c.found) continue;
        if (!eye || cv::norm(c.iris.center_px - centre) < cv::norm(eye->iris.center_px - centre))
          eye = &c;
      }
      if (!eye) ++run.photos_failed;
      // Whether the iris found is right (see the top).
      size_t iris_wrong = 1;
      double q = NAN;
      if (eye) {
        q = 0;
        for (size_t p : {2, 4})
          q = std::max(q,
                       std::abs(cv::norm(a.part[p] - eye->iris.center_px) - eye->iris.radius_px) /
                           eye->iris.radius_px);
        iris_wrong = q < 0.1 ? 0 : 1;
        ++run.iris_photos[iris_wrong];
      }
      if (eye && iris_wrong == 0) {
        // Points 2 and 4, image left then right, against the crossings found.
        const std::array<cv::Point2d, 2> graded = ImageLeftFirst(a.part[2], a.part[4]);
        for (size_t side = 0; side < 2; ++side) {
          if (!eye->lids.crossing_found[side]) {
            ++run.crossings_missing;
            continue;
          }
          const double found_deg =
              ElevationDeg(eye->lids.limbus_crossing_px[side], eye->iris.center_px);
          const double graded_deg = ElevationDeg(graded[side], eye->iris.center_px);
          run.crossing_deg.push_back(found_deg - graded_deg);
          run.crossing_graded_deg.push_back(graded_deg);
          if (points)
            std::fprintf(stderr, "%s %s crossing %s: %+.1f deg (found %.1f, graders' %.1f)\n",
                         a.file.c_str(), run.name.c_str(), side == 0 ? "image left" : "image right",
                         found_deg - graded_deg, found_deg, graded_deg);
        }
      }
      if (eye && iris_wrong == 0 && eye->lids.upper.found && eye->lids.lower.found) {
        const std::array<cv::Point2d, 2> graded = ImageLeftFirst(a.part[1], a.part[5]);
        for (size_t side = 0; side < 2; ++side) {
          const cv::Point2d found = eye->lids.canthus_px[side];
          run.canthus_px[side].push_back(cv::norm(found - graded[side]));
          const double outward = side == 0 ? graded[side].x - found.x : found.x - graded[side].x;
          run.canthus_out_r[side].push_back(outward / eye->iris.radius_px);
        }
      }
      const size_t v_shape = LowerPointsFormAV(a) ? 1 : 0;
      ++run.v_photos[v_shape];
      std::array<int, 2>& source = run.by_source[bench::ReasonKind(m.eye_source, 110)];
      ++source[0];
      if (eye && iris_wrong == 0) ++source[1];
      for (size_t l = 0; l < 2; ++l) {
        LidRecord rec{l, false, 0, {}, 3};
        const measure::LidMargin* lm =
            eye ? (l == 0 ? &eye->lids.upper : &eye->lids.lower) : nullptr;
        std::string reason;
        if (!eye) {
          reason = m.eyes[0].reason == m.eyes[1].reason
                       ? m.eyes[0].reason
                       : "right: " + m.eyes[0].reason + "; left: " + m.eyes[1].reason;
        } else if (!lm->found) {
          reason = lm->reason;
        }
        if (!reason.empty()) run.reasons[bench::ReasonKind(reason, 110)]++;
        rec.found = lm && lm->found;
        rec.confidence = rec.found ? lm->confidence : 0;
        for (size_t p = l == 0 ? 2 : 6; p < (l == 0 ? 5u : 9u); ++p) {
          run.points[l]++;
          if (l == 1) run.v_points[v_shape]++;
          if (eye) run.iris_points[iris_wrong][l]++;
          std::optional<double> y;
          if (rec.found) y = YAt(lm->contour_px, a.part[p].x);
          if (!y) {
            if (rec.found) {
              run.reasons["point beyond the contour"]++;
              if (points && !lm->contour_px.empty())
                std::fprintf(
                    stderr,
                    "%s %s %s point %zu: beyond the contour (x %.0f; contour x %.0f to %.0f)\n",
                    a.file.c_str(), run.name.c_str(), l == 0 ? "upper" : "lower", p, a.part[p].x,
                    lm->contour_px.front().x, lm->contour_px.back().x);
            }
            continue;
          }
          const double err = *y - a.part[p].y;
          run.measured[l]++;
          run.abs_px[l].push_back(std::abs(err));
          run.point_abs_px[p].push_back(std::abs(err));
          run.iris_abs_px[iris_wrong][l].push_back(std::abs(err));
          if (l == 1) run.v_lower_abs_px[v_shape].push_back(std::abs(err));
          run.signed_px[l].push_back(err);
          rec.err.push_back(err);
          if (points)
            std::fprintf(stderr,
                         "%s %s %s point %zu: %+.1f px (confidence %.2f) iris radius %.1f px, "
                         "off the limbus points by %.2f R, iris centre %.1f %.1f\n",
                         a.file.c_str(), run.name.c_str(), l == 0 ? "upper" : "lower", p, err,
                         rec.confidence, eye->iris.radius_px, q, eye->iris.center_px.x,
                         eye->iris.center_px.y);
        }
        if (quality && rec.found && !rec.err.empty()) {
          std::vector<double> abs_err;
          for (double e : rec.err) abs_err.push_back(std::abs(e));
          // The fissure's ends found and the graders' (points 1 and 5), in iris
          // radii beside the iris centre (image left negative).
          const double xc = eye->iris.center_px.x, rr = eye->iris.radius_px;
          const double found_l = eye->lids.canthus_px[0].x, found_r = eye->lids.canthus_px[1].x;
          const std::array<cv::Point2d, 2> ends = ImageLeftFirst(a.part[1], a.part[5]);
          const double graded_l = ends[0].x, graded_r = ends[1].x;
          std::fprintf(stderr,
                       "quality clinical %s %s %s median_abs_px %.2f points %zu %s canthi_r %.2f "
                       "%.2f graded_canthi_r %.2f %.2f upper_band_r %.3f\n",
                       a.file.c_str(), k == 1 ? "lash" : "globe", l == 0 ? "upper" : "lower",
                       Q(abs_err, 0.5), abs_err.size(),
                       bench::QualityLine(*lm, eye->iris.radius_px).c_str(), (found_l - xc) / rr,
                       (found_r - xc) / rr, (graded_l - xc) / rr, (graded_r - xc) / rr,
                       eye->lids.upper_band_px / rr);
        }
        run.lids.push_back(rec);
      }
      if (overlay && k == 0) {
        // Drawn on the photo measured, resampled or turned with the graders'
        // points moved with it.
        cv::Mat shown = image.bgr;
        if (scale != 1 || roll_deg != 0) cv::cvtColor(resampled.grey, shown, cv::COLOR_GRAY2BGR);
        cv::Mat out = measure::DrawMeasurement(shown, raw);
        for (size_t p = 1; p <= 8; ++p)
          cv::circle(out, cv::Point(resampled.Forward(a.part[p])), 4, {255, 255, 255}, -1,
                     cv::LINE_AA);
        cv::imwrite((fs::path(overlay) / (fs::path(a.file).stem().string() + ".png")).string(),
                    out);
      }
    }
  }
  for (const Run& r : runs) Print(r);
  return 0;
}
