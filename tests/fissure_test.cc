// The measure stage's private fissure pieces: the limbus crossings and the
// fissure template, on drawn eyes and evidence whose geometry is exact.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "fissure.h"
#include "lidcal/measure/lids.h"
#include "limbus.h"

namespace lidcal::measure::detail {
namespace {

// A drawn eye: skin 120, sclera 200 between the lids, iris 60 (radius 40 px
// at (200, 150)); the upper lid is the straight row y_upper, the lower y_lower.
cv::Mat DrawnEye(double y_upper, double y_lower) {
  cv::Mat img(300, 400, CV_32F, cv::Scalar(120));
  img.rowRange(static_cast<int>(y_upper), static_cast<int>(y_lower)).setTo(200);
  cv::Mat iris(img.size(), CV_8U, cv::Scalar(0));
  cv::circle(iris, {200, 150}, 40, 255, -1, cv::LINE_8);
  cv::Mat between(img.size(), CV_8U, cv::Scalar(0));
  between.rowRange(static_cast<int>(y_upper), static_cast<int>(y_lower)).setTo(255);
  img.setTo(60, iris & between);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  return img;
}

// Both crossings of a straight lid at row y on DrawnEye's iris, where it cuts
// the circle: x = 200 ± half_chord. Within 2.5 px (the ±3° smoothing and the
// 1 px blur spread the drop).
void ExpectCrossingsAt(const LimbusCrossings& x, double half_chord, double y) {
  ASSERT_TRUE(x.found[0]);
  ASSERT_TRUE(x.found[1]);
  EXPECT_NEAR(x.px[0].x, 200 - half_chord, 2.5);
  EXPECT_NEAR(x.px[0].y, y, 2.5);
  EXPECT_NEAR(x.px[1].x, 200 + half_chord, 2.5);
  EXPECT_NEAR(x.px[1].y, y, 2.5);
}

// Paints DrawnEye's iris disc between rows row0 and row1 (exclusive) grey v.
void PaintIrisRows(cv::Mat* img, int row0, int row1, double v) {
  cv::Mat disc(img->size(), CV_8U, cv::Scalar(0));
  cv::circle(disc, {200, 150}, 40, 255, -1, cv::LINE_8);
  disc.rowRange(0, row0).setTo(0);
  disc.rowRange(row1, disc.rows).setTo(0);
  img->setTo(v, disc);
}

// Both crossings found, at row y within tol_px.
void ExpectCrossingRows(const LimbusCrossings& x, double y, double tol_px) {
  ASSERT_TRUE(x.found[0]);
  ASSERT_TRUE(x.found[1]);
  EXPECT_NEAR(x.px[0].y, y, tol_px);
  EXPECT_NEAR(x.px[1].y, y, tol_px);
}

TEST(LimbusCrossings, TheUpperLidCutsTheIrisWhereItCoversIt) {
  // The upper lid 28 px above the centre (0.7 R): it cuts the circle at
  // x = 200 ± sqrt(40² − 28²) = 200 ± 28.6.
  ExpectCrossingsAt(FindLimbusCrossings(DrawnEye(122, 200), {200, 150}, 40, true), 28.6, 122);
}

TEST(LimbusCrossings, BrightLidSkinAboveTheLashLineDoesNotMoveTheCrossingUp) {
  // A lid low on the iris (12 px above the centre, 0.3 R): its lash line is a
  // dark strip 5 px tall over everything, and above it the lashes lying on
  // the covered iris (inside the circle) are darker than the lid skin beside
  // them, so the contrast across the circle comes back above the lash line.
  // The crossing is where the lash line cuts the circle: x = 200 ± 38.2.
  cv::Mat img = DrawnEye(138, 200);
  PaintIrisRows(&img, 0, 138, 40);
  img.rowRange(133, 138).setTo(40);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  ExpectCrossingRows(FindLimbusCrossings(img, {200, 150}, 40, true), 138, 4.0);
}

TEST(LimbusCrossings, TheLashLineEndsTheSeenOutlineWhereTheContrastStaysUp) {
  // The lid 20 px above the centre (0.5 R), cutting the circle at
  // x = 200 ± 34.6. Its skin (170) is nearly as bright as the sclera (200),
  // and inside the circle, for 12 px above the margin, lashes lie on the
  // covered iris (30), so the contrast across the circle stays over half its
  // value at the sides (140 there, 90 across the lash line, against 140 at
  // the sides) until the skin covers the inside ring too (at y 118). The lash
  // line along the margin, a strip 2 px tall and grey 150 outside the circle,
  // is where the outside ring is darkest: the crossing. (Without that rule
  // the crossing was the top of the lashes, 12 px up.)
  cv::Mat img = DrawnEye(130, 200);
  PaintIrisRows(&img, 0, 118, 170);
  PaintIrisRows(&img, 118, 130, 30);
  cv::Mat outside(img.size(), CV_8U, cv::Scalar(255));
  cv::circle(outside, {200, 150}, 40, 0, -1, cv::LINE_8);
  outside.rowRange(130, outside.rows).setTo(0);
  img.setTo(170, outside);
  outside.rowRange(0, 128).setTo(0);
  img.setTo(150, outside);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  ExpectCrossingsAt(FindLimbusCrossings(img, {200, 150}, 40, true), 34.6, 130);
}

TEST(LimbusCrossings, ALidBelowTheIrisSideIsFoundBelowIt) {
  // A ptotic lid 12 px below the centre (0.3 R): the sclera shows only below
  // the iris's sides, and the lid cuts the circle at x = 200 ± 38.2, y = 162.
  // A walk started at the sides, which the lid covers, found no sclera to
  // compare with.
  ExpectCrossingsAt(FindLimbusCrossings(DrawnEye(162, 200), {200, 150}, 40, true), 38.2, 162);
}

TEST(LimbusCrossings, ALowLidsWalkEndsAtHalfTheArcsContrastNotItsStarts) {
  // The ptotic lid above (y 162), with the limbus seen sharply only near the
  // iris's bottom (iris 20 below row 178, contrast 180 against the sclera)
  // and softly between there and the lid (iris 115: contrast 85). The walk
  // starts where the outline is seen best, 60° below the side. At half of
  // that start's contrast (90) the soft arc counts as hidden, and the walk
  // ended on it, 16 px below the lid; at half of the arc's median it walks
  // on to the lid.
  cv::Mat img = DrawnEye(162, 200);
  PaintIrisRows(&img, 162, 178, 115);
  PaintIrisRows(&img, 178, 200, 20);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  ExpectCrossingsAt(FindLimbusCrossings(img, {200, 150}, 40, true), 38.2, 162);
  const LimbusCrossings start_level = FindLimbusCrossings(img, {200, 150}, 40, false);
  ASSERT_TRUE(start_level.found[0] && start_level.found[1]);
  EXPECT_GT(start_level.px[0].y, 170);
  EXPECT_GT(start_level.px[1].y, 170);
}

TEST(LimbusCrossings, AGlareOverTheIrisSideIsNotALid) {
  // The lid of the first test (28 px above the centre), and a spectacle
  // glare: a band 16 px tall across the iris at the centre's row that
  // brightens it from 60 to 140, so the contrast across the circle at the
  // sides falls to under half its value below them. The outside ring stays
  // sclera, so no lid covers the sides, and the crossings stay where the lid
  // cuts the circle (started below the sides at that contrast's half, the
  // walk stopped on the glare).
  cv::Mat img = DrawnEye(122, 200);
  PaintIrisRows(&img, 142, 158, 140);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  // Within 3 px: the glare lowers the sides' contrast, and with it the level
  // at which the outline counts as hidden.
  ExpectCrossingRows(FindLimbusCrossings(img, {200, 150}, 40, true), 122, 3.0);
}

TEST(LimbusCrossings, NoneWhenNoSclerShowsBesideTheIris) {
  // Uniform skin-coloured "sclera": nothing to compare the outline with.
  cv::Mat img(300, 400, CV_32F, cv::Scalar(120));
  cv::circle(img, {200, 150}, 40, 120, -1);
  const LimbusCrossings x = FindLimbusCrossings(img, {200, 150}, 40, true);
  for (bool f : x.found) EXPECT_FALSE(f);
}

// A drawn pupil: iris 100 round a pupil 15 (radius 25 px at (200, 150)), a
// low lid of grey 40 over the rows above y_lid (0 for none), blurred by 1 px.
cv::Mat DrawnPupil(int y_lid) {
  cv::Mat img(300, 400, CV_32F, cv::Scalar(100));
  cv::circle(img, {200, 150}, 25, 15, -1, cv::LINE_AA);
  if (y_lid > 0) img.rowRange(0, y_lid).setTo(40);
  return img;
}

TEST(PupilCrossings, ALowLidCutsThePupilWhereItCoversIt) {
  // The lid 10 px above the pupil's centre cuts its outline at
  // x = 200 ± sqrt(25² − 10²) = 200 ± 22.9, y = 140.
  cv::Mat img = DrawnPupil(140);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  const LimbusCrossings x = FindPupilCrossings(img, {200, 150}, 25);
  ASSERT_TRUE(x.found[0]);
  ASSERT_TRUE(x.found[1]);
  EXPECT_NEAR(x.px[0].x, 200 - 22.9, 2.5);
  EXPECT_NEAR(x.px[1].x, 200 + 22.9, 2.5);
  EXPECT_NEAR(x.px[0].y, 140, 2.5);
  EXPECT_NEAR(x.px[1].y, 140, 2.5);
}

TEST(PupilCrossings, ACatchlightOnThePupilsRimIsNoLid) {
  // No lid over the pupil, and a catchlight (grey 250, radius 6 px) on its
  // rim at 10:30: across it the contrast falls as at a lid, so the walk from
  // 9 o'clock stops there, but the iris beyond it is as bright as below the
  // pupil. The lid found on the other side is none either: the outline is
  // seen up to 12 o'clock.
  cv::Mat img = DrawnPupil(0);
  cv::circle(img, {182, 132}, 6, 250, -1, cv::LINE_AA);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  ASSERT_TRUE(FindLimbusCrossings(img, {200, 150}, 25, true).found[0]);
  const LimbusCrossings x = FindPupilCrossings(img, {200, 150}, 25);
  EXPECT_FALSE(x.found[0]);
  EXPECT_FALSE(x.found[1]);
}

// How many rays of LimbusSeenBelow within 30° of straight down see the limbus.
int SeenAtBottom(const cv::Mat& img) {
  const std::array<bool, 181> seen = LimbusSeenBelow(img, {200, 150}, 40);
  return static_cast<int>(std::count(seen.begin() + 60, seen.begin() + 121, true));
}

TEST(LimbusSeenBelow, SeenWhereTheLowerLidLiesBelowTheIris) {
  // The lower lid 10 px below the iris's bottom: sclera under all of it.
  EXPECT_GE(SeenAtBottom(DrawnEye(110, 200)), 55);
}

TEST(LimbusSeenBelow, HiddenWhereTheLowerLidCutsTheIris) {
  // The lid 35 px below the centre (0.875 R): the bottom rays' step lies on
  // the lid, 35 / cos(a) from the centre, within 2 px of the circle only
  // between 23 and 30 degrees from straight down.
  EXPECT_LE(SeenAtBottom(DrawnEye(110, 185)), 20);
  // Halfway up the iris's lower half: no step near the circle at all.
  EXPECT_EQ(SeenAtBottom(DrawnEye(110, 170)), 0);
}

TEST(LimbusSeenBelow, SeenOnlyWhereASlantedLidLeavesTheIris) {
  // A lid slanting down to the image right: it cuts the circle's left half
  // and runs below its right half, where the rays see the limbus.
  cv::Mat img(300, 400, CV_32F, cv::Scalar(120));
  cv::Mat open(img.size(), CV_8U, cv::Scalar(0));
  for (int x = 0; x < 400; ++x) {
    const int y_lower = static_cast<int>(std::lround(175 + 0.5 * (x - 200)));
    open.col(x).rowRange(110, std::clamp(y_lower, 110, 300)).setTo(255);
  }
  img.setTo(200, open);
  cv::Mat iris(img.size(), CV_8U, cv::Scalar(0));
  cv::circle(iris, {200, 150}, 40, 255, -1, cv::LINE_8);
  img.setTo(60, iris & open);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  const std::array<bool, 181> seen = LimbusSeenBelow(img, {200, 150}, 40);
  // Image right (a 25-40 deg): the lid is 14-26 px below the circle.
  for (int a = 25; a <= 40; ++a) EXPECT_TRUE(seen[static_cast<size_t>(a)]) << a;
  // Image left (a near 150 deg): the lid cuts the iris above the circle.
  for (int a = 120; a <= 160; ++a) EXPECT_FALSE(seen[static_cast<size_t>(a)]) << a;
}

// Evidence peaking at 1 along two parabolic arcs meeting at (60, 100) and (340, 100),
// and a distractor edge that runs on from the upper arc's right end to the
// patch's edge (a crease past the canthus).
FissureEvidence ArcEvidence() {
  FissureEvidence e;
  const int rows = 200, n = 181;
  e.upper = cv::Mat(rows, n, CV_32F, cv::Scalar(0));
  e.lower = cv::Mat(rows, n, CV_32F, cv::Scalar(0));
  for (int j = 0; j < n; ++j) {
    const double x = 20 + 2.0 * j;
    e.x.push_back(x);
    if (x > 60 && x < 340) {
      const double t = (x - 60) / 280, b = 4 * t * (1 - t);
      e.upper.at<float>(static_cast<int>(std::lround(100 - 45 * b)), j) = 1;
      e.lower.at<float>(static_cast<int>(std::lround(100 + 30 * b)), j) = 1;
    } else if (x >= 340) {
      e.upper.at<float>(100, j) = 1;
    }
  }
  // Spread as a real edge is (smoothing and the Sobel kernel): 1.5 px.
  for (cv::Mat* m : {&e.upper, &e.lower}) {
    cv::GaussianBlur(*m, *m, cv::Size(1, 11), 1e-3, 1.5);
    *m /= 1 / (std::sqrt(2 * 3.14159265358979) * 1.5);
  }
  e.center = {200, 100};
  e.radius = 40;
  e.upper_typical_r = -1.1;
  e.lower_typical_r = 0.75;
  e.upper_row_min = 20;
  e.upper_row_max = 140;
  e.lower_row_min = 80;
  e.lower_row_max = 190;
  return e;
}

// A start for ArcEvidence as FindLids seeds one: the arcs' rows at the iris
// centre's column from the lids' paths (here 2 px off the drawn 55 and 130),
// the canthi at x_left and x_right, 10 px below the drawn ones.
FissureShape ArcStart(double x_left, double x_right) {
  FissureShape start;
  start.x_left = x_left;
  start.x_right = x_right;
  start.y_left = start.y_right = 110;
  start.upper_h = 110 - 57;
  start.lower_h = 128 - 110;
  return start;
}

TEST(FissureTemplate, RecoversTheCanthiWhereBothArcsEnd) {
  const FissureEvidence e = ArcEvidence();
  // The canthi far inside (by 50 px).
  const FissureShape start = ArcStart(110, 290);
  const FissureShape s = FitFissure(e, {start});
  ASSERT_GT(s.score, 0);
  // The canthi within 0.3 R (12 px). The search stops short of them: from
  // this start it reaches about 11 px inside each, where the score is 99
  // against the truth's 118 (a local optimum of the pattern search; see
  // fissure.h). The upper edge that runs on to the right is not followed.
  EXPECT_NEAR(s.x_left, 60, 12);
  EXPECT_NEAR(s.x_right, 340, 12);
  EXPECT_LT(s.x_right, 350);
  EXPECT_NEAR(s.UpperAt(200), 55, 2);
  EXPECT_NEAR(s.LowerAt(200), 130, 2);
}

// Edges that close around the iris (its outline's top and bottom, strong; the
// lids' own edges over the sclera faint, as on low-contrast photos) meet at
// its sides, 0.875 R from its centre, as two arcs would. The iris lies inside
// the fissure, so the canthi are not put there: each lies 1.1 radii out at
// least, beyond the limbus.
TEST(FissureTemplate, DoesNotCloseAroundTheIris) {
  FissureEvidence e = ArcEvidence();
  e.upper.setTo(0);
  e.lower.setTo(0);
  for (int j = 0; j < e.upper.cols; ++j) {
    const double x = e.x[static_cast<size_t>(j)];
    if (std::abs(x - 200) < 35) {  // a lens from x = 165 to 235 (the iris: 160 to 240)
      const double t = (x - 165) / 70, b = 4 * t * (1 - t);
      e.upper.at<float>(static_cast<int>(std::lround(100 - 38 * b)), j) = 1;
      e.lower.at<float>(static_cast<int>(std::lround(100 + 38 * b)), j) = 1;
    }
  }
  FissureShape start;
  start.x_left = 165;
  start.x_right = 235;
  start.y_left = start.y_right = 100;
  start.upper_h = start.lower_h = 38;
  const FissureShape s = FitFissure(e, {start});
  ASSERT_GT(s.score, -1e29);
  std::printf("canthi at x %.1f and %.1f (the iris spans 160 to 240)\n", s.x_left, s.x_right);
  EXPECT_LE(s.x_left, 200 - 1.1 * 40);
  EXPECT_GE(s.x_right, 200 + 1.1 * 40);
}

// At side gaze the iris moves toward one canthus, and the other can lie past
// the search's reach: there the lids are still apart at the window's edge.
// The template's canthus may then lie beyond the sampled columns, so its arcs
// follow both lids out to the edge instead of closing them on the sclera.
TEST(FissureTemplate, FollowsLidsStillOpenAtTheWindowsEdge) {
  FissureEvidence e = ArcEvidence();
  const int cut = 30;  // columns from x = 80: the left canthus (x = 60) lies 0.5 R outside
  e.x.erase(e.x.begin(), e.x.begin() + cut);
  e.upper = e.upper.colRange(cut, e.upper.cols).clone();
  e.lower = e.lower.colRange(cut, e.lower.cols).clone();
  const FissureShape start = ArcStart(128, 290);
  // The drawn arcs at x = 84 (t = 0.086 along them): rows 85.9 and 109.4.
  const double t = (84.0 - 60) / 280, b = 4 * t * (1 - t);
  e.past_left = true;  // the columns end at the search's reach
  const FissureShape s = FitFissure(e, {start});
  ASSERT_GT(s.score, 0);
  EXPECT_LT(s.x_left, 80);
  // Within 0.15 R (the pattern search stops a little short of the canthus;
  // measured 67.8, with the upper arc 4.9 px low at x = 84).
  EXPECT_NEAR(s.UpperAt(84), 100 - 45 * b, 6);
  EXPECT_NEAR(s.LowerAt(84), 100 + 30 * b, 6);
  // Where the columns end at the photo's edge, the canthus stays inside.
  e.past_left = false;
  const FissureShape inside = FitFissure(e, {start});
  ASSERT_GT(inside.score, 0);
  EXPECT_GE(inside.x_left, 80);
  EXPECT_GT(inside.UpperAt(84) - (100 - 45 * b), 12);  // closing: 17.7 px low
}

TEST(FissureTemplate, NoStartsNoShape) { EXPECT_LE(FitFissure(ArcEvidence(), {}).score, -1e29); }

// A drawn fissure for FissureRunsOn: sclera 200 between two straight lids that
// close in to a 4 px gap at x = 200 ± 160 (the canthi), skin 120 elsewhere;
// past the canthi the paths part (a crease above, the lid's skin below) over
// skin. The paths are given per column, every 2 px; the iris centre is at
// (200, 110), radius 40, and the template stops short at x = 100 and 300.
struct DrawnFissure {
  cv::Mat img;
  std::vector<int> cols, upper, lower;
  FissureShape shape;
};

// How far the paths part past the canthi, out px beyond them: steadily, or
// (`reclose`) to 7.5 px each and back to a 3 px gap 25 px out.
double Parting(double out, bool reclose) {
  if (!reclose || out <= 15) return 0.5 * out;
  return std::max(-0.5, 7.5 - 0.8 * (out - 15));
}

DrawnFissure Fissure(double inside_past_template, double between_parting = 120,
                     bool reclose = false) {
  DrawnFissure f;
  f.img = cv::Mat(220, 400, CV_32F, cv::Scalar(120));
  for (int x = 10; x <= 390; x += 2) {
    const double out = std::abs(x - 200.0);
    const double open = std::max(0.0, 1 - out / 160);
    const double part = out > 160 ? Parting(out - 160, reclose) : 0;
    f.cols.push_back(x);
    f.upper.push_back(static_cast<int>(std::lround(108 - 28 * open - part)));
    f.lower.push_back(static_cast<int>(std::lround(112 + 28 * open + part)));
  }
  for (int x = 0; x < f.img.cols; ++x) {
    const double out = std::abs(x - 200.0);
    if (out > 160) {  // between the parting paths
      const double part = Parting(out - 160, reclose);
      for (int y = static_cast<int>(std::lround(108 - part));
           y <= static_cast<int>(std::lround(112 + part)); ++y)
        f.img.at<float>(y, x) = static_cast<float>(between_parting);
      continue;
    }
    const double open = 1 - out / 160;
    const int top = static_cast<int>(std::lround(108 - 28 * open));
    const int bottom = static_cast<int>(std::lround(112 + 28 * open));
    const double v = out > 100 ? inside_past_template : 200;
    for (int y = top; y <= bottom; ++y) f.img.at<float>(y, x) = static_cast<float>(v);
  }
  cv::GaussianBlur(f.img, f.img, cv::Size(0, 0), 1.0);
  f.shape.x_left = 100;
  f.shape.x_right = 300;
  return f;
}

TEST(FissureRunsOn, PastAShortTemplateToWhereTheLidsMeet) {
  const DrawnFissure f = Fissure(200);
  const std::array<long, 2> end =
      FissureRunsOn(f.img, f.cols, f.upper, f.lower, f.shape, {200, 110}, 40);
  ASSERT_GE(end[0], 0);
  ASSERT_GE(end[1], 0);
  // The narrowest gap, where the lids meet (not on past it, where they part).
  EXPECT_NEAR(f.cols[static_cast<size_t>(end[0])], 40, 4);
  EXPECT_NEAR(f.cols[static_cast<size_t>(end[1])], 360, 4);
  // As bright between the parting paths as the sclera, and closing again
  // farther out: the gap's widening still ends it.
  const DrawnFissure bright = Fissure(200, 200, true);
  const std::array<long, 2> at = FissureRunsOn(bright.img, bright.cols, bright.upper, bright.lower,
                                               bright.shape, {200, 110}, 40);
  ASSERT_GE(at[1], 0);
  EXPECT_NEAR(bright.cols[static_cast<size_t>(at[1])], 360, 4);
}

TEST(FissureRunsOn, NotWhereNoGlobeShowsPastTheTemplate) {
  // Past the template the inside is skin: the canthus is where it stopped.
  const DrawnFissure f = Fissure(120);
  const std::array<long, 2> end =
      FissureRunsOn(f.img, f.cols, f.upper, f.lower, f.shape, {200, 110}, 40);
  EXPECT_EQ(end[0], -1);
  EXPECT_EQ(end[1], -1);
  // No sclera beside the iris to compare with: nothing runs on either.
  DrawnFissure dark = Fissure(200);
  dark.img.setTo(120);
  const std::array<long, 2> none =
      FissureRunsOn(dark.img, dark.cols, dark.upper, dark.lower, dark.shape, {200, 110}, 40);
  EXPECT_EQ(none[0], -1);
  EXPECT_EQ(none[1], -1);
}

TEST(FindLids, NoLowerLidEdgeIsAReasonNotACrash) {
  // Dark above row 130, bright below: an upper-lid edge and no lower one.
  cv::Mat grey(300, 400, CV_8U, cv::Scalar(200));
  grey.rowRange(0, 130).setTo(40);
  IrisResult iris;
  iris.found = true;
  iris.center_px = {200, 150};
  iris.radius_px = 40;
  const EyeLids lids = FindLids(grey, iris);
  EXPECT_FALSE(lids.lower.found);
  EXPECT_EQ(lids.lower.reason, "lower lid: no lid edge above the noise near the iris");
}

}  // namespace
}  // namespace lidcal::measure::detail
