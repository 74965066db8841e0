// The renderer's ground truth checked against its own pixels and against
// independent detectors (OpenCV's findChessboardCornersSB, the AprilTag 3 library).
#include "lidcal/render/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

#include "face.h"
#include "lidcal/core/image_io.h"
#include "raster.h"
#include "test_util.h"

namespace lidcal::render {
namespace {

cv::Mat DecodeGrey(const RenderedSession& s, const std::string& name) {
  for (const RenderedFile& f : s.images) {
    if (f.name == name) return ToGrey(DecodeImage(f.bytes, name));
  }
  ADD_FAILURE() << "no image " << name;
  return {};
}

cv::Point2d Pt(const OrderedJson& j) { return {j[0].get<double>(), j[1].get<double>()}; }

TEST(Render, DeterministicForASeed) {
  SessionSpec spec;
  spec.camera.px_per_mm = 5;
  spec.seed = 7;
  const RenderedSession a = RenderSession(spec), b = RenderSession(spec);
  ASSERT_EQ(a.images.size(), 6u);
  for (size_t i = 0; i < a.images.size(); ++i) {
    EXPECT_EQ(a.images[i].bytes, b.images[i].bytes) << a.images[i].name;
  }
  EXPECT_EQ(DumpJson(a.truth), DumpJson(b.truth));
  EXPECT_EQ(DumpJson(a.manifest), DumpJson(b.manifest));
  spec.seed = 8;
  EXPECT_NE(RenderSession(spec).images[1].bytes, a.images[1].bytes);
}

TEST(Render, CheckerboardCornersAgreeWithFindChessboardCornersSB) {
  SessionSpec spec;  // default: 9 x 6 checkerboard, 4 mm squares, 14 px/mm, JPEG 92
  spec.seed = 3;
  const RenderedSession s = RenderSession(spec);
  const cv::Mat grey = DecodeGrey(s, "board.jpg");
  std::vector<cv::Point2f> found;
  ASSERT_TRUE(cv::findChessboardCornersSB(grey, cv::Size(9, 6), found,
                                          cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY));
  const OrderedJson& truth = s.truth["board"]["corners_px"];
  ASSERT_EQ(found.size(), truth.size());
  double worst = 0, sum2 = 0;
  for (const cv::Point2f& f : found) {
    double best = 1e9;
    for (const OrderedJson& t : truth) best = std::min(best, cv::norm(cv::Point2d(f) - Pt(t)));
    worst = std::max(worst, best);
    sum2 += best * best;
  }
  std::printf("checkerboard: %zu corners, RMS %.4f px, max %.4f px\n", found.size(),
              std::sqrt(sum2 / static_cast<double>(found.size())), worst);
  EXPECT_LT(worst, 0.1);
}

TEST(Render, AprilTagGridIsDetectedWhereTheTruthSaysWithTheLibraryHalfPixelOffset) {
  SessionSpec spec;
  spec.board.type = BoardSpec::Type::kAprilTagGrid;
  spec.board.apriltag_grid = {"tag36h11", 6, 4, 5.0, 1.5, 0};
  spec.seed = 4;
  const RenderedSession s = RenderSession(spec);
  cv::Mat grey = DecodeGrey(s, "board.jpg");
  std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> fam(tag36h11_create(),
                                                                       tag36h11_destroy);
  std::unique_ptr<apriltag_detector_t, void (*)(apriltag_detector_t*)> det(
      apriltag_detector_create(), apriltag_detector_destroy);
  apriltag_detector_add_family(det.get(), fam.get());
  det->quad_decimate = 1;
  det->nthreads = 1;
  image_u8_t im = {grey.cols, grey.rows, static_cast<int32_t>(grey.step), grey.data};
  std::unique_ptr<zarray_t, void (*)(zarray_t*)> detections(
      apriltag_detector_detect(det.get(), &im), apriltag_detections_destroy);
  const OrderedJson& tags = s.truth["board"]["tags"];
  ASSERT_EQ(zarray_size(detections.get()), static_cast<int>(tags.size()));
  // AprilTag's corners run counter-clockwise in the tag frame starting at its
  // (-1, 1) corner, i.e. bottom-left, bottom-right, top-right, top-left as drawn:
  // truth order (TL, TR, BR, BL) is index 3, 2, 1, 0 of the detection.
  cv::Point2d offset_sum(0, 0);
  std::vector<cv::Point2d> errors;
  for (int i = 0; i < zarray_size(detections.get()); ++i) {
    apriltag_detection_t* d;
    zarray_get(detections.get(), i, &d);
    const OrderedJson& t = tags[static_cast<size_t>(d->id)];
    ASSERT_EQ(t["id"].get<int>(), d->id);
    for (int k = 0; k < 4; ++k) {
      const cv::Point2d e = cv::Point2d(d->p[3 - k][0], d->p[3 - k][1]) - Pt(t["corners_px"][k]);
      offset_sum += e;
      errors.push_back(e);
    }
  }
  const cv::Point2d offset = offset_sum / static_cast<double>(errors.size());
  double sum2 = 0, worst = 0;
  for (const cv::Point2d& e : errors) {
    const double r = cv::norm(e - offset);
    sum2 += r * r;
    worst = std::max(worst, r);
  }
  std::printf(
      "apriltag: %zu corners, mean offset (%.3f, %.3f) px, RMS about it %.3f px, max %.3f px\n",
      errors.size(), offset.x, offset.y, std::sqrt(sum2 / static_cast<double>(errors.size())),
      worst);
  // DESIGN.md: AprilTag 3 reports corners half a pixel off OpenCV's convention.
  EXPECT_NEAR(offset.x, 0.5, 0.1);
  EXPECT_NEAR(offset.y, 0.5, 0.1);
  EXPECT_LT(std::sqrt(sum2 / static_cast<double>(errors.size())), 0.3);
}

// Column `x` of a globe-mask raster: where the lid edge crosses, from the
// summed coverage of rows [y0, y1] (exact for a straight edge at any slope).
double EdgeFromCoverage(const cv::Mat& mask, int x, int y0, int y1, bool globe_below) {
  double sum = 0;
  for (int y = y0; y <= y1; ++y) sum += mask.at<cv::Vec3f>(y, x)[0];
  return globe_below ? (y1 + 0.5) - sum : (y0 - 0.5) + sum;
}

// The lid margins of truth.json against the globe's edge in the raster (mask
// mode), at the tips and across each lid.
void ExpectMarginTruthMatchesTheRaster(const SessionSpec& spec) {
  const RenderedSession s = RenderSession(spec);
  const SubjectShape subject = MakeSubject(spec.seed, spec.face);
  const Camera camera = MakeCamera(spec.camera);
  double worst = 0, sum_err = 0, sum_err2 = 0;
  int checked = 0;
  for (const OrderedJson& img : s.truth["images"]) {
    FacePose pose;
    pose.gaze_deg = img["gaze_deg"].get<double>();
    pose.head_shift_mm =
        cv::Vec2d(img["head_shift_mm"][0].get<double>(), img["head_shift_mm"][1].get<double>());
    FaceScene scene(subject, spec.face, pose, spec.seed);
    scene.SetMaskMode(true);
    const cv::Mat mask = Rasterize(scene, camera, spec.supersamples);
    for (size_t e = 0; e < 2; ++e) {
      const Side side = static_cast<Side>(e);
      const OrderedJson& eye = img["eyes"][e == 0 ? "right" : "left"];
      for (size_t l = 0; l < 2; ++l) {
        const Lid lid = static_cast<Lid>(l);
        const bool globe_below = lid == Lid::kUpper;
        const auto px_at = [&](double t) {
          return Apply(camera.px_from_plane, scene.PlaneFromFace(scene.MarginPoint(side, lid, t)));
        };
        // The exact margin at column x, by bisection: its point and slope.
        const bool increasing = px_at(1)[0] > px_at(0)[0];
        const auto margin_at = [&](double x, double* slope) {
          double lo = 0, hi = 1;
          for (int it = 0; it < 80; ++it) {
            const double mid = (lo + hi) / 2;
            ((px_at(mid)[0] < x) == increasing ? lo : hi) = mid;
          }
          *slope = std::abs((px_at(hi + 1e-4)[1] - px_at(lo - 1e-4)[1]) /
                            (px_at(hi + 1e-4)[0] - px_at(lo - 1e-4)[0]));
          return px_at((lo + hi) / 2);
        };
        // The tip from truth.json lies on the margin; at its column (rolled, the
        // margin slopes there) the raster's edge is the truth's.
        const cv::Point2d tip = Pt(eye[l == 0 ? "upper" : "lower"]["tip_px"]);
        const int tx = static_cast<int>(std::lround(tip.x));
        double tip_slope = 0;
        EXPECT_LT(std::abs(margin_at(tip.x, &tip_slope)[1] - tip.y), 1e-3);
        const cv::Vec2d at_tip = margin_at(tx, &tip_slope);
        const int ty = static_cast<int>(std::lround(at_tip[1]));
        const double err_tip = EdgeFromCoverage(mask, tx, ty - 6, ty + 6, globe_below) - at_tip[1];
        worst = std::max(worst, std::abs(err_tip));
        sum_err += err_tip;
        sum_err2 += err_tip * err_tip;
        if (std::abs(err_tip) > 0.05) {
          std::printf("  tip %s %s gaze %g: truth (%.3f, %.3f), raster edge off by %.4f px\n",
                      e == 0 ? "right" : "left", l == 0 ? "upper" : "lower", pose.gaze_deg, tip.x,
                      tip.y, err_tip);
        }
        ++checked;
        // Columns across the lid.
        for (double frac = 0.15; frac <= 0.851; frac += 0.1) {
          const int x =
              static_cast<int>(std::lround(px_at(0)[0] + frac * (px_at(1)[0] - px_at(0)[0])));
          double slope = 0;
          const cv::Vec2d m = margin_at(x, &slope);
          if (slope > 1.0) continue;
          // Not where the other lid lies within the coverage's window (an
          // epicanthic fold closes the fissure's medial end).
          const auto other_at = [&](double t) {
            return Apply(camera.px_from_plane,
                         scene.PlaneFromFace(scene.MarginPoint(
                             side, lid == Lid::kUpper ? Lid::kLower : Lid::kUpper, t)));
          };
          double lo = 0, hi = 1;
          for (int it = 0; it < 60; ++it) {
            const double mid = (lo + hi) / 2;
            ((other_at(mid)[0] < x) == increasing ? lo : hi) = mid;
          }
          if (std::abs(other_at((lo + hi) / 2)[1] - m[1]) < 8) continue;
          const int y = static_cast<int>(std::lround(m[1]));
          const double err = EdgeFromCoverage(mask, x, y - 7, y + 7, globe_below) - m[1];
          worst = std::max(worst, std::abs(err));
          sum_err += err;
          sum_err2 += err * err;
          ++checked;
        }
      }
    }
  }
  const double mean = sum_err / checked, rms = std::sqrt(sum_err2 / checked);
  std::printf(
      "lid margins: %d columns, raster edge - truth: mean %+.4f px, RMS %.4f px, worst %.4f px\n",
      checked, mean, rms, worst);
  EXPECT_GT(checked, 100);
  // Per column the anti-aliasing quantises coverage (89 samples per edge pixel);
  // across columns the truth shows no bias.
  EXPECT_LT(worst, 0.05);
  EXPECT_LT(std::abs(mean), 0.005);
  EXPECT_LT(rms, 0.02);
}

TEST(Render, LidMarginTruthMatchesTheRasterToFiveHundredthsOfAPixel) {
  SessionSpec spec;
  spec.seed = 5;
  spec.head_motion_mm = 0.4;
  ExpectMarginTruthMatchesTheRaster(spec);
}

// Other eye shapes, side gaze and head roll move the geometry; the truth
// follows. (The tip is the extreme along the head's vertical, so a rolled lid's
// tip stays near its middle.)
TEST(Render, LidMarginTruthMatchesTheRasterForOtherEyesAndPoses) {
  for (const char* shape : {"wide", "narrow", "hooded", "ptotic"}) {
    SCOPED_TRACE(shape);
    SessionSpec spec;
    spec.seed = 12;
    spec.camera.px_per_mm = 8;
    spec.face.eye_shape = shape;
    spec.face.side_gaze_deg = 20;
    spec.camera.roll_deg = std::string(shape) == "narrow" ? -15 : 15;
    ExpectMarginTruthMatchesTheRaster(spec);
  }
  // An epicanthic fold: the truth's upper margin follows the fold's edge.
  SessionSpec fold;
  fold.seed = 12;
  fold.camera.px_per_mm = 8;
  fold.face.epicanthic_fold = 1;
  ExpectMarginTruthMatchesTheRaster(fold);
  // An arched upper lid (upper_lid_arch).
  SessionSpec arch;
  arch.seed = 12;
  arch.camera.px_per_mm = 8;
  arch.face.upper_lid_arch = 1;
  ExpectMarginTruthMatchesTheRaster(arch);
}

// One 0° photo of subject `seed` at `px_per_mm` (and the board).
SessionSpec OnePhotoSpec(std::uint64_t seed, double px_per_mm) {
  SessionSpec spec;
  spec.seed = seed;
  spec.camera.px_per_mm = px_per_mm;
  spec.fit_gaze_deg = {0};
  spec.validation_gaze_deg = {};
  return spec;
}

// How the truth's upper margin at 0° arches over the iris, as measured on
// clinical graders' points: `chord`, the height of its middle above the chord
// joining its crossings of the limbus, over the chord's half-length; `peak`,
// the height of its middle above the least-squares quadratic through its two
// canthi (the contour's ends) and its two crossings, in iris radii. NAN when
// it does not cross the limbus twice.
struct Arch {
  double chord = NAN, peak = NAN;
};
Arch UpperArch(const RenderedSession& s, const char* eye) {
  const OrderedJson& e = s.truth["images"][0]["eyes"][eye];
  const cv::Point2d c = Pt(e["pupil_px"]);
  const double r = e["iris_radius_px"].get<double>();
  std::vector<cv::Point2d> lid;
  for (const OrderedJson& p : e["upper"]["contour_px"]) lid.push_back(Pt(p));
  std::vector<cv::Point2d> cross;  // where the contour enters or leaves the circle
  for (size_t i = 1; i < lid.size(); ++i) {
    const double a = cv::norm(lid[i - 1] - c) - r, b = cv::norm(lid[i] - c) - r;
    if ((a < 0) != (b < 0)) cross.push_back(lid[i - 1] + a / (a - b) * (lid[i] - lid[i - 1]));
  }
  Arch out;
  if (cross.size() != 2) return out;
  const double xm = 0.5 * (cross[0].x + cross[1].x), chord = 0.5 * (cross[0].y + cross[1].y);
  for (size_t i = 1; i < lid.size(); ++i) {
    if ((lid[i - 1].x - xm) * (lid[i].x - xm) > 0) continue;
    const double y =
        lid[i - 1].y + (xm - lid[i - 1].x) / (lid[i].x - lid[i - 1].x) * (lid[i].y - lid[i - 1].y);
    out.chord = (chord - y) / (0.5 * std::abs(cross[1].x - cross[0].x));
    cv::Mat a(4, 3, CV_64F), b(4, 1, CV_64F), q;
    const cv::Point2d fit[4] = {lid.front(), cross[0], cross[1], lid.back()};
    for (int k = 0; k < 4; ++k) {
      const double u = fit[k].x - xm;
      a.at<double>(k, 0) = u * u;
      a.at<double>(k, 1) = u;
      a.at<double>(k, 2) = 1;
      b.at<double>(k) = fit[k].y;
    }
    cv::solve(a, b, q, cv::DECOMP_SVD);
    out.peak = (q.at<double>(2) - y) / r;
    break;
  }
  return out;
}

// The base upper lid is flatter over the iris than most real ones; at 1,
// upper_lid_arch draws the most peaked clinical lids (graders' points: a
// peak over the quadratic through the canthi and crossings of at most 0.25
// iris radii, its 99th percentile 0.18; a chord arch of 0.18-0.39 for the
// middle 90 %), and not beyond them.
TEST(Render, UpperLidArchSpansTheRealRange) {
  SessionSpec spec = OnePhotoSpec(12, 8);
  for (const char* eye : {"right", "left"}) {
    SCOPED_TRACE(eye);
    spec.face.upper_lid_arch = 0;
    const Arch flat = UpperArch(RenderSession(spec), eye);
    spec.face.upper_lid_arch = 1;
    const Arch arched = UpperArch(RenderSession(spec), eye);
    EXPECT_GT(flat.chord, 0.05);
    EXPECT_LT(flat.chord, 0.18);
    EXPECT_LT(flat.peak, 0.05);
    EXPECT_GT(arched.chord, 0.25);
    EXPECT_LT(arched.chord, 0.56);
    EXPECT_GT(arched.peak, 0.18);
    EXPECT_LT(arched.peak, 0.30);
  }
}

// The upper tips of truth.json against the strongest vertical gradient of the
// photo itself (noise-free PNG).
void ExpectUpperTipsOnTheVisibleEdge(SessionSpec spec) {
  spec.effects.read_noise = 0;
  spec.effects.shot_noise = 0;
  spec.effects.jpeg_quality = 0;  // PNG
  const RenderedSession s = RenderSession(spec);
  double worst_upper = 0;
  int n = 0;
  for (const OrderedJson& img : s.truth["images"]) {
    const cv::Mat grey = DecodeGrey(s, img["file"].get<std::string>());
    cv::Mat g;
    grey.convertTo(g, CV_64F);
    for (const char* side : {"right", "left"}) {
      const cv::Point2d tip = Pt(img["eyes"][side]["upper"]["tip_px"]);
      const int x = static_cast<int>(std::lround(tip.x));
      const int y0 = static_cast<int>(std::lround(tip.y));
      // Strongest vertical gradient within ±4 px, refined by a parabola.
      int best = y0;
      double best_g = -1;
      for (int y = y0 - 4; y <= y0 + 4; ++y) {
        const double gr = std::abs(g.at<double>(y + 1, x) - g.at<double>(y - 1, x));
        if (gr > best_g) {
          best_g = gr;
          best = y;
        }
      }
      const double gm = std::abs(g.at<double>(best, x) - g.at<double>(best - 2, x));
      const double gp = std::abs(g.at<double>(best + 2, x) - g.at<double>(best, x));
      const double denom = gm - 2 * best_g + gp;
      const double edge = best + (denom != 0 ? 0.5 * (gm - gp) / denom : 0);
      worst_upper = std::max(worst_upper, std::abs(edge - tip.y));
      if (std::abs(edge - tip.y) > 0.35) {
        std::printf("  %s upper tip at gaze %g: truth (%.2f, %.2f), gradient peak %.2f\n", side,
                    img["gaze_deg"].get<double>(), tip.x, tip.y, edge);
      }
      ++n;
    }
  }
  std::printf("upper tips: %d checked, worst |gradient peak - truth| = %.3f px\n", n, worst_upper);
  EXPECT_LT(worst_upper, 0.35);
}

TEST(Render, TrueLidTipsLieOnTheVisibleEdgeOfThePhoto) {
  SessionSpec spec;
  spec.seed = 6;
  ExpectUpperTipsOnTheVisibleEdge(spec);
}

// Liner, creases, a soft limbus, glare, a hood or near-infrared light change
// how the lids look, not where their edge is. (Not a dark iris under a dark
// lash line: there the margin has almost no contrast, as on real eyes, and
// another edge is the strongest; nor with no lash line, face.lash_line 0,
// where the strongest edge can be the lid's shadow on the globe below it.)
TEST(Render, TrueLidTipsLieOnTheVisibleEdgeWhateverTheAppearance) {
  SessionSpec made_up;  // 14 px/mm: the lash band's top lies beyond the ±4 px searched
  made_up.seed = 21;
  made_up.fit_gaze_deg = {0, -15};
  made_up.validation_gaze_deg = {};
  made_up.face.iris_colour = "blue";
  made_up.face.limbus_softness = 1;
  made_up.face.eyeliner = 1;
  made_up.face.skin_creases = 1;
  made_up.face.glasses_glare = 0.7;
  SessionSpec hooded = made_up;
  hooded.face = FaceOptions();
  hooded.face.eye_shape = "hooded";
  SessionSpec nir = hooded;
  nir.face = FaceOptions();
  nir.face.eye_shape = "wide";
  nir.face.illumination = "nir";
  nir.effects.greyscale = true;
  for (const SessionSpec& spec : {made_up, hooded, nir}) ExpectUpperTipsOnTheVisibleEdge(spec);
}

// Appearance never moves the truth: the same seed with another look has the
// same geometry, other pixels, and says which look it drew.
TEST(Render, AppearanceChangesThePixelsNotTheTruth) {
  SessionSpec base;
  base.seed = 4;
  base.camera.px_per_mm = 6;
  SessionSpec look = base;
  look.face.iris_colour = "blue";
  look.face.limbus_softness = 1;
  look.face.eyeliner = 0.8;
  look.face.skin_creases = 1;
  look.face.glasses_glare = 0.6;
  look.face.illumination = "nir";
  look.effects.greyscale = true;
  const RenderedSession a = RenderSession(base), b = RenderSession(look);
  EXPECT_EQ(DumpJson(a.truth["images"]), DumpJson(b.truth["images"]));
  EXPECT_EQ(DumpJson(a.truth["displacements"]), DumpJson(b.truth["displacements"]));
  EXPECT_FALSE(a.truth.contains("appearance"));
  ASSERT_TRUE(b.truth.contains("appearance"));
  EXPECT_EQ(b.truth["appearance"]["illumination"], "nir");
  EXPECT_EQ(b.truth["appearance"]["iris_colour"], "blue");
  ASSERT_EQ(a.images.size(), b.images.size());
  EXPECT_NE(a.images[1].bytes, b.images[1].bytes);
  const Image grey = DecodeImage(b.images[1].bytes, b.images[1].name);
  EXPECT_EQ(grey.bgr.channels(), 3);  // decoded to BGR, from a one-channel file
  EXPECT_EQ(
      cv::imdecode(std::vector<unsigned char>(b.images[1].bytes.begin(), b.images[1].bytes.end()),
                   cv::IMREAD_UNCHANGED)
          .channels(),
      1);
}

// A ring light adds bright spots on the visible iris only: every pixel it
// changes lies within the iris and below the upper margin's truth, and the
// spots just under the lid (the case it is drawn for) are among them.
TEST(Render, RingLightSpotsLieOnTheVisibleIrisOnly) {
  SessionSpec base = OnePhotoSpec(7, 10);
  base.effects.read_noise = 0;
  base.effects.shot_noise = 0;
  base.effects.jpeg_quality = 0;  // PNG
  SessionSpec ring = base;
  ring.face.ring_light = 1;
  const RenderedSession a = RenderSession(base), b = RenderSession(ring);
  EXPECT_EQ(DumpJson(a.truth["images"]), DumpJson(b.truth["images"]));
  ASSERT_TRUE(b.truth.contains("appearance"));
  EXPECT_EQ(b.truth["appearance"]["ring_light"].get<double>(), 1.0);
  const OrderedJson& img = b.truth["images"][0];
  const std::string file = img["file"].get<std::string>();
  const cv::Mat ga = DecodeGrey(a, file), gb = DecodeGrey(b, file);
  ASSERT_EQ(ga.size(), gb.size());
  int under_lid = 0;
  for (const char* side : {"right", "left"}) {
    SCOPED_TRACE(side);
    const OrderedJson& eye = img["eyes"][side];
    const cv::Point2d c = Pt(eye["pupil_px"]);
    const double r = eye["iris_radius_px"].get<double>();
    std::vector<cv::Point2d> upper;
    for (const OrderedJson& q : eye["upper"]["contour_px"]) upper.push_back(Pt(q));
    const auto upper_y = [&](double x) -> double {
      for (size_t k = 0; k + 1 < upper.size(); ++k) {
        const cv::Point2d p = upper[k], q = upper[k + 1];
        if ((p.x - x) * (q.x - x) <= 0 && p.x != q.x)
          return p.y + (x - p.x) / (q.x - p.x) * (q.y - p.y);
      }
      return NAN;
    };
    int changed = 0, outside = 0, near_lid = 0;
    const cv::Rect around = cv::Rect(static_cast<int>(c.x - 2 * r), static_cast<int>(c.y - 2 * r),
                                     static_cast<int>(4 * r), static_cast<int>(4 * r)) &
                            cv::Rect(0, 0, ga.cols, ga.rows);
    for (int y = around.y; y < around.br().y; ++y)
      for (int x = around.x; x < around.br().x; ++x) {
        if (std::abs(ga.at<uchar>(y, x) - gb.at<uchar>(y, x)) < 8) continue;
        ++changed;
        const double lid = upper_y(x);
        // A pixel of blur round the spots and the margin.
        if (std::hypot(x - c.x, y - c.y) > r + 1.5 || !(y > lid - 1.5)) ++outside;
        if (y < lid + 0.3 * r) ++near_lid;
      }
    EXPECT_GT(changed, 50);
    EXPECT_EQ(outside, 0);
    std::printf("%s eye: %d pixels changed, %d within 0.3 R under the margin\n", side, changed,
                near_lid);
    under_lid += near_lid;
  }
  EXPECT_GT(under_lid, 0);
}

TEST(Render, TruthIsSelfConsistentAndHeadMotionIsRemoved) {
  SessionSpec spec;
  spec.camera.px_per_mm = 6;
  spec.seed = 9;
  const RenderedSession still = RenderSession(spec);
  spec.head_motion_mm = 0.5;
  const RenderedSession moved = RenderSession(spec);
  // Displacements are relative to the head: the same with and without motion, up
  // to the tip sliding along the margin (the tip is the extreme in the *image*
  // vertical, and perspective changes with the eye's place in the image): < 2 µm.
  ASSERT_EQ(still.truth["displacements"].size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    for (const char* key : {"right_upper_mm", "right_lower_mm", "left_upper_mm", "left_lower_mm"}) {
      for (int k = 0; k < 2; ++k) {
        EXPECT_NEAR(still.truth["displacements"][i][key][k].get<double>(),
                    moved.truth["displacements"][i][key][k].get<double>(), 2e-3);
      }
    }
  }
  // Head shifts are non-zero (but for 0°) and within 0.5 mm.
  int shifted = 0;
  for (const OrderedJson& img : moved.truth["images"]) {
    const double r =
        std::hypot(img["head_shift_mm"][0].get<double>(), img["head_shift_mm"][1].get<double>());
    EXPECT_LE(r, 0.5 + 1e-9);
    shifted += r > 0;
  }
  EXPECT_EQ(shifted, 4);
  // tip_px and tip_face_mm agree through px_from_face_mm.
  for (const OrderedJson& img : moved.truth["images"]) {
    cv::Matx33d h;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) h(r, c) = img["px_from_face_mm"][r][c].get<double>();
    }
    for (const char* side : {"right", "left"}) {
      for (const char* lid : {"upper", "lower"}) {
        const OrderedJson& t = img["eyes"][side][lid];
        const cv::Vec2d px = Apply(h, cv::Vec2d(Pt(t["tip_face_mm"]).x, Pt(t["tip_face_mm"]).y));
        EXPECT_NEAR(px[0], Pt(t["tip_px"]).x, 1e-5);
        EXPECT_NEAR(px[1], Pt(t["tip_px"]).y, 1e-5);
      }
    }
  }
  // Table 4.2 signs and sizes (per-subject scale within ±25 %, slanted canthal line).
  const OrderedJson& up = still.truth["displacements"][0];
  const OrderedJson& down = still.truth["displacements"][1];
  ASSERT_EQ(up["gaze_deg"].get<double>(), 15);
  EXPECT_GT(up["right_upper_mm"][1].get<double>(), 2.1 * 0.7);
  EXPECT_LT(up["right_upper_mm"][1].get<double>(), 2.1 * 1.3);
  EXPECT_LT(down["left_upper_mm"][1].get<double>(), -2.9 * 0.7);
  EXPECT_GT(down["left_upper_mm"][1].get<double>(), -2.9 * 1.3);
  EXPECT_GT(up["left_lower_mm"][1].get<double>(), 0);
  EXPECT_LT(down["right_lower_mm"][1].get<double>(), 0);
}

TEST(Render, SpecValidation) {
  SessionSpec spec;
  std::string why;
  EXPECT_TRUE(spec.IsValid(&why));
  spec.fit_gaze_deg = {15, -15};
  EXPECT_FALSE(spec.IsValid(&why));
  EXPECT_NE(why.find("fit_gaze_deg"), std::string::npos);
  spec = SessionSpec();
  spec.supersamples = 16;
  EXPECT_FALSE(spec.IsValid(&why));
  EXPECT_THROW(RenderSession(spec), std::invalid_argument);
  spec = SessionSpec();
  spec.face.eye_shape = "round";
  EXPECT_FALSE(spec.IsValid(&why));
  EXPECT_NE(why.find("face.eye_shape"), std::string::npos);
  spec = SessionSpec();
  spec.face.eyeliner = 1.5;
  EXPECT_FALSE(spec.IsValid(&why));
  EXPECT_NE(why.find("face.eyeliner"), std::string::npos);
  spec = SessionSpec();
  spec.face.lash_line = 1.5;
  EXPECT_FALSE(spec.IsValid(&why));
  EXPECT_NE(why.find("face.lash_line"), std::string::npos);
  spec = SessionSpec();
  spec.face.epicanthic_fold = -0.5;
  EXPECT_FALSE(spec.IsValid(&why));
  EXPECT_NE(why.find("face.epicanthic_fold"), std::string::npos);
  spec = SessionSpec();
  spec.face.upper_lid_arch = 1.5;
  EXPECT_FALSE(spec.IsValid(&why));
  EXPECT_NE(why.find("face.upper_lid_arch"), std::string::npos);
  spec = SessionSpec();
  spec.face.ring_light = 2;
  EXPECT_FALSE(spec.IsValid(&why));
  EXPECT_NE(why.find("face.ring_light"), std::string::npos);
  spec = SessionSpec();
  spec.face.iris_colour = "violet";
  EXPECT_FALSE(spec.IsValid(&why));
  EXPECT_NE(why.find("face.iris_colour"), std::string::npos);
}

}  // namespace
}  // namespace lidcal::render
