// The measure stage against rendered truth: lid tips, displacements, head shift
// and automatic eye finding on a whole rendered session, and the outcomes for
// photos where nothing can be measured. The real annotated photos' tests are
// in measure_real_test.cc.
#include "lidcal/measure/measure.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "lidcal/core/image_io.h"
#include "lidcal/render/render.h"
#include "measure_eye.h"
#include "test_util.h"

namespace lidcal::measure {
namespace {

struct Rendered {
  render::RenderedSession s;
  std::vector<SessionPhoto> photos;
  std::array<std::optional<cv::Rect>, 2> rois;
  cv::Mat board;
};

// A rendered session with its gaze photos decoded and its manifest ROIs.
Rendered Render(const render::SessionSpec& spec) {
  Rendered out;
  out.s = render::RenderSession(spec);
  const auto grey = [&](const std::string& name) {
    for (const auto& f : out.s.images)
      if (f.name == name) return ToGrey(DecodeImage(f.bytes, f.name));
    return cv::Mat();
  };
  for (const auto& im : out.s.manifest["images"]) {
    const std::string f = im["file"].get<std::string>();
    out.photos.push_back({f, im["gaze_deg"].get<double>(), im.value("role", "fit"), grey(f)});
  }
  for (size_t k = 0; k < 2; ++k) {
    const auto& q = out.s.manifest["eyes"][k == 0 ? "right" : "left"]["roi"];
    out.rois[k] = cv::Rect(q[0].get<int>(), q[1].get<int>(), q[2].get<int>(), q[3].get<int>());
  }
  out.board = grey(out.s.manifest["board"]["image"].get<std::string>());
  return out;
}

// A session at 14 px/mm with 0.4 mm head motion (seeded, so the numbers below
// are stable); 5 gaze photos.
const Rendered& Session() {
  static const Rendered r = [] {
    render::SessionSpec spec;
    spec.seed = 77;
    spec.head_motion_mm = 0.4;
    spec.supersamples = 34;
    return Render(spec);
  }();
  return r;
}

// The plane from the renderer's own exact board homography, so that the test
// measures the measure stage only.
calib::PlaneMm TruthPlane(const Rendered& r) {
  cv::Matx33d h;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      h(i, j) = r.s.truth["board"]["board_mm_from_px"][i][j].get<double>();
  return calib::PlaneMm(h, cv::Point2d(r.photos[0].grey.cols / 2.0, r.photos[0].grey.rows / 2.0));
}

// The lid confidence: a typical, fully supported margin with no scatter is
// certain; an edge much stronger than the margin elsewhere (a glare's) counts
// against it as much as one as much weaker; the scatter counts in pixels on a
// small iris (up to 82 px in radius) and as a share of the radius on a larger
// one, so that the same lid photographed closer keeps its confidence.
TEST(Measure, LidConfidenceWeighsStrengthBothWaysAndScatterFreeOfTheScale) {
  measure::LidQuality q;
  q.support = 1;
  q.strength = 1;
  q.fit_rms_r = 0;
  EXPECT_DOUBLE_EQ(measure::LidConfidence(q, 50), 1.0);
  q.strength = 3;
  const double strong = measure::LidConfidence(q, 50);
  q.strength = 1.0 / 3;
  EXPECT_NEAR(strong, measure::LidConfidence(q, 50), 1e-12);
  EXPECT_LT(strong, 0.5);
  q.strength = 1;
  q.fit_rms_r = 0.02;  // 1 px at R 50: within the 3 px
  EXPECT_GT(measure::LidConfidence(q, 50), 0.85);
  q.fit_rms_r = 0.05;  // 5 px at R 100, 15 px at R 300: both 1.37 times 0.037 R
  const double at_100 = measure::LidConfidence(q, 100);
  EXPECT_LT(at_100, measure::kLowConfidence);
  EXPECT_NEAR(measure::LidConfidence(q, 300), at_100, 1e-12);
  q.fit_rms_r = 0.1;  // 2 px at R 20, 8 px at R 80: pixels count below 82 px
  EXPECT_GT(measure::LidConfidence(q, 20), 0.6);
  EXPECT_LT(measure::LidConfidence(q, 80), 0.01);
}

// How far the lid moves when found again on a reduced copy counts like the
// scatter (3 px on an iris up to 82 px in radius, 0.037 R on a larger one);
// not rechecked, or not found again (-1), it is no evidence either way.
TEST(Measure, LidConfidenceDoubtsALidThatMovesWhenFoundAgain) {
  measure::LidQuality q;
  q.support = 1;
  q.strength = 1;
  q.fit_rms_r = 0;
  q.rescale_shift_r = -1;
  EXPECT_DOUBLE_EQ(measure::LidConfidence(q, 50), 1.0);
  q.rescale_shift_r = 0;
  EXPECT_DOUBLE_EQ(measure::LidConfidence(q, 50), 1.0);
  q.rescale_shift_r = 0.06;  // 3 px at R 50
  EXPECT_NEAR(measure::LidConfidence(q, 50), std::exp(-1.0), 1e-12);
  q.rescale_shift_r = 0.1;  // 10 px at R 100, 30 px at R 300: the same share of the radius
  EXPECT_LT(measure::LidConfidence(q, 100), measure::kLowConfidence);
  EXPECT_NEAR(measure::LidConfidence(q, 300), measure::LidConfidence(q, 100), 1e-12);
  const std::string why = measure::ConfidenceWhy(q, 100);
  EXPECT_NE(why.find("found again on a reduced copy of the eye, the margin moves 10.0 px"),
            std::string::npos)
      << why;
  q.rescale_shift_r = -1;
  EXPECT_EQ(measure::ConfidenceWhy(q, 100).find("found again"), std::string::npos);
}

// So does how far a close-up's three readings disagree (same scale); read
// once (-1), it is no evidence either way.
TEST(Measure, LidConfidenceDoubtsALidWhoseReadingsDisagree) {
  measure::LidQuality q;
  q.support = 1;
  q.strength = 1;
  q.fit_rms_r = 0;
  EXPECT_EQ(q.readings_spread_r, -1);
  EXPECT_DOUBLE_EQ(measure::LidConfidence(q, 50), 1.0);
  EXPECT_EQ(measure::ConfidenceWhy(q, 50).find("read again"), std::string::npos);
  q.readings_spread_r = 0;
  EXPECT_DOUBLE_EQ(measure::LidConfidence(q, 50), 1.0);
  q.readings_spread_r = 0.06;  // 3 px at R 50
  EXPECT_NEAR(measure::LidConfidence(q, 50), std::exp(-1.0), 1e-12);
  q.rescale_shift_r = 0.06;  // and the two count together
  EXPECT_NEAR(measure::LidConfidence(q, 50), std::exp(-2.0), 1e-12);
  q.rescale_shift_r = -1;
  q.readings_spread_r = 0.1;  // 10 px at R 100, 30 px at R 300
  EXPECT_LT(measure::LidConfidence(q, 100), measure::kLowConfidence);
  EXPECT_NEAR(measure::LidConfidence(q, 300), measure::LidConfidence(q, 100), 1e-12);
  const std::string why = measure::ConfidenceWhy(q, 100);
  EXPECT_NE(why.find("the margin's readings lie up to 10.0 px from their median"),
            std::string::npos)
      << why;
}

// The low-confidence warning names what pulled the confidence down: each
// factor under 0.75, weakest first, and only those; the weakest two when no
// factor is that weak (the product can still be low).
TEST(Measure, ConfidenceWhyNamesTheWeakFactors) {
  LidQuality q;
  q.support = 0.46;
  q.strength = 0.6;
  q.fit_rms_r = 0.01;  // 0.5 px at R 50: fit 0.97
  q.plausibility = 1;
  const std::string why = measure::ConfidenceWhy(q, 50);
  EXPECT_EQ(why,
            "46 % of the columns near the tip carry a margin point (support 0.46); "
            "the edge there is 0.60 of a typical margin edge, weak (0.60)");
  q.strength = 2.5;  // as strong as a glare's edge: min(s, 1/s) 0.4
  EXPECT_NE(measure::ConfidenceWhy(q, 50).find("strong as a glare's"), std::string::npos);
  EXPECT_LT(measure::ConfidenceWhy(q, 50).find("glare"),
            measure::ConfidenceWhy(q, 50).find("46 %"));
  q = LidQuality{};
  q.support = 0.8;
  q.strength = 0.8;
  q.fit_rms_r = 0.02;  // 1 px at R 50: fit 0.89
  q.plausibility = 0.9;
  const std::string two = measure::ConfidenceWhy(q, 50);
  EXPECT_NE(two.find("support 0.80"), std::string::npos) << two;
  EXPECT_NE(two.find("(0.80)"), std::string::npos) << two;
  EXPECT_EQ(two.find("fit"), std::string::npos) << two;
  EXPECT_EQ(two.find("plausibility"), std::string::npos) << two;
}

// A lid under MeasureOptions::low_confidence gets one warning, with its
// reasons, and a lid over it none: at the default threshold and at 1 (every
// lid).
TEST(Measure, LowConfidenceLidsAreWarnedOfOnceWithTheirReasons) {
  const Rendered& r = Session();
  const calib::PlaneMm plane = TruthPlane(r);
  MeasureOptions strict;
  strict.low_confidence = 1;
  for (const MeasureOptions& options : {MeasureOptions{}, strict}) {
    const SessionMeasurement m = MeasureSession(r.photos, r.rois, &plane, options);
    size_t lids = 0, low = 0;
    for (const PhotoMeasurement& p : m.photos) {
      for (size_t e = 0; e < 2; ++e) {
        for (const LidMargin* lid : {&p.eyes[e].lids.upper, &p.eyes[e].lids.lower}) {
          if (!p.eyes[e].found || !lid->found) continue;
          ++lids;
          const std::string head = p.file + ": the " + (e == 0 ? "right" : "left") + " eye's " +
                                   (lid == &p.eyes[e].lids.upper ? "upper" : "lower") +
                                   (lid->doubt.empty() ? " lid has a low confidence ("
                                                       : " lid is doubtful (confidence ");
          size_t n = 0;
          for (const std::string& w : m.warnings) {
            if (w.rfind(head, 0) != 0) continue;
            ++n;
            char under[32];
            std::snprintf(under, sizeof under, ", under %.2f): ", options.low_confidence);
            if (lid->confidence < options.low_confidence) {
              EXPECT_NE(w.find(under), std::string::npos) << w;
            }
            EXPECT_NE(
                w.find(lid->doubt.empty() ? ConfidenceWhy(lid->quality, p.eyes[e].iris.radius_px)
                                          : lid->doubt),
                std::string::npos)
                << w;
          }
          const bool is_low = lid->confidence < options.low_confidence;
          low += is_low;
          EXPECT_EQ(n, is_low || !lid->doubt.empty() ? 1u : 0u) << head << lid->confidence;
        }
      }
    }
    EXPECT_EQ(lids, 4 * r.photos.size());
    if (options.low_confidence == 1) {
      EXPECT_EQ(low, lids);
    }
    EXPECT_EQ(MeasurementsToJson(m)["warnings"].size(), m.warnings.size());
  }
  strict.low_confidence = 1.5;
  std::string why;
  EXPECT_FALSE(strict.IsValid(&why));
  EXPECT_EQ(why, "low_confidence: must be in [0, 1]");
}

TEST(Measure, TipsDisplacementsAndHeadShiftAgainstTruth) {
  const Rendered& r = Session();
  const calib::PlaneMm plane = TruthPlane(r);
  const SessionMeasurement m = MeasureSession(r.photos, r.rois, &plane);
  EXPECT_EQ(m.eye_source, "manifest ROIs");
  const double mm_per_px = r.s.truth["board"]["mm_per_px"].get<double>();
  std::vector<double> upper, lower;
  for (size_t i = 0; i < r.photos.size(); ++i) {
    const OrderedJson& t = r.s.truth["images"][i];
    const PhotoMeasurement& p = m.photos[i];
    // Head shift within 0.2 px (0.014 mm): registration on skin only.
    const cv::Point2d ts(t["head_shift_px"][0].get<double>(), t["head_shift_px"][1].get<double>());
    EXPECT_LT(cv::norm(p.head_shift_px - ts), 0.2) << p.file;
    for (size_t k = 0; k < 2; ++k) {
      const OrderedJson& te = t["eyes"][k == 0 ? "right" : "left"];
      ASSERT_TRUE(p.eyes[k].found) << p.file << " " << p.eyes[k].reason;
      const EyeLids& lids = p.eyes[k].lids;
      ASSERT_TRUE(lids.upper.found) << p.file << " " << lids.upper.reason;
      ASSERT_TRUE(lids.lower.found) << p.file << " " << lids.lower.reason;
      upper.push_back(std::abs(lids.upper.tip_px.y - te["upper"]["tip_px"][1].get<double>()) *
                      mm_per_px);
      lower.push_back(std::abs(lids.lower.tip_px.y - te["lower"]["tip_px"][1].get<double>()) *
                      mm_per_px);
      EXPECT_GT(lids.upper.confidence, 0.1);
      EXPECT_GT(lids.upper.contour_px.size(), 40u);
      // Both contours run from canthus to canthus and no farther.
      for (const LidMargin* lid : {&lids.upper, &lids.lower}) {
        EXPECT_EQ(lid->contour_px.front(), lids.canthus_px[0]) << p.file;
        EXPECT_EQ(lid->contour_px.back(), lids.canthus_px[1]) << p.file;
        for (const cv::Point2d& q : lid->contour_px) {
          EXPECT_GE(q.x, lids.canthus_px[0].x) << p.file;
          EXPECT_LE(q.x, lids.canthus_px[1].x) << p.file;
        }
      }
    }
  }
  std::sort(upper.begin(), upper.end());
  std::sort(lower.begin(), lower.end());
  std::printf("tip error mm: upper median %.4f max %.4f, lower median %.4f max %.4f\n",
              upper[upper.size() / 2], upper.back(), lower[lower.size() / 2], lower.back());
  // Upper tips: within 0.05 mm (0.7 px here) every one; lower tips, whose wet
  // line blurs the globe's edge, within 0.15 mm.
  EXPECT_LT(upper.back(), 0.05);
  EXPECT_LT(lower[lower.size() / 2], 0.05);
  EXPECT_LT(lower.back(), 0.15);

  ASSERT_EQ(m.displacements.size(), 4u);
  std::vector<double> errs;
  for (size_t d = 0; d < 4; ++d) {
    const OrderedJson& td = r.s.truth["displacements"][d];
    EXPECT_EQ(m.displacements[d].gaze_deg, td["gaze_deg"].get<double>());
    for (size_t k = 0; k < 2; ++k) {
      for (size_t l = 0; l < 2; ++l) {
        const std::string key =
            std::string(k == 0 ? "right" : "left") + (l == 0 ? "_upper_mm" : "_lower_mm");
        ASSERT_TRUE(m.displacements[d].mm[k][l]) << key << ": " << m.displacements[d].reason[k][l];
        const double e = m.displacements[d].mm[k][l]->y - td[key][1].get<double>();
        errs.push_back(std::abs(e));
        EXPECT_LT(std::abs(e), l == 0 ? 0.05 : 0.15) << key << " at " << td["gaze_deg"];
        EXPECT_GT(m.displacements[d].sigma_mm[k][l].y, 0);
      }
    }
  }
  std::sort(errs.begin(), errs.end());
  EXPECT_LT(errs[errs.size() / 2], 0.05);
}

// An eye wider than max_eye_width_px (a phone or DSLR macro photo) is measured
// on a reduced copy and its points mapped back: here the 0° photo enlarged 2.5
// times (35 px/mm, each ROI about 1550 px wide), its eyes reduced to 960 px.
// Every tip is within the rendered bars of the truth and the pupil within a
// pixel of the enlarged photo.
// On the rendered session every lid is found again on the reduced copy
// (MeasureOptions::recheck_scale) within a fraction of a pixel, so its
// confidence keeps; with the recheck off the lids carry no move (-1) and the
// same contours.
TEST(Measure, RenderedLidsHoldWhenFoundAgainOnAReducedCopy) {
  const Rendered& r = Session();
  MeasureOptions off;
  off.recheck_scale = 0;
  const std::array<cv::Rect, 2> rois{*r.rois[0], *r.rois[1]};
  for (size_t i = 0; i < r.photos.size(); i += 2) {
    const PhotoMeasurement on = MeasurePhoto(r.photos[i].grey, rois, MeasureOptions{});
    const PhotoMeasurement without = MeasurePhoto(r.photos[i].grey, rois, off);
    for (size_t k = 0; k < 2; ++k) {
      ASSERT_TRUE(on.eyes[k].found && without.eyes[k].found) << i;
      for (int lid = 0; lid < 2; ++lid) {
        const LidMargin& a = lid == 0 ? on.eyes[k].lids.upper : on.eyes[k].lids.lower;
        const LidMargin& b = lid == 0 ? without.eyes[k].lids.upper : without.eyes[k].lids.lower;
        ASSERT_TRUE(a.found && b.found) << i;
        EXPECT_GE(a.quality.rescale_shift_r, 0) << i;
        EXPECT_LT(a.quality.rescale_shift_r * on.eyes[k].iris.radius_px, 0.5) << i;
        EXPECT_EQ(b.quality.rescale_shift_r, -1) << i;
        EXPECT_EQ(a.contour_px, b.contour_px) << i;
        EXPECT_LE(a.confidence, b.confidence) << i;
        EXPECT_GT(a.confidence, 0.8 * b.confidence) << i;
      }
    }
  }
}

TEST(Measure, AWideEyeIsMeasuredOnAReducedCopy) {
  const Rendered& r = Session();
  constexpr double kZoom = 2.5;
  const double mm_per_px = r.s.truth["board"]["mm_per_px"].get<double>() / kZoom;
  cv::Mat big;
  cv::resize(r.photos[0].grey, big, cv::Size(), kZoom, kZoom, cv::INTER_CUBIC);
  const auto zoom = [&](const OrderedJson& p) {  // pixel centres at integers
    return cv::Point2d((p[0].get<double>() + 0.5) * kZoom - 0.5,
                       (p[1].get<double>() + 0.5) * kZoom - 0.5);
  };
  std::array<cv::Rect, 2> rois;
  for (size_t k = 0; k < 2; ++k) {
    const cv::Rect& q = *r.rois[k];
    rois[k] = cv::Rect(static_cast<int>(q.x * kZoom), static_cast<int>(q.y * kZoom),
                       static_cast<int>(q.width * kZoom), static_cast<int>(q.height * kZoom));
  }
  MeasureOptions o;
  o.max_eye_width_px = o.min_eye_width_px;
  ASSERT_GT(std::min(rois[0].width, rois[1].width), o.max_eye_width_px);
  const PhotoMeasurement p = MeasurePhoto(big, rois, o);
  const OrderedJson& t = r.s.truth["images"][0];
  for (size_t k = 0; k < 2; ++k) {
    const OrderedJson& te = t["eyes"][k == 0 ? "right" : "left"];
    ASSERT_TRUE(p.eyes[k].found) << p.eyes[k].reason;
    EXPECT_LT(cv::norm(p.eyes[k].iris.pupil_center_px - zoom(te["pupil_px"])), 1.0);
    const EyeLids& lids = p.eyes[k].lids;
    ASSERT_TRUE(lids.upper.found) << lids.upper.reason;
    ASSERT_TRUE(lids.lower.found) << lids.lower.reason;
    EXPECT_LT(std::abs(lids.upper.tip_px.y - zoom(te["upper"]["tip_px"]).y) * mm_per_px, 0.05);
    EXPECT_LT(std::abs(lids.lower.tip_px.y - zoom(te["lower"]["tip_px"]).y) * mm_per_px, 0.15);
  }
}

// A head rolled 15° in the photos: the session is measured in the head's frame,
// so each tip is the lid's extreme along the head's vertical and each
// displacement is along it, as the truth gives them. Taken as level instead
// (level_roll_deg 45), a flat lid's image-extreme slides toward a canthus and
// the image's vertical mixes the lid's sideways travel into its rise.
TEST(Measure, ARolledHeadIsMeasuredInItsOwnFrame) {
  render::SessionSpec spec;
  spec.seed = 91;
  spec.head_motion_mm = 0.3;
  spec.supersamples = 34;
  spec.camera.roll_deg = 15;
  const Rendered r = Render(spec);
  const calib::PlaneMm plane = TruthPlane(r);
  const OrderedJson& t0 = r.s.truth["images"][0]["eyes"];
  const cv::Point2d d(
      t0["left"]["pupil_px"][0].get<double>() - t0["right"]["pupil_px"][0].get<double>(),
      t0["left"]["pupil_px"][1].get<double>() - t0["right"]["pupil_px"][1].get<double>());
  const double roll_deg = std::atan2(d.y, d.x) * 180 / CV_PI;
  ASSERT_GT(std::abs(roll_deg), 10);  // the render is rolled
  const double mm_per_px = r.s.truth["board"]["mm_per_px"].get<double>();
  const auto errors = [&](const SessionMeasurement& m, std::vector<double>* tips,
                          std::vector<double>* disp) {
    const cv::Point2d up(std::sin(roll_deg * CV_PI / 180), -std::cos(roll_deg * CV_PI / 180));
    for (size_t i = 0; i < r.photos.size(); ++i) {
      for (size_t k = 0; k < 2; ++k) {
        const OrderedJson& te = r.s.truth["images"][i]["eyes"][k == 0 ? "right" : "left"];
        const EyeMeasurement& eye = m.photos[i].eyes[k];
        for (size_t l = 0; l < 2; ++l) {
          const LidMargin& lm = l == 0 ? eye.lids.upper : eye.lids.lower;
          if (!eye.found || !lm.found) {
            tips->push_back(1e9);
            continue;
          }
          const OrderedJson& tt = te[l == 0 ? "upper" : "lower"]["tip_px"];
          const cv::Point2d e = lm.tip_px - cv::Point2d(tt[0].get<double>(), tt[1].get<double>());
          tips->push_back(std::abs(e.dot(up)) * mm_per_px);  // along the head's vertical
        }
      }
    }
    for (size_t i = 0; i < m.displacements.size(); ++i) {
      const OrderedJson& td = r.s.truth["displacements"][i];
      for (size_t k = 0; k < 2; ++k)
        for (size_t l = 0; l < 2; ++l) {
          const auto& mm = m.displacements[i].mm[k][l];
          const std::string key =
              std::string(k == 0 ? "right" : "left") + (l == 0 ? "_upper_mm" : "_lower_mm");
          disp->push_back(mm ? std::abs(mm->y - td[key][1].get<double>()) : 1e9);
        }
    }
    std::sort(tips->begin(), tips->end());
    std::sort(disp->begin(), disp->end());
  };
  const SessionMeasurement m = MeasureSession(r.photos, r.rois, &plane);
  EXPECT_NEAR(m.head_roll_deg, roll_deg, 0.3);
  std::vector<double> tips, disp;
  errors(m, &tips, &disp);
  ASSERT_EQ(disp.size(), 16u);
  std::printf(
      "rolled %.2f deg, measured %.2f: tip error median %.4f max %.4f mm, displacement "
      "error median %.4f max %.4f mm\n",
      roll_deg, m.head_roll_deg, tips[tips.size() / 2], tips.back(), disp[disp.size() / 2],
      disp.back());
  EXPECT_LT(tips[tips.size() / 2], 0.05);
  EXPECT_LT(tips.back(), 0.15);
  EXPECT_LT(disp[disp.size() / 2], 0.05);
  EXPECT_LT(disp.back(), 0.15);
  MeasureOptions level;
  level.level_roll_deg = 45;
  const SessionMeasurement flat = MeasureSession(r.photos, r.rois, &plane, level);
  EXPECT_EQ(flat.head_roll_deg, 0);
  std::vector<double> flat_tips, flat_disp;
  errors(flat, &flat_tips, &flat_disp);
  EXPECT_GT(flat_disp[flat_disp.size() / 2], 3 * disp[disp.size() / 2]);
}

TEST(Measure, LowerLidOverTheScleraOnABlurredEye) {
  // 14 px/mm with 1.5 px of blur (seeded): in up gaze the lower lid crosses no
  // iris, and its margin is the band's lower side moved up by the offset fitted
  // in the 0 deg photo. Taking the band's width over the iris for that offset
  // put these tips up to 0.19 mm too high; the bar is 0.15 mm.
  render::SessionSpec spec;
  spec.seed = 500;
  spec.effects.blur_sigma_px = 1.5;
  spec.supersamples = 21;
  const Rendered r = Render(spec);
  const render::RenderedSession& s = r.s;
  const std::vector<SessionPhoto>& photos = r.photos;
  const SessionMeasurement m = MeasureSession(photos, r.rois, nullptr);
  const double mm_per_px = s.truth["board"]["mm_per_px"].get<double>();
  double worst = 0;
  for (size_t i = 0; i < photos.size(); ++i) {
    for (size_t k = 0; k < 2; ++k) {
      const LidMargin& lm = m.photos[i].eyes[k].lids.lower;
      ASSERT_TRUE(m.photos[i].eyes[k].found && lm.found) << photos[i].file << " " << lm.reason;
      const double ty =
          s.truth["images"][i]["eyes"][k == 0 ? "right" : "left"]["lower"]["tip_px"][1]
              .get<double>();
      worst = std::max(worst, std::abs(lm.tip_px.y - ty) * mm_per_px);
    }
  }
  std::printf("blurred eye, lower tip error max %.3f mm\n", worst);
  EXPECT_LT(worst, 0.15);
}

TEST(Measure, FindsTheEyesWithoutRoisAndTracksThem) {
  const Rendered& r = Session();
  const EyeLocation loc = LocateEyes(r.photos[0].grey);
  ASSERT_TRUE(loc.found) << loc.reason;
  for (size_t k = 0; k < 2; ++k) {
    const OrderedJson& te = r.s.truth["images"][0]["eyes"][k == 0 ? "right" : "left"];
    const cv::Point pupil(static_cast<int>(te["pupil_px"][0].get<double>()),
                          static_cast<int>(te["pupil_px"][1].get<double>()));
    EXPECT_TRUE(loc.roi[k].contains(pupil)) << k;
  }
  const SessionMeasurement m = MeasureSession(r.photos, {}, nullptr);
  EXPECT_EQ(m.eye_source, "iris pair");
  EXPECT_TRUE(m.displacements.empty());  // no plane, no mm
  for (const PhotoMeasurement& p : m.photos) {
    for (size_t k = 0; k < 2; ++k) {
      EXPECT_TRUE(p.eyes[k].found && p.eyes[k].lids.upper.found && p.eyes[k].lids.lower.found)
          << p.file << " " << p.eyes[k].reason;
    }
  }
  const OrderedJson j = MeasurementsToJson(m);
  EXPECT_EQ(j["format"], "lidcal.measurements/1");
  EXPECT_FALSE(j.contains("displacements"));
  EXPECT_TRUE(j["images"][1]["eyes"]["left"]["upper"]["tip_px"].is_array());
}

TEST(Measure, NothingToMeasureGivesReasonsNotPoints) {
  // Skin only: no eyes anywhere.
  cv::Mat skin(600, 1200, CV_8UC1, cv::Scalar(140));
  cv::randn(skin, 140, 3);
  const EyeLocation loc = LocateEyes(skin);
  EXPECT_FALSE(loc.found);
  EXPECT_FALSE(loc.reason.empty());
  const PhotoMeasurement p = MeasurePhoto(skin, {cv::Rect(100, 100, 400, 300), cv::Rect()}, {});
  EXPECT_FALSE(p.eyes[0].found);
  EXPECT_NE(p.eyes[0].reason.find("iris not found"), std::string::npos) << p.eyes[0].reason;
  EXPECT_FALSE(p.eyes[1].found);
  EXPECT_NE(p.eyes[1].reason.find("eye not found"), std::string::npos) << p.eyes[1].reason;
  const OrderedJson j = MeasurementsToJson(SessionMeasurement{{p}, {}, "test", {}});
  EXPECT_TRUE(j["images"][0]["eyes"]["right"]["upper"]["tip_px"].is_null());
  EXPECT_TRUE(j["images"][0]["eyes"]["right"]["upper"].contains("reason"));
}

// The box a close-up of one eye frames: 7 x 5 iris radii round its centre
// `c` (radius `rad`) in the 0° photo, cut to the photo.
cv::Rect CloseUpBox(const Rendered& r, cv::Point2d c, double rad) {
  return cv::Rect(static_cast<int>(c.x - 3.5 * rad), static_cast<int>(c.y - 2.5 * rad),
                  static_cast<int>(7 * rad), static_cast<int>(5 * rad)) &
         cv::Rect(0, 0, r.photos[0].grey.cols, r.photos[0].grey.rows);
}

// Photo k's right eye (the 0° photo's by default) as a close-up (CloseUpBox):
// the crop, and the iris centre in it and radius, px.
struct CloseUp {
  cv::Mat crop;
  cv::Point2d center;
  double radius = 0;
};
CloseUp RightEyeCloseUp(const Rendered& r, size_t k = 0) {
  const OrderedJson& te = r.s.truth["images"][k]["eyes"]["right"];
  const cv::Point2d c(te["pupil_px"][0].get<double>(), te["pupil_px"][1].get<double>());
  const double rad = te["iris_radius_px"].get<double>();
  const cv::Rect box = CloseUpBox(r, c, rad);
  return {r.photos[k].grey(box).clone(), c - cv::Point2d(box.tl()), rad};
}

// The 0° photo with the right eye's fissure painted over by the lid's skin
// colour: a closed eye.
cv::Mat RightEyeShut(const Rendered& r) {
  cv::Mat grey = r.photos[0].grey.clone();
  const OrderedJson& te = r.s.truth["images"][0]["eyes"]["right"];
  std::vector<cv::Point> poly;
  for (const char* lid : {"upper", "lower"}) {
    const auto& c = te[lid]["contour_px"];
    for (size_t i = 0; i < c.size(); ++i) {
      const size_t q = std::string(lid) == "upper" ? i : c.size() - 1 - i;
      poly.emplace_back(static_cast<int>(c[q][0].get<double>()),
                        static_cast<int>(c[q][1].get<double>()));
    }
  }
  const cv::Point above(static_cast<int>(te["upper"]["tip_px"][0].get<double>()),
                        static_cast<int>(te["upper"]["tip_px"][1].get<double>()) - 120);
  cv::fillPoly(grey, std::vector<std::vector<cv::Point>>{poly},
               cv::Scalar(grey.at<unsigned char>(above)));
  return grey;
}

// A one-eye close-up measured alone is read three times: as photographed,
// mirrored left to right and reduced 0.8 times (MeasureOptions::
// close_up_readings), and each lid's contour point, tip and pupil-line point
// is the median of the three. Here the readings are made by hand, each
// measured alone with the option off, mapped back and their median taken.
double ContourHeightAt(const std::vector<cv::Point2d>& c, double x) {
  for (size_t i = 0; i + 1 < c.size(); ++i) {
    if (x < std::min(c[i].x, c[i + 1].x) || x > std::max(c[i].x, c[i + 1].x)) continue;
    if (c[i + 1].x == c[i].x) return 0.5 * (c[i].y + c[i + 1].y);
    return c[i].y + (x - c[i].x) / (c[i + 1].x - c[i].x) * (c[i + 1].y - c[i].y);
  }
  return NAN;
}
double MedianOfValues(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}
TEST(Measure, ACloseUpsLidsAreTheMedianOfThreeReadings) {
  const Rendered& r = Session();
  const CloseUp cu = RightEyeCloseUp(r);
  const OrderedJson& te = r.s.truth["images"][0]["eyes"]["right"];
  const cv::Point2d tl =
      cv::Point2d(te["pupil_px"][0].get<double>(), te["pupil_px"][1].get<double>()) - cu.center;
  const double mm_per_px = r.s.truth["board"]["mm_per_px"].get<double>();
  MeasureOptions on;
  on.finder.locator = "own";
  MeasureOptions off = on;
  off.close_up_readings = false;
  const auto alone = [](const cv::Mat& g, const MeasureOptions& o) {
    return MeasureSession({{"close_up.png", 0.0, "fit", g}}, {}, nullptr, o);
  };
  const SessionMeasurement all = alone(cu.crop, on);
  ASSERT_EQ(all.eye_source, kCloseUpMethod);
  cv::Mat mirrored, reduced;
  cv::flip(cu.crop, mirrored, 1);
  cv::resize(cu.crop, reduced, cv::Size(), 0.8, 0.8, cv::INTER_AREA);
  const PhotoMeasurement own = alone(cu.crop, off).photos[0];
  const PhotoMeasurement m = alone(mirrored, off).photos[0];
  const PhotoMeasurement s = alone(reduced, off).photos[0];
  const auto eye_of = [](const PhotoMeasurement& p) -> const EyeMeasurement& {
    return p.eyes[0].found ? p.eyes[0] : p.eyes[1];
  };
  const EyeMeasurement &e = eye_of(all.photos[0]), &a = eye_of(own), &b = eye_of(m), &c = eye_of(s);
  ASSERT_TRUE(e.found && a.found && b.found && c.found);
  EXPECT_EQ(e.iris.center_px, a.iris.center_px);  // the iris stays the photo's own
  const double w = cu.crop.cols - 1;
  for (int lid = 0; lid < 2; ++lid) {
    const auto pick = [lid](const EyeMeasurement& x) -> const LidMargin& {
      return lid == 0 ? x.lids.upper : x.lids.lower;
    };
    ASSERT_TRUE(pick(e).found && pick(a).found && pick(b).found && pick(c).found) << lid;
    std::vector<cv::Point2d> bm, cs;
    for (const cv::Point2d& p : pick(b).contour_px) bm.emplace_back(w - p.x, p.y);
    std::reverse(bm.begin(), bm.end());
    for (const cv::Point2d& p : pick(c).contour_px)
      cs.push_back((p + cv::Point2d(0.5, 0.5)) / 0.8 - cv::Point2d(0.5, 0.5));
    ASSERT_EQ(pick(e).contour_px.size(), pick(a).contour_px.size()) << lid;
    std::vector<double> spread_r;  // near the iris: the readings' largest distance from the median
    for (size_t i = 0; i < pick(a).contour_px.size(); ++i) {
      const cv::Point2d& p = pick(a).contour_px[i];
      std::vector<double> ys{p.y};
      for (const auto* o : {&bm, &cs})
        if (const double y = ContourHeightAt(*o, p.x); std::isfinite(y)) ys.push_back(y);
      const double median = MedianOfValues(ys);
      EXPECT_NEAR(pick(e).contour_px[i].y, median, 1e-9) << lid << " " << i;
      EXPECT_EQ(pick(e).contour_px[i].x, p.x);
      if (ys.size() < 2 || std::abs(p.x - a.iris.center_px.x) > 1.2 * a.iris.radius_px) continue;
      double largest = 0;
      for (double y : ys) largest = std::max(largest, std::abs(y - median));
      spread_r.push_back(largest / a.iris.radius_px);
    }
    // Their spread counts in the confidence; the lid's other figures stay
    // the photo's own reading's.
    ASSERT_FALSE(spread_r.empty()) << lid;
    std::sort(spread_r.begin(), spread_r.end());
    EXPECT_NEAR(pick(e).quality.readings_spread_r, spread_r[spread_r.size() / 2], 1e-12) << lid;
    EXPECT_EQ(pick(a).quality.readings_spread_r, -1) << lid;
    EXPECT_EQ(pick(e).quality.support, pick(a).quality.support) << lid;
    EXPECT_EQ(pick(e).quality.rescale_shift_r, pick(a).quality.rescale_shift_r) << lid;
    EXPECT_DOUBLE_EQ(pick(e).confidence, LidConfidence(pick(e).quality, e.iris.radius_px)) << lid;
    const cv::Point2d ct = (pick(c).tip_px + cv::Point2d(0.5, 0.5)) / 0.8 - cv::Point2d(0.5, 0.5);
    EXPECT_NEAR(pick(e).tip_px.x, MedianOfValues({pick(a).tip_px.x, w - pick(b).tip_px.x, ct.x}),
                1e-9);
    EXPECT_NEAR(pick(e).tip_px.y, MedianOfValues({pick(a).tip_px.y, pick(b).tip_px.y, ct.y}), 1e-9);
    // And the tip is within the rendered bar (0.15 mm) of the truth.
    const double truth_y = te[lid == 0 ? "upper" : "lower"]["tip_px"][1].get<double>() - tl.y;
    EXPECT_LT(std::abs(pick(e).tip_px.y - truth_y) * mm_per_px, 0.15) << lid;
  }
}

TEST(Measure, ClosedEyeIsNotMeasured) {
  // The iris is gone, so is the eye; the other eye is measured.
  const Rendered& r = Session();
  const cv::Mat grey = RightEyeShut(r);
  const PhotoMeasurement p = MeasurePhoto(grey, {*r.rois[0], *r.rois[1]}, {});
  EXPECT_FALSE(p.eyes[0].found && p.eyes[0].lids.upper.found && p.eyes[0].lids.lower.found);
  EXPECT_TRUE(p.eyes[1].found && p.eyes[1].lids.upper.found);
  // Without ROIs, the own locator finds no pair of irises; it takes the best
  // pair with one, so the open eye is still measured.
  MeasureOptions own;
  own.finder.locator = "own";
  const EyeLocation loc = LocateEyes(grey, own.finder);
  ASSERT_TRUE(loc.found) << loc.reason;
  EXPECT_NE(loc.method.find("one iris confirmed"), std::string::npos) << loc.method;
  const PhotoMeasurement a = MeasurePhoto(grey, {}, own);
  EXPECT_FALSE(a.eyes[0].found && a.eyes[0].lids.upper.found && a.eyes[0].lids.lower.found);
  ASSERT_TRUE(a.eyes[1].found) << a.eyes[1].reason;
  EXPECT_TRUE(a.eyes[1].lids.upper.found && a.eyes[1].lids.lower.found);
  EXPECT_LT(cv::norm(a.eyes[1].iris.center_px - p.eyes[1].iris.center_px), 1.0);
}

TEST(Measure, TooSmallAnEyeIsNotMeasurable) {
  // A fissure under min_fissure_px (photo px) gives no lid, with the height.
  const Rendered& r = Session();
  MeasureOptions o;
  o.min_fissure_px = 999;  // every fissure here is about 140 px
  const PhotoMeasurement p = MeasurePhoto(r.photos[0].grey, {*r.rois[0], *r.rois[1]}, o);
  for (const EyeMeasurement& eye : p.eyes) {
    ASSERT_TRUE(eye.found) << eye.reason;
    for (const LidMargin* m : {&eye.lids.upper, &eye.lids.lower}) {
      EXPECT_FALSE(m->found);
      EXPECT_NE(m->reason.find("eye too small to measure: fissure 1"), std::string::npos)
          << m->reason;
    }
  }
  // The same photo shrunk 20 times (fissure about 7 px): nothing made up.
  cv::Mat small;
  cv::resize(r.photos[0].grey, small, cv::Size(), 0.05, 0.05, cv::INTER_AREA);
  std::array<cv::Rect, 2> rois;
  for (size_t e = 0; e < 2; ++e) {
    const cv::Rect q = *r.rois[e];
    rois[e] = cv::Rect(q.x / 20, q.y / 20, q.width / 20, q.height / 20);
  }
  const PhotoMeasurement t = MeasurePhoto(small, rois, {});
  for (const EyeMeasurement& eye : t.eyes) {
    EXPECT_FALSE(eye.found && eye.lids.upper.found && eye.lids.lower.found);
    const std::string why = !eye.found              ? eye.reason
                            : !eye.lids.upper.found ? eye.lids.upper.reason
                                                    : eye.lids.lower.reason;
    EXPECT_FALSE(why.empty());
    std::printf("shrunk 20x: %s\n", why.c_str());
  }
}

TEST(Measure, LashMarginIsTheLashLineAndTheBandsLowerSide) {
  // margin "lash" moves the lower lid down by the band's offset (the wet
  // line's width, which the default takes off) and the upper lid up into the
  // lash line's dark band, by less than 0.3 mm.
  const Rendered& r = Session();
  const std::array<cv::Rect, 2> rois = {*r.rois[0], *r.rois[1]};
  MeasureOptions outer;
  outer.lids.margin = "lash";
  const PhotoMeasurement g = MeasurePhoto(r.photos[0].grey, rois, {});
  const PhotoMeasurement o = MeasurePhoto(r.photos[0].grey, rois, outer);
  for (size_t e = 0; e < 2; ++e) {
    const EyeLids& lg = g.eyes[e].lids;
    const EyeLids& lo = o.eyes[e].lids;
    ASSERT_TRUE(lg.lower.found && lo.lower.found) << lg.lower.reason << lo.lower.reason;
    ASSERT_TRUE(std::isfinite(lg.lower.band_px));
    const double up = lg.upper.tip_px.y - lo.upper.tip_px.y;
    EXPECT_GT(up, 0.5) << "eye " << e;
    EXPECT_LT(up, 0.3 * 14) << "eye " << e;
    EXPECT_EQ(lg.lower.band_px, lo.lower.band_px);
    const double down = lo.lower.tip_px.y - lg.lower.tip_px.y;
    std::printf("eye %zu: lash lower tip %.2f px below, band %.2f px; upper %.2f px above\n", e,
                down, lg.lower.band_px, up);
    EXPECT_GT(down, 0.5 * lg.lower.band_px);
    EXPECT_LT(down, 1.5 * lg.lower.band_px);
  }
  outer.lids.margin = "lashes";
  std::string why;
  EXPECT_FALSE(outer.IsValid(&why));
  EXPECT_NE(why.find("margin"), std::string::npos) << why;
}

TEST(Measure, OneEyeCloseUpIsFoundAndNamedAsTold) {
  // Each eye cut out of a rendered 0° photo (7 x 5 iris radii around it, as a
  // close-up frames it): found without a hint, named as --side says, the
  // other eye "not in the photo", and its tips where the truth is.
  const Rendered& r = Session();
  for (size_t e = 0; e < 2; ++e) {
    const OrderedJson& te = r.s.truth["images"][0]["eyes"][e == 0 ? "right" : "left"];
    const cv::Point2d c(te["pupil_px"][0].get<double>(), te["pupil_px"][1].get<double>());
    const double rad = te["iris_radius_px"].get<double>();
    const cv::Rect box = CloseUpBox(r, c, rad);
    const cv::Mat crop = r.photos[0].grey(box).clone();
    MeasureOptions named;
    named.finder.side = e == 0 ? "right" : "left";
    const PhotoMeasurement p = MeasurePhoto(crop, {}, named);
    EXPECT_EQ(p.side_source, "--side") << e;
    const EyeMeasurement& eye = p.eyes[e];
    ASSERT_TRUE(eye.found) << e << " " << p.eyes[0].reason << " / " << p.eyes[1].reason;
    EXPECT_FALSE(p.eyes[1 - e].found);
    EXPECT_EQ(p.eyes[1 - e].reason, "not in the photo");
    for (size_t l = 0; l < 2; ++l) {
      const LidMargin& m = l == 0 ? eye.lids.upper : eye.lids.lower;
      ASSERT_TRUE(m.found) << m.reason;
      const auto& tip = te[l == 0 ? "upper" : "lower"]["tip_px"];
      // 14 px/mm: 0.15 mm is 2.1 px.
      EXPECT_NEAR(m.tip_px.y + box.y, tip[1].get<double>(), 2.1) << e << " " << l;
    }
    // The medial canthus is toward the nose: image right for the right eye.
    EXPECT_EQ(eye.medial_canthus_px.x > eye.lateral_canthus_px.x, e == 0);
    // Without --side it is reported as the right eye, and said to be unknown.
    const PhotoMeasurement g = MeasurePhoto(crop, {}, {});
    EXPECT_EQ(g.side_source, kSideUnknown);
    EXPECT_EQ(g.eye_source, "one-eye close-up (iris)");
    EXPECT_TRUE(g.eyes[0].found);
    EXPECT_EQ(g.eyes[1].reason, "not in the photo");
  }
}

TEST(Measure, AOneEyeCloseUpTiltedPastACanthalTiltIsMeasuredTurned) {
  // The right eye's close-up of the rendered 0° photo, upright and with the
  // head rolled 15° either way (the photo turned about the iris centre before
  // the close-up is cut): a session of that photo alone (as measure --image
  // measures it) reads no roll upright, whose canthal line lies within an
  // upright eye's tilt (5°), and turned it measures the lids in the frame of
  // the canthal line, read to within that tilt of the upright line turned as
  // the photo was (lids traced level meet about halfway between the two, and
  // the line is read again in each frame while it moves by more). Each tip is
  // then the lid's extreme along that frame's vertical: turned back into the
  // upright photo, it lies as high as the truth's (a frame a few degrees off
  // moves a tip along its lid, hardly up or down).
  const Rendered& r = Session();
  const OrderedJson& te = r.s.truth["images"][0]["eyes"]["right"];
  const cv::Point2d c(te["pupil_px"][0].get<double>(), te["pupil_px"][1].get<double>());
  const double rad = te["iris_radius_px"].get<double>();
  const cv::Rect box = CloseUpBox(r, c, rad);
  double upright_deg = NAN;
  for (double turn_deg : {0.0, 15.0, -15.0}) {
    SCOPED_TRACE(turn_deg);
    // cv's angle turns the photo counter-clockwise on screen: the head's
    // horizontal then lies at -turn_deg in the photo (y down).
    const cv::Mat turn = cv::getRotationMatrix2D(c, turn_deg, 1.0);
    cv::Mat turned;
    cv::warpAffine(r.photos[0].grey, turned, turn, r.photos[0].grey.size(), cv::INTER_CUBIC,
                   cv::BORDER_REPLICATE);
    const SessionMeasurement m =
        MeasureSession({{"close-up.png", 0.0, "fit", turned(box).clone()}}, {}, nullptr);
    ASSERT_EQ(m.photos.size(), 1u);
    const PhotoMeasurement& p = m.photos[0];
    EXPECT_EQ(p.eye_source, "one-eye close-up (iris)");
    const EyeMeasurement& eye = p.eyes[kRight];
    ASSERT_TRUE(eye.found) << eye.reason;
    ASSERT_TRUE(eye.lids.upper.found && eye.lids.lower.found);
    const cv::Point2d d = eye.lids.canthus_px[1] - eye.lids.canthus_px[0];
    const double line_deg = std::atan2(d.y, d.x) * 180 / CV_PI;
    if (turn_deg == 0) {
      upright_deg = line_deg;
      EXPECT_LT(std::abs(line_deg), 5);
      EXPECT_EQ(m.head_roll_deg, 0);
      continue;
    }
    EXPECT_NEAR(m.head_roll_deg, upright_deg - turn_deg, 5);
    EXPECT_GT(std::abs(m.head_roll_deg), 5);
    const double a = turn_deg * CV_PI / 180;
    for (size_t l = 0; l < 2; ++l) {
      const LidMargin& lid = l == 0 ? eye.lids.upper : eye.lids.lower;
      ASSERT_TRUE(lid.found) << lid.reason;
      // The tip's height in the upright photo (the turn undone about c).
      const cv::Point2d q = lid.tip_px + cv::Point2d(box.tl()) - c;
      const double head_y = std::sin(a) * q.x + std::cos(a) * q.y;
      const auto& tip = te[l == 0 ? "upper" : "lower"]["tip_px"];
      // 14 px/mm: 0.15 mm is 2.1 px.
      EXPECT_NEAR(head_y, tip[1].get<double>() - c.y, 2.1) << l;
    }
  }
}

TEST(Measure, AnEyesLidsTracedAgainWithItsOwnOptionsAreTheSame) {
  // A turned close-up's lids are traced again in the head's frame with the
  // eye and iris as found (RemeasureCloseUp). With the options the photo was
  // measured with, that gives back the same lids: on the close-up as it is,
  // and enlarged 5 times, measured on a reduced copy (max_eye_width_px) whose
  // pixels the iris is mapped into and the lids back out of.
  const CloseUp cu = RightEyeCloseUp(Session());
  const MeasureOptions options;
  for (double zoom : {1.0, 5.0}) {
    SCOPED_TRACE(zoom);
    cv::Mat img;
    cv::resize(cu.crop, img, cv::Size(), zoom, zoom, cv::INTER_CUBIC);
    const PhotoMeasurement p = MeasurePhoto(img, {}, options);
    ASSERT_FALSE(p.side_source.empty());  // read as a close-up of one eye
    const EyeMeasurement& eye = p.eyes[kRight];
    ASSERT_TRUE(eye.found) << eye.reason;
    ASSERT_TRUE(eye.lids.upper.found && eye.lids.lower.found);
    if (zoom > 1) {
      ASSERT_GT(eye.roi.width, options.max_eye_width_px);
    }
    PhotoMeasurement again = p;
    detail::RemeasureCloseUp(img, options, &again);
    const EyeMeasurement& e2 = again.eyes[kRight];
    ASSERT_TRUE(e2.found);
    EXPECT_FALSE(again.eyes[kLeft].found);
    const double tol_px = 1e-6 * zoom;
    EXPECT_NEAR(cv::norm(e2.iris.center_px - eye.iris.center_px), 0, tol_px);
    EXPECT_NEAR(cv::norm(e2.medial_canthus_px - eye.medial_canthus_px), 0, tol_px);
    EXPECT_NEAR(cv::norm(e2.lateral_canthus_px - eye.lateral_canthus_px), 0, tol_px);
    for (size_t l = 0; l < 2; ++l) {
      const LidMargin& a = l == 0 ? eye.lids.upper : eye.lids.lower;
      const LidMargin& b = l == 0 ? e2.lids.upper : e2.lids.lower;
      ASSERT_TRUE(b.found) << b.reason;
      EXPECT_NEAR(cv::norm(b.tip_px - a.tip_px), 0, tol_px) << l;
      EXPECT_NEAR(b.confidence, a.confidence, 1e-9) << l;
      ASSERT_EQ(b.contour_px.size(), a.contour_px.size()) << l;
      double worst = 0;
      for (size_t i = 0; i < a.contour_px.size(); ++i)
        worst = std::max(worst, cv::norm(b.contour_px[i] - a.contour_px[i]));
      EXPECT_NEAR(worst, 0, tol_px) << l;
    }
  }
}

TEST(Measure, ARolledOneEyeCloseUpSessionGivesItsDisplacementsInTheHeadsAxes) {
  // Every photo of the rendered session cut to the right eye's close-up
  // (CloseUpBox of the 0° photo), upright and with the head rolled 15° (each
  // photo turned about the 0° photo's iris centre first), on one board plane
  // of the photos' scale: the rolled session's displacements are given in the
  // head's axes its canthal line gives (head_roll_deg), not in axes taken from
  // a pupil line the close-up does not show, nor in the image's: their
  // heights are the upright session's within 0.1 mm (twice the bar: the roll
  // is read to within 5°, and a frame that far off moves each tip along its
  // lid, its x by up to 2 mm here, its height by up to 0.08 mm).
  const Rendered& r = Session();
  const OrderedJson& te = r.s.truth["images"][0]["eyes"]["right"];
  const cv::Point2d c(te["pupil_px"][0].get<double>(), te["pupil_px"][1].get<double>());
  const cv::Rect box = CloseUpBox(r, c, te["iris_radius_px"].get<double>());
  const calib::PlaneMm full = TruthPlane(r);
  const double mm_per_px = cv::norm(full.FromPx(c + cv::Point2d(1, 0)) - full.FromPx(c));
  const calib::PlaneMm plane(cv::Matx33d(mm_per_px, 0, 0, 0, mm_per_px, 0, 0, 0, 1),
                             cv::Point2d(box.width / 2.0, box.height / 2.0));
  std::array<SessionMeasurement, 2> m;
  for (size_t k = 0; k < 2; ++k) {
    std::vector<SessionPhoto> photos;
    for (const SessionPhoto& p : r.photos) {
      cv::Mat grey = p.grey;
      if (k == 1)
        cv::warpAffine(p.grey, grey, cv::getRotationMatrix2D(c, 15.0, 1.0), p.grey.size(),
                       cv::INTER_CUBIC, cv::BORDER_REPLICATE);
      photos.push_back({p.file, p.gaze_deg, p.role, grey(box).clone()});
    }
    m[k] = MeasureSession(photos, {}, &plane);
  }
  EXPECT_EQ(m[0].head_roll_deg, 0);
  EXPECT_LT(m[1].head_roll_deg, -5);
  ASSERT_EQ(m[0].displacements.size(), m[1].displacements.size());
  size_t compared = 0;
  for (size_t i = 0; i < m[0].displacements.size(); ++i) {
    const Displacement &a = m[0].displacements[i], &b = m[1].displacements[i];
    ASSERT_EQ(a.gaze_deg, b.gaze_deg);
    for (size_t l = 0; l < 2; ++l) {
      const auto &da = a.mm[kRight][l], &db = b.mm[kRight][l];
      ASSERT_TRUE(da && db) << a.gaze_deg << " " << l << " " << a.reason[kRight][l] << " / "
                            << b.reason[kRight][l];
      EXPECT_NEAR(db->y, da->y, 0.1) << a.gaze_deg << " " << l;
      ++compared;
    }
  }
  EXPECT_GE(compared, 4u);
}

// The right eye's close-up (CloseUpBox) in photo `file` of a greyscale session
// at 22 px/mm (as the clinical close-ups are) of seed 301 with a light grey
// iris and the given eye shape: whether measure finds its iris, within 0.1 R
// of the truth in centre and radius.
void ExpectCloseUpIris(const char* shape, const char* file) {
  SCOPED_TRACE(std::string(shape) + " " + file);
  render::SessionSpec spec;
  spec.seed = 301;
  spec.camera.px_per_mm = 22;
  spec.face.eye_shape = shape;
  spec.face.iris_colour = "grey";
  spec.face.skin_creases = 0.6;
  spec.effects.greyscale = true;
  const Rendered r = Render(spec);
  size_t k = 0;
  const OrderedJson& images = r.s.truth["images"];
  while (k < images.size() && images[k]["file"].get<std::string>() != file) ++k;
  ASSERT_LT(k, images.size()) << "no photo " << file;
  const CloseUp up = RightEyeCloseUp(r, k);
  const PhotoMeasurement p = MeasurePhoto(up.crop, {}, {});
  ASSERT_TRUE(p.eyes[0].found) << p.eyes[0].reason;
  EXPECT_EQ(p.eye_source, "one-eye close-up (iris)");
  EXPECT_LT(cv::norm(p.eyes[0].iris.center_px - up.center), 0.1 * up.radius);
  EXPECT_NEAR(p.eyes[0].iris.radius_px, up.radius, 0.1 * up.radius);
}

TEST(Measure, ALargeIrisInANarrowFissureIsFoundInAOneEyeCloseUp) {
  // A narrow eye (the lids cover much of the iris) at 7.5° down gaze. Every
  // edge voting for the centre, the lids' long edges pulled the vote off the
  // iris, and a circle 0.33 R off it was taken; the sides' vote finds it
  // (IrisOptions::side_votes).
  ExpectCloseUpIris("narrow", "gaze_dn07p5.jpg");
  // A ptotic eye at 0°: the grey ring just outside the iris, read within 45°
  // of the horizontal, lay half on the lids' skin, was no brighter than the
  // iris round the large pupil, and the iris was taken for the lids' outline
  // (SideRingGrey reads within 20°).
  ExpectCloseUpIris("ptotic", "gaze_000.jpg");
}

TEST(Measure, AOneEyeCloseUpWhosePupilPairsWithADarkSpotIsStillACloseUp) {
  // A close-up of one eye (as above) with a dark spot ringed by brighter skin
  // painted in its lateral corner, as a clinical close-up's canthus or a mole
  // gives: the pupil and the spot are a pair of dark discs of one size at a
  // plausible eye distance, each with a limbus-like edge. The eye is the
  // close-up's iris, whose pupil the pair's first "iris" is.
  const Rendered& r = Session();
  const OrderedJson& te = r.s.truth["images"][0]["eyes"]["right"];
  const cv::Point2d c(te["pupil_px"][0].get<double>(), te["pupil_px"][1].get<double>());
  const double rad = te["iris_radius_px"].get<double>();
  const OrderedJson& subject = r.s.truth["subject"]["right"];
  const double pupil =
      subject["pupil_radius_mm"].get<double>() / subject["iris_radius_mm"].get<double>() * rad;
  const cv::Rect box = CloseUpBox(r, c, rad);
  cv::Mat crop = r.photos[0].grey(box).clone();
  const cv::Point spot(static_cast<int>(c.x - box.x - 2.6 * rad), static_cast<int>(c.y - box.y));
  cv::circle(crop, spot, static_cast<int>(2 * pupil), cv::Scalar(190), cv::FILLED, cv::LINE_AA);
  cv::circle(crop, spot, static_cast<int>(pupil), cv::Scalar(15), cv::FILLED, cv::LINE_AA);
  cv::GaussianBlur(crop, crop, cv::Size(0, 0), 1.0);
  EyeFinderOptions o;
  o.locator = "own";
  const EyeLocation loc = LocateEyes(crop, o);
  ASSERT_TRUE(loc.found) << loc.reason;
  EXPECT_TRUE(loc.one_eye) << loc.method << " " << loc.center_px[0] << " " << loc.center_px[1]
                           << " " << c - cv::Point2d(box.tl()) << " " << rad;
  EXPECT_LT(cv::norm(loc.center_px[0] + cv::Point2d(box.tl()) - c), 0.1 * rad) << loc.method;
}

TEST(Measure, APairOfDarkSpotsInACloseUpLeavesTheCloseUpToBeMeasured) {
  // A close-up of one eye (as above) with two dark spots painted on the lid
  // skin above it, three iris radii apart: a pair of dark discs of one size at
  // a plausible eye distance, each with a limbus-like edge, and no face to
  // place them. The locator keeps the pair but also offers the close-up of
  // the eye, which frames both spots, for MeasurePhoto to measure (the
  // reading with more lids wins, the close-up's on a tie).
  CloseUp up = RightEyeCloseUp(Session());
  cv::Mat& crop = up.crop;
  const cv::Point2d cc = up.center;
  const double rad = up.radius;
  for (double side : {-1.0, 1.0}) {
    const cv::Point spot(static_cast<int>(cc.x + side * 1.5 * rad),
                         static_cast<int>(cc.y - 2.0 * rad));
    cv::circle(crop, spot, static_cast<int>(0.5 * rad), cv::Scalar(190), cv::FILLED, cv::LINE_AA);
    cv::circle(crop, spot, static_cast<int>(0.3 * rad), cv::Scalar(15), cv::FILLED, cv::LINE_AA);
  }
  cv::GaussianBlur(crop, crop, cv::Size(0, 0), 1.0);
  EyeFinderOptions o;
  o.locator = "own";
  const EyeLocation loc = LocateEyes(crop, o);
  ASSERT_TRUE(loc.found) << loc.reason;
  EXPECT_FALSE(loc.face_seen);
  ASSERT_GT(loc.close_up_roi.area(), 0) << loc.method;
  EXPECT_TRUE(loc.close_up_roi.contains(cc));
  EXPECT_TRUE(loc.close_up_holds_pair);
  EXPECT_NEAR(loc.close_up_radius_px, rad, 0.1 * rad);
}

TEST(Measure, TwoSmallDarkSpotsBesideACloseUpsIrisAreNotAPairOfEyes) {
  // A close-up of one eye (as above) with two small dark spots ringed by
  // brighter skin on the brow above it, three iris radii apart, oval so that
  // fewer of their rays fit a circle than of the iris's (a mole's or a lash
  // clump's edge is not a clean circle): a pair of dark discs of one size at
  // a face's eye distance for their radius, each with a limbus-like edge. The
  // eye's iris is over twice their size and as clear: it is the eye, and the
  // photo a close-up.
  CloseUp up = RightEyeCloseUp(Session());
  cv::Mat& crop = up.crop;
  const cv::Point2d cc = up.center;
  const double rad = up.radius;
  for (double side : {-1.0, 1.0}) {
    const cv::Point spot(static_cast<int>(cc.x + side * 1.5 * rad),
                         static_cast<int>(cc.y - 2.1 * rad));
    cv::circle(crop, spot, static_cast<int>(0.45 * rad), cv::Scalar(190), cv::FILLED, cv::LINE_AA);
    cv::ellipse(crop, spot, cv::Size(static_cast<int>(0.24 * rad), static_cast<int>(0.19 * rad)),
                side * 40, 0, 360, cv::Scalar(30), cv::FILLED, cv::LINE_AA);
  }
  cv::GaussianBlur(crop, crop, cv::Size(0, 0), 1.0);
  EyeFinderOptions o;
  o.locator = "own";
  const EyeLocation loc = LocateEyes(crop, o);
  ASSERT_TRUE(loc.found) << loc.reason;
  EXPECT_TRUE(loc.one_eye) << loc.method;
  EXPECT_LT(cv::norm(loc.center_px[0] - cc), 0.1 * rad) << loc.method;
  EXPECT_NEAR(loc.close_up_radius_px, rad, 0.15 * rad);
}

TEST(Measure, ALightIrisInACloseUpIsTheIrisNotItsInnerRing) {
  // A drawn close-up of one eye: a light iris (radius 80 px) with a soft limbus
  // and a darker inner zone (the collarette, 0.55 of its radius) round a black
  // pupil, in an almond fissure under a dark lash line. The inner zone's edge
  // is the strongest circle in the eye's region; the locator finds the iris
  // round it, and the iris measured is that one, with both lids.
  const int w = 640, h = 440;
  const cv::Point2d c(320, 220);
  const double radius = 80;
  std::vector<cv::Point> fissure;
  for (int x = -192; x <= 192; ++x)
    fissure.emplace_back(c.x + x, c.y + 20 - 76 * (1 - x * x / (192.0 * 192)));
  for (int x = 192; x >= -192; --x)
    fissure.emplace_back(c.x + x, c.y + 20 + 60 * (1 - x * x / (192.0 * 192)));
  cv::Mat in_iris = cv::Mat::zeros(h, w, CV_32F);
  cv::circle(in_iris, c, static_cast<int>(radius), cv::Scalar(1), cv::FILLED, cv::LINE_AA);
  cv::GaussianBlur(in_iris, in_iris, cv::Size(0, 0), 5);
  cv::Mat globe = 205 * (1 - in_iris) + 150 * in_iris;
  cv::circle(globe, c, static_cast<int>(0.55 * radius), cv::Scalar(80), cv::FILLED, cv::LINE_AA);
  cv::circle(globe, c, 26, cv::Scalar(20), cv::FILLED, cv::LINE_AA);
  cv::Mat globe8, mask = cv::Mat::zeros(h, w, CV_8U);
  globe.convertTo(globe8, CV_8U);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{fissure}, cv::Scalar(255));
  cv::Mat photo(h, w, CV_8U, cv::Scalar(150));
  globe8.copyTo(photo, mask);
  const std::vector<cv::Point> upper(fissure.begin(), fissure.begin() + 385);
  cv::polylines(photo, std::vector<std::vector<cv::Point>>{upper}, false, cv::Scalar(40), 5,
                cv::LINE_AA);
  cv::GaussianBlur(photo, photo, cv::Size(0, 0), 1.0);
  const PhotoMeasurement p = MeasurePhoto(photo, {}, {});
  const EyeMeasurement& eye = p.eyes[0];
  ASSERT_TRUE(eye.found) << eye.reason;
  EXPECT_NEAR(eye.iris.radius_px, radius, 3);
  EXPECT_LT(cv::norm(eye.iris.center_px - c), 2);
  EXPECT_TRUE(eye.lids.upper.found) << eye.lids.upper.reason;
  EXPECT_TRUE(eye.lids.lower.found) << eye.lids.lower.reason;
}

TEST(Measure, AnEyeRegionPhotoIsNotTakenForACloseUp) {
  // Both eyes looking 15 degrees down, at 8 and 6 px/mm. At seed 4, 8 px/mm,
  // the lids' and lashes' outline round an iris (about 2.3 iris radii) fits a
  // circle on under half the rays and, with its larger radius, outweighs the
  // iris in the close-up search; outside it lies skin no brighter than the
  // sclera outside the limbus, so it is not an iris round a pupil; nor, at
  // 6 px/mm (seeds 2 and 3), is an iris of the pair inside such an outline
  // that iris's pupil. Each time the pair is measured.
  for (const auto& [seed, px_per_mm] : {std::pair{4, 8.0}, {2, 6.0}, {3, 6.0}}) {
    render::SessionSpec spec;
    spec.seed = static_cast<std::uint64_t>(seed);
    spec.camera.px_per_mm = px_per_mm;
    spec.supersamples = 13;
    const Rendered r = Render(spec);
    for (const auto& photo : r.photos) {
      if (photo.gaze_deg != -15) continue;
      EyeFinderOptions o;
      o.locator = "own";
      const EyeLocation loc = LocateEyes(photo.grey, o);
      ASSERT_TRUE(loc.found) << seed << " " << loc.reason;
      EXPECT_FALSE(loc.one_eye) << seed << " " << loc.method;
      const PhotoMeasurement m = MeasurePhoto(photo.grey, {}, {});
      const OrderedJson* truth = nullptr;
      for (const OrderedJson& t : r.s.truth["images"])
        if (t["file"] == photo.file) truth = &t;
      ASSERT_NE(truth, nullptr);
      for (size_t e = 0; e < 2; ++e) {
        const OrderedJson& te = (*truth)["eyes"][e == 0 ? "right" : "left"];
        ASSERT_TRUE(m.eyes[e].found) << seed << " " << e << " " << m.eyes[e].reason;
        const double rad = te["iris_radius_px"].get<double>();
        EXPECT_NEAR(m.eyes[e].iris.radius_px, rad, 0.1 * rad) << seed << " " << e;
      }
    }
  }
}

TEST(Measure, TwoIrisesOfVeryDifferentSizeDropTheImplausibleOne) {
  // The left eye's region shrunk to half in place: its iris is half the right
  // one's, and the eyes' distance is about 21 of its radii (10.8 for a face).
  const Rendered& r = Session();
  cv::Mat grey = r.photos[0].grey.clone();
  const cv::Rect q = *r.rois[1];
  cv::Mat half;
  cv::resize(grey(q), half, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  grey(q).setTo(cv::mean(grey(q)));
  half.copyTo(grey(cv::Rect(q.x + q.width / 4, q.y + q.height / 4, half.cols, half.rows)));
  const PhotoMeasurement p = MeasurePhoto(grey, {*r.rois[0], q}, {});
  EXPECT_TRUE(p.eyes[0].found && p.eyes[0].lids.upper.found) << p.eyes[0].reason;
  EXPECT_FALSE(p.eyes[1].found);
  EXPECT_NE(p.eyes[1].reason.find("iris not plausible: radius"), std::string::npos)
      << p.eyes[1].reason;
  EXPECT_FALSE(p.eyes[1].lids.upper.found || p.eyes[1].lids.lower.found);
  // A ratio allowed up to 3 keeps both.
  MeasureOptions loose;
  loose.max_iris_ratio = 3;
  const PhotoMeasurement k = MeasurePhoto(grey, {*r.rois[0], q}, loose);
  EXPECT_TRUE(k.eyes[1].found) << k.eyes[1].reason;
}

// An eye drawn to scale, iris radius 60 px at (240, 180), blurred by 1.5 px:
// `grey(y, upper, lower, d, u)` gives each pixel's grey from its row, the
// upper margin's row `upper_r` iris radii above the centre (a parabola), the
// lower margin's row, its distance from the iris centre and its column from
// the centre's.
template <typename Grey>
cv::Mat DrawnEyeOf(double upper_r, Grey grey_at) {
  constexpr double kR = 60, kCx = 240, kCy = 180;
  cv::Mat img(360, 480, CV_32F);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const double u = x - kCx;
      const double upper = kCy - upper_r * kR + 0.0008 * u * u;
      const double lower = kCy + kR - 0.001484 * u * u - 0.1 * kR * u * u / 28900;
      img.at<float>(y, x) =
          static_cast<float>(grey_at(y, upper, lower, std::hypot(u, y - kCy) / kR, u));
    }
  }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5);
  cv::Mat grey;
  img.convertTo(grey, CV_8U);
  return grey;
}

// The iris DrawnEyeOf draws, as found.
IrisResult DrawnIris() {
  IrisResult iris;
  iris.found = true;
  iris.center_px = cv::Point2d(240, 180);
  iris.radius_px = 60;
  return iris;
}

// A ptotic eye: the upper margin (with its lash line) `upper_r` (0.3) iris
// radii above the iris centre, just over a pupil of `pupil_r` (0.15) radii,
// and a lid crease 0.95 R above the centre (a 4 px line of `crease_grey` on
// skin of 165).
cv::Mat PtoticEye(double crease_grey, double upper_r = 0.3, double pupil_r = 0.15,
                  bool lash_line = true) {
  return DrawnEyeOf(upper_r, [&](int y, double upper, double lower, double d_r, double u) {
    const double crease = 180 - 0.95 * 60 + 0.0008 * u * u;
    double v = 165;  // skin
    if (std::abs(y - crease) < 2) v = crease_grey;
    if (lash_line && y >= upper - 4 && y < upper) v = 60;
    if (y >= upper && y <= lower) v = d_r < pupil_r ? 30 : d_r < 1 ? 90 : 215;
    return v;
  });
}

// The upper margin's height prior is flat from the typical lid
// (upper_typical_r) down to upper_ptotic_r: a ptotic lid is found below its
// crease, and its height is reported as typical (height_z 0), where a prior
// centred on the typical lid alone puts it a spread off.
TEST(Measure, APtoticUpperLidIsFoundBelowItsCrease) {
  const IrisResult iris = DrawnIris();
  const cv::Mat grey = PtoticEye(140);
  const EyeLids lids = FindLids(grey, iris);
  ASSERT_TRUE(lids.upper.found) << lids.upper.reason;
  EXPECT_NEAR(lids.upper.pupil_line_px.y, 162, 2);
  EXPECT_EQ(lids.upper.quality.height_z, 0);
  LidOptions centred;
  centred.upper_ptotic_r = centred.upper_typical_r;
  const EyeLids old = FindLids(grey, iris, centred);
  ASSERT_TRUE(old.upper.found) << old.upper.reason;
  EXPECT_GT(old.upper.quality.height_z, 0.9);
  // Below the pupil's top the prior falls off again.
  LidOptions high;
  high.upper_ptotic_r = -0.5;
  EXPECT_GT(FindLids(grey, iris, high).upper.quality.height_z, 0.4);
}

// A lid drooping over the pupil (its outline not seen) is found there, also
// with the camera's catchlight just under it: the pupil's disc keeps the lid's
// bright-above edge but not the catchlight's. A lid as low as the iris centre
// (severe ptosis: on the clinical photos one lid in twenty lies within 0.1 R of
// the centre or below it) is doubted, not refused.
TEST(Measure, AnUpperLidOverThePupilIsFoundThere) {
  const IrisResult iris = DrawnIris();
  for (double upper_r : {0.15, 0.05}) {
    for (bool catchlight : {false, true}) {
      SCOPED_TRACE(::testing::Message() << upper_r << (catchlight ? " with a catchlight" : ""));
      cv::Mat grey = PtoticEye(165, upper_r, 0.35, false);
      if (catchlight) {
        cv::circle(grey, cv::Point(236, static_cast<int>(std::lround(187 - upper_r * 60))), 5,
                   cv::Scalar(250), cv::FILLED, cv::LINE_AA);
        cv::GaussianBlur(grey, grey, cv::Size(0, 0), 1.0);
      }
      const EyeLids lids = FindLids(grey, iris);
      ASSERT_TRUE(lids.upper.found) << lids.upper.reason;
      EXPECT_NEAR(lids.upper.pupil_line_px.y, 180 - upper_r * 60, 1.5);
      EXPECT_TRUE(lids.upper.doubt.empty()) << lids.upper.doubt;
    }
  }
  const EyeLids low = FindLids(PtoticEye(165, -0.1, 0.35, false), iris);
  ASSERT_TRUE(low.upper.found) << low.upper.reason;
  EXPECT_NEAR(low.upper.pupil_line_px.y, 186, 1.5);
  EXPECT_NE(low.upper.doubt.find("below the iris centre"), std::string::npos) << low.upper.doubt;
  EXPECT_LT(low.upper.quality.plausibility, 0.7);
}

// Between its two limbus crossings the upper lid bulges up from their chord
// and never sags below it. An open eye (margin 0.6 R above the iris centre,
// a faint lash line over the iris) with a glare streak over the iris 0.17-0.33
// R above the centre, whose edges are far stronger than the margin's: the
// upper lid is the margin, not the streak's top or bottom.
TEST(Measure, TheUpperLidOverTheIrisLiesAboveTheChordOfItsCrossings) {
  const IrisResult iris = DrawnIris();
  const cv::Mat grey = DrawnEyeOf(0.6, [&](int y, double upper, double lower, double d_r, double) {
    double v = 165;  // skin
    if (y >= upper - 4 && y < upper) v = 70;
    if (y >= upper && y <= lower) v = d_r < 0.2 ? 30 : d_r < 1 ? 90 : 215;
    if (d_r < 0.8 && d_r >= 0.2 && y >= 160 && y < 170 && y >= upper) v = 235;
    return v;
  });
  const EyeLids lids = FindLids(grey, iris);
  ASSERT_TRUE(lids.upper.found) << lids.upper.reason;
  EXPECT_NEAR(lids.upper.pupil_line_px.y, 144, 1.5);
}

// An open eye: the upper margin 0.6 R above the iris centre, lid skin (165)
// above it. With `lash_band`, an 8 px lash band (40) lies between the skin and
// the globe across the lid; without it, the lid's shadow darkens the iris's
// top (8 px, 40) under the margin, and beside the iris the skin meets the
// sclera.
cv::Mat ShadowedIrisEye(bool lash_band) {
  return DrawnEyeOf(0.6, [&](int y, double upper, double lower, double d_r, double) {
    double v = 165;  // skin
    if (lash_band && y >= upper - 8 && y < upper) v = 40;
    if (y >= upper && y <= lower) v = d_r < 0.2 ? 30 : d_r < 1 ? 90 : 215;
    if (!lash_band && y >= upper && y < upper + 8 && d_r < 1) v = 40;
    return v;
  });
}

// Over the iris a bright-above edge with a dark band below is the top of the
// lash band when that band is seen beside the iris, and the margin itself when
// it is not (the iris's top in the lid's shadow): both lids' margins are at
// 144 px on the pupil line.
TEST(Measure, TheTopOfADarkBandOverTheIrisIsTheMarginOnlyWithNoLashBandBesideIt) {
  const IrisResult iris = DrawnIris();
  for (bool lash_band : {false, true}) {
    SCOPED_TRACE(lash_band ? "lash band" : "shadowed iris");
    const EyeLids lids = FindLids(ShadowedIrisEye(lash_band), iris);
    ASSERT_TRUE(lids.upper.found) << lids.upper.reason;
    EXPECT_NEAR(lids.upper.pupil_line_px.y, 144, 1.5);
  }
}

TEST(Measure, LidsBeyondAnOpenEyesLimitsAreDoubted) {
  // With the true iris the lids are found, and not doubted. With an iris a
  // third as big (as a tiny or blurred real eye can give), the upper lid found
  // lies far more than 1.2 of that radius above its centre, and the fissure is
  // far more than 2.4 of it tall: the lids are kept, doubted, with a confidence
  // that the low-confidence warning fires on.
  const Rendered& r = Session();
  const OrderedJson& te = r.s.truth["images"][0]["eyes"]["right"];
  IrisResult iris;
  iris.found = true;
  iris.center_px = cv::Point2d(te["pupil_px"][0].get<double>(), te["pupil_px"][1].get<double>());
  iris.radius_px = te["iris_radius_px"].get<double>();
  const EyeLids good = FindLids(r.photos[0].grey, iris);
  ASSERT_TRUE(good.upper.found && good.lower.found) << good.upper.reason << good.lower.reason;
  EXPECT_TRUE(good.upper.doubt.empty() && good.lower.doubt.empty()) << good.upper.doubt;
  EXPECT_EQ(good.upper.quality.plausibility, 1.0);
  iris.radius_px /= 3;
  const EyeLids bad = FindLids(r.photos[0].grey, iris);
  ASSERT_TRUE(bad.upper.found && bad.lower.found) << bad.upper.reason << bad.lower.reason;
  EXPECT_NE(bad.upper.doubt.find("the upper lid found lies"), std::string::npos) << bad.upper.doubt;
  for (const LidMargin* m : {&bad.upper, &bad.lower}) {
    EXPECT_NE(m->doubt.find("the fissure found is"), std::string::npos) << m->doubt;
    EXPECT_LT(m->quality.plausibility, kLowConfidence);
    EXPECT_LT(m->confidence, kLowConfidence);
  }
}

// A retracted, wide-open eye (sclera above and below the iris) lies beyond
// max_upper_above_r and max_fissure_r; the sclera seen between the limbus and
// the lids keeps it from being doubted, and its lids are where the truth says.
// Without that exception (the retracted limits held at the plain ones) it is
// doubted, and the doubt says sclera was seen.
TEST(Measure, AWideOpenEyeWithScleraAboveTheIrisIsMeasured) {
  render::SessionSpec spec;
  spec.seed = 501;
  spec.face.eye_shape = "wide";
  spec.fit_gaze_deg = {0, -15};
  spec.validation_gaze_deg = {};
  spec.supersamples = 34;
  const Rendered r = Render(spec);
  ASSERT_EQ(r.photos.size(), 2u);
  const OrderedJson& te = r.s.truth["images"][1]["eyes"]["left"];  // −15°
  IrisResult iris;
  iris.found = true;
  iris.center_px = cv::Point2d(te["pupil_px"][0].get<double>(), te["pupil_px"][1].get<double>());
  iris.radius_px = te["iris_radius_px"].get<double>();
  const double upper_above_r =
      (iris.center_px.y - te["upper"]["tip_px"][1].get<double>()) / iris.radius_px;
  EXPECT_GT(upper_above_r, LidOptions().max_upper_above_r) << "the render is not wide open";
  const EyeLids lids = FindLids(r.photos[1].grey, iris);
  ASSERT_TRUE(lids.upper.found && lids.lower.found) << lids.upper.reason;
  EXPECT_NEAR(lids.upper.tip_px.y, te["upper"]["tip_px"][1].get<double>(), 0.5);
  // The lower lid over sclera below the iris is measured less well (1.3 px,
  // 0.1 mm, here): within the 0.15 mm.
  EXPECT_NEAR(lids.lower.tip_px.y, te["lower"]["tip_px"][1].get<double>(), 0.15 * 14);
  EXPECT_TRUE(lids.upper.doubt.empty()) << lids.upper.doubt;
  LidOptions plain;
  plain.retracted_upper_above_r = plain.max_upper_above_r;
  plain.retracted_fissure_r = plain.max_fissure_r;
  const EyeLids doubted = FindLids(r.photos[1].grey, iris, plain);
  ASSERT_TRUE(doubted.upper.found) << doubted.upper.reason;
  EXPECT_NE(doubted.upper.doubt.find(", sclera above the iris"), std::string::npos)
      << doubted.upper.doubt;
  EXPECT_LT(doubted.upper.quality.plausibility, 1.0);
  EXPECT_LT(doubted.upper.confidence, lids.upper.confidence);
}

// A wide-open eye (sclera below the iris, a fissure 2.47 iris radii tall at
// +15°) behind glasses whose reflection crosses the pupil, with a dark iris, a
// soft limbus, liner and creases: both lids are measured and neither is
// doubted. (The sclera check that keeps such a fissure reads the pupil's
// darkest part, which the reflection does not reach: lid_plausibility_test
// holds that on a drawn eye. Seed 500's varied look, which this scene
// copies, now draws an arched upper lid too.)
TEST(Measure, ATallFissureIsKeptWhenAReflectionCrossesThePupil) {
  render::SessionSpec spec;
  spec.seed = 501;
  spec.camera.px_per_mm = 14;
  spec.face.eye_shape = "wide";
  spec.face.iris_colour = "dark";
  spec.face.limbus_softness = 0.76;
  spec.face.eyeliner = 0.56;
  spec.face.skin_creases = 0.21;
  spec.face.glasses_glare = 0.35;
  spec.fit_gaze_deg = {0, 15};
  spec.validation_gaze_deg = {};
  const Rendered r = Render(spec);
  ASSERT_EQ(r.photos.size(), 2u);
  const OrderedJson& te = r.s.truth["images"][1]["eyes"]["right"];  // +15°
  ASSERT_GT(r.s.truth["appearance"]["glasses_glare"].get<double>(), 0.3);
  const double upper = te["upper"]["tip_px"][1].get<double>();
  const double lower = te["lower"]["tip_px"][1].get<double>();
  EXPECT_GT((lower - upper) / te["iris_radius_px"].get<double>(), LidOptions().max_fissure_r)
      << "not that tall";
  const PhotoMeasurement m = MeasurePhoto(r.photos[1].grey, {*r.rois[0], *r.rois[1]}, {});
  const EyeLids& lids = m.eyes[kRight].lids;
  ASSERT_TRUE(lids.upper.found && lids.lower.found) << lids.upper.reason;
  EXPECT_NEAR(lids.upper.tip_px.y, upper, 0.15 * 14);
  // The lower lid over the sclera under the reflection comes out 2.7 px
  // (0.19 mm) low here: over the 0.15 mm, held to 0.25 mm.
  EXPECT_NEAR(lids.lower.tip_px.y, lower, 0.25 * 14);
  EXPECT_TRUE(lids.upper.doubt.empty()) << lids.upper.doubt;
  EXPECT_TRUE(lids.lower.doubt.empty()) << lids.lower.doubt;
}

// A session rendered from `spec` with the bench's 0.3 mm head motion
// (bench/measure_accuracy) and measured with its ROIs: the lower tip's
// vertical error (measured − true, px) of `eye` in the photo at `gaze_deg`;
// NAN, with a failure, when there is none.
double LowerTipErrorPx(render::SessionSpec spec, double gaze_deg, size_t eye) {
  spec.head_motion_mm = 0.3;
  const Rendered r = Render(spec);
  size_t i = 0;
  while (i < r.photos.size() && r.photos[i].gaze_deg != gaze_deg) ++i;
  if (i == r.photos.size()) {
    ADD_FAILURE() << "no photo at " << gaze_deg << " deg";
    return NAN;
  }
  const OrderedJson& te = r.s.truth["images"][i]["eyes"][eye == kRight ? "right" : "left"];
  const SessionMeasurement m = MeasureSession(r.photos, r.rois, nullptr);
  const LidMargin& lower = m.photos[i].eyes[eye].lids.lower;
  if (!lower.found) {
    ADD_FAILURE() << "lower lid not found: " << lower.reason;
    return NAN;
  }
  return lower.tip_px.y - te["lower"]["tip_px"][1].get<double>();
}

// A narrow eye at −15° (seed 501): the lower lid covers the left pupil's
// bottom. The pupil's disc keeps the lid's edge there; left out, the margin
// left the lid for the iris's pattern beside the pupil, 5.4 px (0.38 mm) high
// at the tip.
TEST(Measure, ANarrowEyesLowerLidOverThePupilAtDownGaze) {
  render::SessionSpec spec;
  spec.seed = 501;
  spec.face.eye_shape = "narrow";
  EXPECT_LT(std::abs(LowerTipErrorPx(spec, -15, kLeft)), 0.1 * 14);
}

// At 20° side gaze and +7.5° (seed 501) the right iris lies 3.3 R from the
// lateral canthus, past the search's reach (3.2 R): the fissure template's
// canthus may lie past it. Held inside, the template closed both lids on the
// sclera 1.7 R out, and the lower tip, cut short there, came out 5.8 px
// (0.42 mm) high.
TEST(Measure, AtSideGazeTheFarCanthusMayLiePastTheSearchsReach) {
  render::SessionSpec spec;
  spec.seed = 501;
  spec.face.side_gaze_deg = 20;
  EXPECT_LT(std::abs(LowerTipErrorPx(spec, 7.5, kRight)), 0.1 * 14);
}

// Glasses glare over seed 500's eyes (bench/measure_accuracy's row): the 0°
// photo reads the left lower lid's band as 0.1 px, the other photos as about
// 2.2 px. Up gaze, where the lid leaves the iris and takes the session's band,
// the 0° photo's put the lower tip 2.4 px (0.17 mm) low; the median of the
// photos' bands puts it within 0.05 mm.
TEST(Measure, ASessionsLowerBandIsTheMedianOfItsPhotos) {
  render::SessionSpec spec;
  spec.seed = 500;
  spec.face.glasses_glare = 0.7;
  EXPECT_LT(std::abs(LowerTipErrorPx(spec, 15, kLeft)), 0.05 * 14);
}

// Seed 500's varied look (bench/measure_accuracy, "varied appearance"): in
// three of its photos the fissure template stops short of a canthus and the
// fissure runs on past it. Guided by the template's arc up to its canthus, the
// upper margin closed in on the lower one there, down the limbus, and the
// canthus came out 4.9-10.1 mm off the true one; following its own path from
// the limbus out, every canthus lies within 0.95 mm (medial) and 2.9 mm
// (lateral) of the truth.
TEST(Measure, WhereTheFissureRunsOnTheCanthiAreWhereTheLidsMeet) {
  render::SessionSpec spec;
  spec.seed = 500;
  spec.face.varied = true;
  spec.head_motion_mm = 0.3;
  const Rendered r = Render(spec);
  const SessionMeasurement m = MeasureSession(r.photos, r.rois, nullptr);
  ASSERT_EQ(m.photos.size(), r.photos.size());
  const double mm_per_px = 1.0 / spec.camera.px_per_mm;
  for (size_t i = 0; i < m.photos.size(); ++i) {
    for (size_t e : {kRight, kLeft}) {
      const EyeMeasurement& eye = m.photos[i].eyes[e];
      const OrderedJson& te = r.s.truth["images"][i]["eyes"][e == kRight ? "right" : "left"];
      ASSERT_TRUE(eye.found && eye.lids.upper.found && eye.lids.lower.found)
          << r.photos[i].file << " eye " << e;
      const auto off_mm = [&](const cv::Point2d& found, const char* key) {
        const cv::Point2d truth(te[key][0].get<double>(), te[key][1].get<double>());
        return cv::norm(found - truth) * mm_per_px;
      };
      EXPECT_LT(off_mm(eye.medial_canthus_px, "medial_canthus_px"), 1.5)
          << r.photos[i].file << " eye " << e;
      EXPECT_LT(off_mm(eye.lateral_canthus_px, "lateral_canthus_px"), 3.5)
          << r.photos[i].file << " eye " << e;
    }
  }
}

// At 30° side gaze (seed 500) the right eye looks inward: its iris lies at
// the medial canthus and the lateral canthus about 3.6 R beside the iris
// centre, past the lids' search's reach (3.2 R). Both lids ran to the reach's
// end and the canthus was put there, 2.5-3.1 mm from the true one. Where the
// lids meet near the iris on one side only, they are found again reaching a
// radius farther on the other.
TEST(Measure, AtThirtyDegSideGazeTheSearchReachesOnToTheFarCanthus) {
  render::SessionSpec spec;
  spec.seed = 500;
  spec.face.side_gaze_deg = 30;
  spec.head_motion_mm = 0.3;
  const Rendered r = Render(spec);
  const SessionMeasurement m = MeasureSession(r.photos, r.rois, nullptr);
  ASSERT_EQ(m.photos.size(), r.photos.size());
  const double mm_per_px = 1.0 / spec.camera.px_per_mm;
  size_t measured = 0;
  for (size_t i = 0; i < m.photos.size(); ++i) {
    const EyeMeasurement& eye = m.photos[i].eyes[kRight];
    const OrderedJson& te = r.s.truth["images"][i]["eyes"]["right"];
    if (!eye.found || !eye.lids.upper.found || !eye.lids.lower.found) continue;
    ++measured;
    const cv::Point2d truth(te["lateral_canthus_px"][0].get<double>(),
                            te["lateral_canthus_px"][1].get<double>());
    // 1.5 mm: at 0° the lower margin, moved up onto the globe's edge by its
    // band (tip 0.17 → 0.02 mm), meets the upper one 1.25 mm short of the
    // canthus, where the wet line narrows (0.4-0.7 mm at the other angles).
    EXPECT_LT(cv::norm(eye.lateral_canthus_px - truth) * mm_per_px, 1.5) << r.photos[i].file;
  }
  EXPECT_GE(measured, 4u);
  // The left eye at +15°, which looks outward: its lids met 1.5 R beside the
  // iris centre at the lateral canthus, and the template closed them on the
  // sclera 2 R out on the medial side, the upper lid drawn down to that false
  // canthus (tip 1.2 mm low). Found again reaching farther, every upper tip
  // lies on the margin.
  for (size_t i = 0; i < m.photos.size(); ++i) {
    for (size_t e : {kRight, kLeft}) {
      const LidMargin& upper = m.photos[i].eyes[e].lids.upper;
      if (!upper.found) continue;
      const OrderedJson& te = r.s.truth["images"][i]["eyes"][e == kRight ? "right" : "left"];
      EXPECT_LT(std::abs(upper.tip_px.y - te["upper"]["tip_px"][1].get<double>()) * mm_per_px, 0.15)
          << r.photos[i].file << " eye " << e;
    }
  }
}

// At 30° side gaze and +7.5° (seed 500) the right lower lid rises steeply to
// the medial canthus, where the iris lies, and cuts the iris across: over the
// iris beside the pupil it lies farther above the fissure template's lower arc
// than the arc's band, and the lid was not measured ("margin not seen on the
// pupil's vertical line"). Traced again in a band twice as wide, it is.
TEST(Measure, ALowerLidThatStraysFromItsTemplateIsTracedInAWiderBand) {
  render::SessionSpec spec;
  spec.seed = 500;
  spec.face.side_gaze_deg = 30;
  EXPECT_LT(std::abs(LowerTipErrorPx(spec, 7.5, kRight)), 0.1 * 14);
}

// At 30° side gaze and −15° (seed 500) the right lower lid rises from its
// lowest point, beyond the iris, across the iris's upper part and the pupil's
// bottom to the medial canthus, where the iris lies. That part of the iris
// held no lower-lid evidence (an open eye's lower lid never lies that high),
// the template's arc could not bend up so sharply, and the band's offset was
// fitted across both of the lid's exits from the iris as one quadratic: the
// tip came out 0.35 mm (5 px) high. In the second look, that side's lid is
// read across the iris, traced along its chosen path, and its offset fitted
// where it leaves the iris on the other side.
TEST(Measure, AtThirtyDegSideGazeTheLowerLidRisesAcrossTheIrisToTheCanthus) {
  render::SessionSpec spec;
  spec.seed = 500;
  spec.face.side_gaze_deg = 30;
  EXPECT_LT(std::abs(LowerTipErrorPx(spec, -15, kRight)), 0.1 * 14);
}

TEST(Measure, OptionsAreValidated) {
  std::string why;
  EXPECT_TRUE(MeasureOptions{}.IsValid(&why));
  // Each bad value is refused, and the message names its field.
  const auto refused = [&](void (*change)(MeasureOptions&), const char* field) {
    MeasureOptions o;
    change(o);
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
  };
  refused([](MeasureOptions& o) { o.lids.max_slope = 0; }, "lids: max_slope");
  refused([](MeasureOptions& o) { o.head.max_shift_r = -1; }, "head_motion");
  refused([](MeasureOptions& o) { o.finder.locator = "magic"; }, "finder: locator");
  refused([](MeasureOptions& o) { o.lids.max_fissure_r = o.lids.min_fissure_r; }, "max_fissure_r");
  refused([](MeasureOptions& o) { o.lids.max_upper_above_r = 0.2; }, "max_upper_above_r");
  refused([](MeasureOptions& o) { o.iris.alternate_min_confidence = 0.1; },  // < min_confidence
          "alternate_min_confidence");
  refused([](MeasureOptions& o) { o.iris.min_pupil_r = 0.8; }, "min_pupil_r");  // > max_pupil_r
  refused([](MeasureOptions& o) { o.max_iris_ratio = 0.9; }, "max_iris_ratio");
  refused([](MeasureOptions& o) { o.min_eye_distance_r = 20; },  // over max_eye_distance_r
          "min_eye_distance_r");
  refused([](MeasureOptions& o) { o.max_eye_distance_r = 0; }, "max_eye_distance_r");
  refused([](MeasureOptions& o) { o.lids.margin = "lashes"; }, "margin");
  refused([](MeasureOptions& o) { o.lids.head_roll_deg = 60; }, "head_roll_deg");
  refused([](MeasureOptions& o) { o.level_roll_deg = -1; }, "level_roll_deg");
  refused([](MeasureOptions& o) { o.max_eye_width_px = o.min_eye_width_px - 1; },
          "max_eye_width_px");
  refused([](MeasureOptions& o) { o.recheck_scale = 0.2; }, "recheck_scale");
  refused([](MeasureOptions& o) { o.recheck_scale = 1; }, "recheck_scale");
  MeasureOptions bad;
  bad.head.max_shift_r = -1;
  EXPECT_THROW(MeasurePhoto(cv::Mat(100, 100, CV_8UC1), {}, bad), std::invalid_argument);
}

}  // namespace
}  // namespace lidcal::measure
