// The iris/pupil finder against rendered truth, and its outcomes.
#include "lidcal/measure/iris.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "lidcal/core/image_io.h"
#include "lidcal/render/render.h"

namespace lidcal::measure {
namespace {

// The session's photo that truth entry `t` describes, grey; the manifest's ROI
// of eye `side`.
cv::Mat GreyOf(const render::RenderedSession& s, const OrderedJson& t) {
  for (const auto& f : s.images)
    if (f.name == t["file"].get<std::string>()) return ToGrey(DecodeImage(f.bytes, f.name));
  return {};
}
cv::Rect RoiOf(const render::RenderedSession& s, const char* side) {
  const auto& r = s.manifest["eyes"][side]["roi"];
  return cv::Rect(r[0].get<int>(), r[1].get<int>(), r[2].get<int>(), r[3].get<int>());
}

// The pupil's own outline (an ellipse: foreshortened in up and down gaze) gives
// the centre; the limbus circle alone is off by up to a pixel where the lids
// hide part of it.
TEST(Iris, PupilCentreWithinHalfAPixelOfTruth) {
  render::SessionSpec spec;
  spec.seed = 41;
  spec.head_motion_mm = 0.3;
  const render::RenderedSession s = render::RenderSession(spec);
  std::vector<double> errors;
  for (const OrderedJson& t : s.truth["images"]) {
    const cv::Mat grey = GreyOf(s, t);
    for (const char* side : {"right", "left"}) {
      const IrisResult iris = FindIris(grey, RoiOf(s, side));
      ASSERT_TRUE(iris.found) << iris.reason;
      const cv::Point2d truth(t["eyes"][side]["pupil_px"][0].get<double>(),
                              t["eyes"][side]["pupil_px"][1].get<double>());
      EXPECT_TRUE(iris.pupil_found) << t["file"] << " " << side;
      errors.push_back(cv::norm(iris.pupil_center_px - truth));
      EXPECT_NEAR(iris.radius_px, t["eyes"][side]["iris_radius_px"].get<double>(), 1.5);
      EXPECT_GT(iris.confidence, 0.5);
    }
  }
  std::sort(errors.begin(), errors.end());
  std::printf("pupil centre error over %zu eyes: median %.3f px, max %.3f px\n", errors.size(),
              errors[errors.size() / 2], errors.back());
  EXPECT_LT(errors[errors.size() / 2], 0.2);
  EXPECT_LT(errors.back(), 0.5);
}

// At 30° side gaze the right eye's iris lies at its medial canthus, the far
// side of its limbus under the skin there, and the side seen is foreshortened
// (an ellipse cos 30° as wide as it is tall). A circle through that one arc is
// b²/a in radius, its centre 0.29 radii off toward the canthus, where the
// pupil's rays, cast from it, do not close round the pupil: the pupil found
// from there, then from its own centre, gives the iris centre, and the
// height of the ellipse through the limbus points round it the radius.
TEST(Iris, ALimbusSeenOnOneSideIsCentredOnThePupil) {
  render::SessionSpec spec;
  spec.seed = 500;
  spec.camera.px_per_mm = 14;
  spec.face.side_gaze_deg = 30;
  const render::RenderedSession s = render::RenderSession(spec);
  const OrderedJson& t = s.truth["images"][0];
  const cv::Mat grey = GreyOf(s, t);
  const IrisResult iris = FindIris(grey, RoiOf(s, "right"));
  ASSERT_TRUE(iris.found) << iris.reason;
  size_t left = 0;
  for (const cv::Point2d& p : iris.limbus_px) left += p.x < iris.center_px.x;
  EXPECT_LT(std::min(left, iris.limbus_px.size() - left), iris.limbus_px.size() / 7)
      << "the limbus is seen on both sides: the case under test is gone";
  const cv::Point2d truth(t["eyes"]["right"]["pupil_px"][0].get<double>(),
                          t["eyes"]["right"]["pupil_px"][1].get<double>());
  EXPECT_TRUE(iris.pupil_found);
  EXPECT_LT(cv::norm(iris.pupil_center_px - truth), 0.5);
  EXPECT_LT(cv::norm(iris.center_px - truth), 0.5);
  const double radius = t["eyes"]["right"]["iris_radius_px"].get<double>();
  EXPECT_NEAR(iris.radius_px, radius, 0.03 * radius);
}

TEST(Iris, AHiddenPupilIsTakenConcentricWithTheIris) {
  // The iris's contrast cut to a tenth (as a dark brown iris hides its pupil):
  // no pupil outline is made up, the pupil is the iris centre.
  render::SessionSpec spec;
  spec.seed = 41;
  const render::RenderedSession s = render::RenderSession(spec);
  const OrderedJson& t = s.truth["images"][0];
  const cv::Mat grey = GreyOf(s, t);
  const cv::Rect roi = RoiOf(s, "right");
  const IrisResult seen = FindIris(grey, roi);
  ASSERT_TRUE(seen.found && seen.pupil_found) << seen.reason;
  cv::Mat disc = cv::Mat::zeros(grey.size(), CV_8UC1);
  cv::circle(disc, seen.center_px, static_cast<int>(0.9 * seen.radius_px), 255, -1);
  const double mean = cv::mean(grey, disc)[0];
  cv::Mat flat;
  grey.convertTo(flat, CV_8U, 0.1, 0.9 * mean);
  flat.copyTo(grey, disc);
  const IrisResult hidden = FindIris(grey, roi);
  ASSERT_TRUE(hidden.found) << hidden.reason;
  EXPECT_FALSE(hidden.pupil_found);
  EXPECT_EQ(hidden.pupil_center_px, hidden.center_px);
  EXPECT_EQ(hidden.pupil_radius_px, 0);
}

// A large dark iris in a narrow fissure, the lids covering its top and
// bottom, the sclera bright beside it towards one canthus and in shadow
// towards the other: with side_votes (only the limbus's sides voting for the
// centre) the iris is found where it is. (That the plain vote misses such an
// iris on real close-ups is tested on a rendered one, in measure_test.)
TEST(Iris, SideVotesFindAnIrisInANarrowFissure) {
  const cv::Point2d c(160, 100);
  const double r = 52;
  // The upper lid, its lash line dark against the skin, lies 14 px above the
  // iris centre at its column, the lower lid 24 px below; both meet at the
  // canthi, 10 px below the centre. The sclera shows bright beside the iris
  // towards one canthus and in shadow towards the other.
  const double upper_cut = 14, lower_cut = 24, half_width = 150, canthus_y = 10;
  cv::Mat eye(200, 320, CV_8UC1, cv::Scalar(170));  // skin
  cv::Mat fissure = cv::Mat::zeros(eye.size(), CV_8UC1), lashes = fissure.clone();
  std::vector<cv::Point> outline;
  for (int side = 0; side < 2; ++side) {
    for (int i = 0; i <= 64; ++i) {
      const double u = -1 + 2 * (side == 0 ? i : 64 - i) / 64.0;
      const double mid = side == 0 ? -upper_cut : lower_cut;
      outline.emplace_back(
          static_cast<int>(std::lround(c.x + half_width * u)),
          static_cast<int>(std::lround(c.y + canthus_y + (mid - canthus_y) * (1 - u * u))));
      if (side == 0) cv::circle(lashes, outline.back(), 3, cv::Scalar(255), -1);
    }
  }
  eye.setTo(cv::Scalar(20), lashes);
  cv::fillPoly(fissure, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(255));
  cv::Mat globe(eye.size(), CV_8UC1, cv::Scalar(200));  // sclera
  cv::rectangle(globe, cv::Rect(static_cast<int>(c.x), 0, 160, 200), cv::Scalar(85), -1);
  cv::circle(globe, cv::Point(c), static_cast<int>(r), cv::Scalar(55), -1, cv::LINE_AA);
  globe.copyTo(eye, fissure);
  cv::GaussianBlur(eye, eye, cv::Size(0, 0), 1.5);
  IrisOptions band;  // as measure --image searches a close-up of this size
  band.min_radius_frac = 0.154;
  band.max_radius_frac = 0.25;
  const cv::Rect all(0, 0, eye.cols, eye.rows);
  band.side_votes = true;
  const IrisResult sides = FindIris(eye, all, band);
  ASSERT_TRUE(sides.found) << sides.reason;
  EXPECT_LT(cv::norm(sides.center_px - c), 2.0);
  EXPECT_NEAR(sides.radius_px, r, 2.0);
}

TEST(Iris, Outcomes) {
  const cv::Mat flat(400, 600, CV_8UC1, cv::Scalar(150));
  IrisResult r = FindIris(flat, cv::Rect(100, 100, 300, 150));
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.reason.empty());
  r = FindIris(flat, cv::Rect(0, 0, 10, 5));
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.reason.find("too small"), std::string::npos);
  IrisOptions bad;
  bad.min_radius_frac = 0.3;
  EXPECT_THROW(FindIris(flat, cv::Rect(100, 100, 300, 150), bad), std::invalid_argument);
  IrisOptions tilted;
  tilted.side_arc_center_deg = 60;  // the arcs would reach past the iris's bottom
  std::string why;
  EXPECT_FALSE(tilted.IsValid(&why));
  EXPECT_NE(why.find("side_arc_center_deg"), std::string::npos) << why;
}

}  // namespace
}  // namespace lidcal::measure
