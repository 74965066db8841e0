// The measure stage's private margin rules (margin_fit.h) on drawn eyes whose
// geometry is exact: the upper margin over an iris as dark as the lash band,
// and its retrace over the iris.
#include <array>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "drawn_gradient.h"
#include "margin_fit.h"

namespace lidcal::measure::detail {
namespace {

const cv::Point2d kCentre(200, 150);
constexpr double kRadius = 40;
constexpr int kLidRow = 125;  // first sclera row under the flat lid

// Sclera 200, an iris of grey `iris` (radius 40 px at (200, 150)), lid skin 150
// over the rows above kLidRow, with a lash band of grey 20 over its lowest
// rows: `band_rows(x)` of them in column x. Blurred by 1 px, as a photo.
template <typename BandRows>
cv::Mat DrawnLid(double iris, BandRows band_rows) {
  cv::Mat img(300, 400, CV_32F, cv::Scalar(200));
  cv::circle(img, {200, 150}, 40, iris, -1, cv::LINE_AA);
  for (int x = 0; x < img.cols; ++x) {
    img.col(x).rowRange(0, kLidRow).setTo(150);
    img.col(x).rowRange(kLidRow - band_rows(x), kLidRow).setTo(20);
  }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  return img;
}

using lidcal::testing::Gy;

// A trace every 2 px from x = 100 to 300, every sample kept, at row_at(x); the
// sampled columns go to `cols` when given.
template <typename RowAt>
Trace TraceOf(RowAt row_at, std::vector<int>* cols = nullptr) {
  Trace t;
  for (int x = 100; x <= 300; x += 2) {
    if (cols) cols->push_back(x);
    Sample s;
    s.x = x;
    s.y = row_at(x);
    s.strength = 1;
    s.kept = true;
    t.samples.push_back(s);
  }
  t.first = 0;
  t.last = t.samples.size() - 1;
  t.ok = true;
  return t;
}

// The upper margin's trace: on the band's lower side beside the iris, and at
// row `over_iris_y` within 0.85 R of the iris centre.
Trace DrawnTrace(std::vector<int>* cols, double over_iris_y) {
  return TraceOf(
      [&](int x) { return std::abs(x - kCentre.x) < 0.85 * kRadius ? over_iris_y : kLidRow - 0.5; },
      cols);
}

TEST(LashBandThickness, ABandOfOneThicknessBesideTheIrisIsMeasuredAndNoneIsNot) {
  std::vector<int> cols;
  const Trace t = DrawnTrace(&cols, kLidRow - 0.5);
  EXPECT_NEAR(LashBandThickness(Gy(DrawnLid(90, [](int) { return 8; })), cols, {0, 0}, kCentre,
                                kRadius, 12, t),
              8.0, 0.5);
  // Dark rows over the iris only (the lid's shadow on it): beside the iris the
  // skin meets the sclera, and no band is seen.
  const cv::Mat shadow =
      Gy(DrawnLid(90, [](int x) { return std::abs(x - kCentre.x) < 0.85 * kRadius ? 8 : 0; }));
  EXPECT_TRUE(std::isnan(LashBandThickness(shadow, cols, {0, 0}, kCentre, kRadius, 12, t)));
}

TEST(LowerOverDarkIris, TheBandsTopOverADarkIrisMovesDownByTheBandBesideIt) {
  const cv::Mat gy = Gy(DrawnLid(20, [](int) { return 8; }));
  std::vector<int> cols;
  Trace t = DrawnTrace(&cols, kLidRow - 8.5);  // the band's top: the only edge over the iris
  const double moved = LowerOverDarkIris(gy, cols, {0, 0}, kCentre, kRadius, 12, -1, &t);
  EXPECT_NEAR(moved, 8.0, 0.5);
  for (const Sample& s : t.samples) EXPECT_NEAR(s.y, kLidRow - 0.5, 0.5) << "x " << s.x;
}

TEST(LowerOverDarkIris, AlsoUnderTheIrisCentreForALowLid) {
  // A ptotic lid over the pupil: with the iris centre taken at row 114, the
  // band's top (116.5) lies 0.06 R below it. The upper lid's evidence reaches
  // 0.2 R below the centre over the iris, and the band's top moves down there
  // too (held above the centre, it was left on the band's top).
  const cv::Mat gy = Gy(DrawnLid(20, [](int) { return 8; }));
  std::vector<int> cols;
  Trace t = DrawnTrace(&cols, kLidRow - 8.5);
  const cv::Point2d low_centre(kCentre.x, 114);
  EXPECT_NEAR(LowerOverDarkIris(gy, cols, {0, 0}, low_centre, kRadius, 12, -1, &t), 8.0, 0.5);
  for (const Sample& s : t.samples) EXPECT_NEAR(s.y, kLidRow - 0.5, 0.5) << "x " << s.x;
}

TEST(LowerOverDarkIris, NothingMovesWhereTheBandsLowerSideIsSeenOverTheIris) {
  // A lighter iris: over it the trace is on the band's lower side already.
  const cv::Mat gy = Gy(DrawnLid(90, [](int) { return 8; }));
  std::vector<int> cols;
  Trace t = DrawnTrace(&cols, kLidRow - 0.5);
  LowerOverDarkIris(gy, cols, {0, 0}, kCentre, kRadius, 12, -1, &t);
  for (const Sample& s : t.samples) EXPECT_DOUBLE_EQ(s.y, kLidRow - 0.5) << "x " << s.x;
}

TEST(LowerOverDarkIris, NothingMovesWhereTheBandsThicknessScatters) {
  // Lashes, not a band: from column to column the dark rows run 3 to 11 px up.
  const cv::Mat gy = Gy(DrawnLid(20, [](int x) { return 3 + 2 * ((x / 2) % 5); }));
  std::vector<int> cols;
  Trace t = DrawnTrace(&cols, kLidRow - 8.5);
  EXPECT_TRUE(std::isnan(LowerOverDarkIris(gy, cols, {0, 0}, kCentre, kRadius, 12, -1, &t)));
  for (const Sample& s : t.samples) {
    if (std::abs(s.x - kCentre.x) < 0.85 * kRadius) {
      EXPECT_DOUBLE_EQ(s.y, kLidRow - 8.5);
    }
  }
}

TEST(LowerOverDarkIris, AnotherPhotosBandStandsInWhereThisOnesScatters) {
  // Lashes scatter the band's thickness beside the iris, but over it the band
  // is the one another photo of the eye measured, 8 px thick: its top moves
  // down by that.
  const cv::Mat gy = Gy(DrawnLid(20, [](int x) {
    return std::abs(x - kCentre.x) < 0.85 * kRadius ? 8 : 3 + 2 * ((x / 2) % 5);
  }));
  std::vector<int> cols;
  Trace t = DrawnTrace(&cols, kLidRow - 8.5);
  EXPECT_TRUE(std::isnan(LowerOverDarkIris(gy, cols, {0, 0}, kCentre, kRadius, 12, 8.0, &t)));
  for (const Sample& s : t.samples) EXPECT_NEAR(s.y, kLidRow - 0.5, 0.5) << "x " << s.x;
}

// A low lid's trace across a pupil (centre column 200): the parabola
// y = 140 + 0.002 (x − 200)², lifted 8 px onto lash tips between x = 180 and 220.
Trace LidOverPupil() {
  return TraceOf(
      [](int x) { return 140 + 0.002 * (x - 200) * (x - 200) - (x > 180 && x < 220 ? 8 : 0); });
}

TEST(BridgePupil, TheLidAcrossThePupilIsTheCurveThroughItsCrossings) {
  Trace t = LidOverPupil();
  ASSERT_TRUE(BridgePupil({180, 140.8}, {220, 140.8}, 200, 48, &t));
  for (const Sample& s : t.samples) {
    EXPECT_TRUE(s.kept);
    EXPECT_NEAR(s.y, 140 + 0.002 * (s.x - 200) * (s.x - 200), 0.05) << "x " << s.x;
  }
}

TEST(BridgePupil, NothingBetweenTheCrossingsLeavesTheTrace) {
  Trace t = LidOverPupil();
  const Trace before = t;
  EXPECT_FALSE(BridgePupil({198, 140}, {200, 140}, 200, 48, &t));
  for (size_t j = 0; j < t.samples.size(); ++j) EXPECT_EQ(t.samples[j].y, before.samples[j].y);
}

// Evidence for RetraceOverIris, one matrix column per sampled column (x = 100
// to 300 every 2 px): a margin edge of strength 1 along row `margin_row` in
// every column, and along row 140 one of strength `low_edge` (a glare's shade,
// or a lid edge). The first trace lies on the margin's row within 0.85 R of
// the iris centre and on row 140 beside it, so the smooth lid through its
// sides predicts row 140 over the iris. The vertical derivative `gy` is
// `polarity` everywhere: −1 bright above (a lash band's top), +1 dark above
// (the margin's own polarity).
struct RetraceCase {
  cv::Mat unit, gy;
  std::vector<int> cols;
  Trace trace;
};
// The retrace's path may step 8 rows a column, at no cost.
constexpr int kJump = 8;
// No limbus crossings: the retrace's span stays 0.6 R either side.
const std::array<cv::Point2d, 2> kNoCrossings{cv::Point2d(NAN, NAN), cv::Point2d(NAN, NAN)};
RetraceCase RetraceOverAnEdge(float low_edge, int margin_row = 110, float polarity = -1) {
  RetraceCase k;
  k.trace = TraceOf(
      [margin_row](int x) { return std::abs(x - kCentre.x) < 0.85 * kRadius ? margin_row : 140.0; },
      &k.cols);
  k.unit = cv::Mat(300, static_cast<int>(k.cols.size()), CV_32F, cv::Scalar(0));
  for (size_t j = 0; j < k.cols.size(); ++j) {
    k.unit.at<float>(margin_row, static_cast<int>(j)) = 1.0f;
    k.unit.at<float>(140, static_cast<int>(j)) = low_edge;
  }
  k.gy = cv::Mat(300, 301, CV_32F, cv::Scalar(polarity));
  return k;
}

void Retrace(RetraceCase* k) {
  RetraceOverIris(k->unit, k->gy, k->cols, {0, 0}, kCentre, kRadius, 0.0, kJump, 0.0, 4, 3, 0.08,
                  kNoCrossings, &k->trace);
}

// Samples within 0.6 R of the iris centre's column kept on `row`.
int KeptOnRow(const Trace& t, double row) {
  int n = 0;
  for (const Sample& s : t.samples)
    if (std::abs(s.x - kCentre.x) < 0.6 * kRadius && s.kept && std::abs(s.y - row) < 0.5) ++n;
  return n;
}

TEST(DropOutliers, KeepsTheEdgeMostNeighboursFollow) {
  // Columns 0-19 on row 50, except every third from 6 to 15 on row 80 (a
  // second edge showing through): those are dropped, the rest stay; samples
  // outside the range given are not judged.
  std::vector<Sample> s(20);
  for (size_t j = 0; j < s.size(); ++j) {
    s[j].x = static_cast<double>(j);
    s[j].y = j >= 6 && j <= 15 && j % 3 == 0 ? 80 : 50;
    s[j].kept = true;
  }
  s[2].y = 80;  // an outlier outside the range judged
  DropOutliers(&s, 5, 16, 3, 1.0);
  for (size_t j = 0; j < s.size(); ++j)
    EXPECT_EQ(s[j].kept, s[j].y == 50 || j == 2) << "column " << j;
}

TEST(RetraceOverIris, APathWithNoEdgeOfItsOwnLeavesTheTracesEdge) {
  // Row 140's evidence is under min_edge_share (0.08): the path chosen near
  // the prediction carries no edge, so the trace's edge on row 110 stays.
  RetraceCase k = RetraceOverAnEdge(0.05f);
  Retrace(&k);
  for (const Sample& s : k.trace.samples) {
    if (std::abs(s.x - kCentre.x) >= 0.6 * kRadius) continue;
    EXPECT_TRUE(s.kept) << "x " << s.x;
    EXPECT_NEAR(s.y, 110, 0.5) << "x " << s.x;
  }
}

TEST(RetraceOverIris, APathWithAnEdgeReplacesTheTrace) {
  // Row 140 carries an edge (0.5 of a typical one): near the prediction, it wins.
  RetraceCase k = RetraceOverAnEdge(0.5f);
  Retrace(&k);
  EXPECT_GE(KeptOnRow(k.trace, 140), 10);
}

TEST(RetraceOverIris, ASeenWinnersGapsDoNotKeepTheTracesOtherEdge) {
  // Row 140 carries an edge except in three columns near the iris centre:
  // the winner still has an edge in most of its columns, so in those three
  // the trace's edge on row 110 (another edge) is not kept.
  RetraceCase k = RetraceOverAnEdge(0.5f);
  std::vector<size_t> gaps;
  for (size_t j = 0; j < k.cols.size() && gaps.size() < 3; ++j)
    if (k.cols[j] >= kCentre.x) gaps.push_back(j);
  for (size_t j : gaps) k.unit.at<float>(140, static_cast<int>(j)) = 0;
  Retrace(&k);
  EXPECT_GE(KeptOnRow(k.trace, 140), 10);
  for (size_t j : gaps) EXPECT_FALSE(k.trace.samples[j].kept) << "x " << k.cols[j];
}

// A peaked lid rises over the iris 0.3 R (12 px) above the quadratic through
// its sides; its margin edge (1) there against a weak edge (0.3) on the
// prediction's row. Bright above, it is a lash band's top and the prediction
// holds it to 0.15 R: the weak edge wins. Dark above, it is the margin's own
// polarity, held to 0.25 R: it stays.
TEST(RetraceOverIris, AMarginOfItsOwnPolarityMayLieFarFromThePrediction) {
  RetraceCase top = RetraceOverAnEdge(0.3f, 128, -1);
  Retrace(&top);
  EXPECT_GE(KeptOnRow(top.trace, 140), 10);
  RetraceCase margin = RetraceOverAnEdge(0.3f, 128, +1);
  Retrace(&margin);
  EXPECT_EQ(KeptOnRow(margin.trace, 140), 0);
  EXPECT_GE(KeptOnRow(margin.trace, 128), 10);
}

// A trace on the lash band's top (row 114, an edge of 1, bright above) within
// 0.7 R of the centre, on the margin (row 126, an edge of 0.6, dark above)
// beyond, where it passes through the lid's limbus crossings (0.8 R out).
// Held to the trace at 0.6 R, the retrace's ends lie on the band's top; its
// span widened to the crossings, they lie on the margin, and all of the
// retrace within 0.6 R is on it. Outside 0.6 R the trace stays.
TEST(RetraceOverIris, ASpanToTheCrossingsFreesItsEndsFromTheBandsTop) {
  const auto run = [](const std::array<cv::Point2d, 2>& crossings) {
    std::vector<int> cols;
    Trace t = TraceOf([](int x) { return std::abs(x - kCentre.x) < 0.7 * kRadius ? 114.0 : 126.0; },
                      &cols);
    cv::Mat unit(300, static_cast<int>(cols.size()), CV_32F, cv::Scalar(0));
    for (size_t j = 0; j < cols.size(); ++j) {
      unit.at<float>(114, static_cast<int>(j)) = 1.0f;
      unit.at<float>(126, static_cast<int>(j)) = 0.6f;
    }
    cv::Mat gy(300, 301, CV_32F, cv::Scalar(-1));
    gy.rowRange(120, 300).setTo(1);
    RetraceOverIris(unit, gy, cols, {0, 0}, kCentre, kRadius, 0.0, kJump, 0.0, 4, 3, 0.08,
                    crossings, &t);
    return t;
  };
  int within = 0;  // samples within 0.6 R of the centre's column
  for (int x = 100; x <= 300; x += 2) within += std::abs(x - kCentre.x) < 0.6 * kRadius;
  const Trace held = run(kNoCrossings);
  EXPECT_LT(KeptOnRow(held, 126), within);
  const double crossing = 0.8 * kRadius;
  const Trace spanned =
      run({cv::Point2d(kCentre.x - crossing, 126), cv::Point2d(kCentre.x + crossing, 126)});
  EXPECT_EQ(KeptOnRow(spanned, 126), within);
  for (const Sample& s : spanned.samples) {
    if (s.x == kCentre.x - 0.6 * kRadius || s.x == kCentre.x + 0.6 * kRadius) {
      EXPECT_NEAR(s.y, 114, 0.5) << "x " << s.x;  // 0.6 R out: the trace's own row
    }
  }
}

// A low lid (ptosis): the margin, an edge of 0.5 along row 142, lies below
// the pupil mask's row (150 − 20) where the retrace's ends are (0.6 R either
// side of the centre); the first trace leaves it over the middle (within 0.4
// R) for a stronger edge along row 120. The retrace's rows reach down to the
// chord of its ends, so the margin there is found. (Before, no path joined
// the ends through rows above 130, and the first trace stood.)
TEST(RetraceOverIris, ALowLidsEndsBelowThePupilMaskStillLetItRun) {
  std::vector<int> cols;
  Trace t =
      TraceOf([](int x) { return std::abs(x - kCentre.x) < 0.4 * kRadius ? 120.0 : 142.0; }, &cols);
  cv::Mat unit(300, static_cast<int>(cols.size()), CV_32F, cv::Scalar(0));
  for (size_t j = 0; j < cols.size(); ++j) {
    unit.at<float>(120, static_cast<int>(j)) = 1.0f;
    unit.at<float>(142, static_cast<int>(j)) = 0.5f;
  }
  const cv::Mat gy(300, 301, CV_32F, cv::Scalar(-1));
  RetraceOverIris(unit, gy, cols, {0, 0}, kCentre, kRadius, 20.0, kJump, 0.0, 4, 3, 0.08,
                  kNoCrossings, &t);
  int moved = 0, over = 0;
  for (const Sample& s : t.samples) {
    if (std::abs(s.x - kCentre.x) >= 0.4 * kRadius) continue;
    ++over;
    if (std::abs(s.y - 142) < 0.5 && s.kept) ++moved;
  }
  EXPECT_EQ(moved, over);
}

// Sclera 200 above row 200 - band_rows, a lower lid's band of grey `band` over
// the band_rows rows above row 200, skin 60 from row 200 down; an iris of
// radius 40 at (200, 150) (beside it, 0.9-1.8 R out, the band is read).
// Blurred by 1 px, as a photo.
cv::Mat DrawnLowerBand(int band_rows, double band) {
  cv::Mat img(300, 400, CV_32F, cv::Scalar(200));
  cv::circle(img, {200, 150}, 40, 60, -1, cv::LINE_AA);
  img.rowRange(200 - band_rows, 200).setTo(band);
  img.rowRange(200, img.rows).setTo(60);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  return img;
}

TEST(BandTopOverSclera, ABandDarkerThanTheScleraIsMeasuredBesideTheIris) {
  // The trace on the band's lower side, the skin edge at row 199.5.
  const Trace t = TraceOf([](int) { return 199.5; });
  std::vector<int> cols;
  for (const Sample& q : t.samples) cols.push_back(static_cast<int>(q.x));
  const double w =
      BandTopOverSclera(Gy(DrawnLowerBand(8, 140)), cols, {0, 0}, kCentre, kRadius, 3, 16, t);
  EXPECT_NEAR(w, 8, 0.5);
  // A band as bright as the sclera has no top to see: no width.
  EXPECT_TRUE(std::isnan(
      BandTopOverSclera(Gy(DrawnLowerBand(8, 200)), cols, {0, 0}, kCentre, kRadius, 3, 16, t)));
  // One too narrow to part from its lower side within `gap` rows: none either.
  EXPECT_TRUE(std::isnan(
      BandTopOverSclera(Gy(DrawnLowerBand(2, 140)), cols, {0, 0}, kCentre, kRadius, 3, 16, t)));
}

TEST(KeptOnBothSides, AGapOverThePupilsColumnWiderThanTheReachIsNotBridged) {
  // Kept every 2 px except within 20 px of x = 200 (a glare band there).
  Trace t = TraceOf([](int) { return 125.0; });
  for (Sample& s : t.samples) s.kept = std::abs(s.x - 200) > 20;
  EXPECT_FALSE(KeptOnBothSides(t.samples, 200, 12));  // nothing within 12 px
  EXPECT_TRUE(KeptOnBothSides(t.samples, 200, 24));   // 22 px either side
  EXPECT_FALSE(KeptOnBothSides(t.samples, 180, 12));  // kept on the left only
  t.samples[50].kept = true;                          // x = 200 itself
  EXPECT_TRUE(KeptOnBothSides(t.samples, 200, 12));
}

}  // namespace
}  // namespace lidcal::measure::detail
