// The measure stage's private evidence rules for the lids over the pupil and
// the iris, on drawn eyes whose geometry is exact.
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "drawn_gradient.h"
#include "lid_evidence.h"

namespace lidcal::measure::detail {
namespace {

// Sclera 200, iris `iris` (radius 40 px at (200, 150)), pupil 10 (radius
// 15 px, concentric); lid skin 120 over the rows above lid_row, with a lash
// band of grey `band` over its lowest band_rows rows. Blurred by 1 px, as a
// photo.
cv::Mat DrawnPupil(int lid_row, int band_rows = 0, double band = 50, double iris = 60) {
  cv::Mat img(300, 400, CV_32F, cv::Scalar(200));
  cv::circle(img, {200, 150}, 40, iris, -1, cv::LINE_AA);
  cv::circle(img, {200, 150}, 15, 10, -1, cv::LINE_AA);
  img.rowRange(0, lid_row).setTo(120);
  if (band_rows > 0) img.rowRange(lid_row - band_rows, lid_row).setTo(band);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  return img;
}

using lidcal::testing::Gy;

TEST(PupilTopHidden, WhereTheLidCoversThePupilsTop) {
  // The lid's edge at row 145, 5 px above the centre: it covers the pupil's
  // outline where that lies above row 145, |dx| < sqrt(15² − 5²) = 14.1.
  const std::vector<int> cols = {170, 186, 192, 200, 208, 214, 230};
  const std::vector<char> hidden = PupilTopHidden(Gy(DrawnPupil(145)), cols, {200, 150}, 15, 1);
  EXPECT_EQ(hidden, (std::vector<char>{0, 0, 1, 1, 1, 0, 0}));
}

TEST(PupilTopHidden, NoneWhenTheLidClearsThePupil) {
  const std::vector<int> cols = {186, 192, 200, 208, 214};
  const std::vector<char> hidden = PupilTopHidden(Gy(DrawnPupil(115)), cols, {200, 150}, 15, 1);
  EXPECT_EQ(hidden, (std::vector<char>{0, 0, 0, 0, 0}));
}

// DrawnPupil's iris and pupil under a lower lid of grey `lid` over the rows
// from lid_row down.
cv::Mat DrawnLowerLid(int lid_row, double lid) {
  cv::Mat img(300, 400, CV_32F, cv::Scalar(200));
  cv::circle(img, {200, 150}, 40, 60, -1, cv::LINE_AA);
  cv::circle(img, {200, 150}, 15, 10, -1, cv::LINE_AA);
  img.rowRange(lid_row, img.rows).setTo(lid);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  return img;
}

TEST(PupilBottomHidden, WhereABrightLidTouchesThePupilsBottom) {
  // Lid skin 120 from row 164: where the outline's bottom lies below it
  // (|dx| < 5.4) the pupil meets the lid there, an edge twice the iris's.
  const std::vector<int> cols = {188, 197, 200, 203, 212};
  EXPECT_EQ(PupilBottomHidden(Gy(DrawnLowerLid(164, 120)), cols, {200, 150}, 15, 1),
            (std::vector<char>{0, 1, 1, 1, 0}));
}

TEST(PupilBottomHidden, WhereADarkLidCoversThePupilsBottom) {
  // A lid of grey 30 (darker than the iris) from row 156 covers the outline's
  // bottom wherever it is read (|dx| < 13): no edge, or a faint one, there.
  const std::vector<int> cols = {180, 188, 200, 212, 220};
  EXPECT_EQ(PupilBottomHidden(Gy(DrawnLowerLid(156, 30)), cols, {200, 150}, 15, 1),
            (std::vector<char>{0, 1, 1, 1, 0}));
}

TEST(PupilBottomHidden, NoneWhenTheLidClearsThePupil) {
  const std::vector<int> cols = {188, 197, 200, 203, 212};
  EXPECT_EQ(PupilBottomHidden(Gy(DrawnLowerLid(200, 120)), cols, {200, 150}, 15, 1),
            (std::vector<char>{0, 0, 0, 0, 0}));
}

TEST(PupilBottomHidden, NoneWithoutAReferenceOnThePupilsTop) {
  // A lid as dark as the pupil down to the centre's row hides the pupil's
  // top, so there is no reference edge to compare the bottom with: nothing is
  // called hidden, though the bottom's outline shows in full.
  cv::Mat img(300, 400, CV_32F, cv::Scalar(200));
  cv::circle(img, {200, 150}, 40, 60, -1, cv::LINE_AA);
  cv::circle(img, {200, 150}, 15, 10, -1, cv::LINE_AA);
  img.rowRange(0, 150).setTo(10);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  const std::vector<int> cols = {188, 197, 200, 203, 212};
  EXPECT_EQ(PupilBottomHidden(Gy(img), cols, {200, 150}, 15, 1),
            (std::vector<char>{0, 0, 0, 0, 0}));
}

TEST(BrightEdgeBelow, TheLashBandsTopOverThePupilIsNotTheMargin) {
  // Skin 120, a 6-row lash band 50, then the pupil 10 from row 145: two
  // bright-above edges in the pupil's column, at rows 138.5 and 144.5.
  const cv::Mat gy = Gy(DrawnPupil(145, 6));
  const int x = 200;
  const auto strongest = [&](int from, int to) {
    int best = from;
    for (int y = from; y <= to; ++y)
      if (gy.at<float>(y, x) < gy.at<float>(best, x)) best = y;
    return best;
  };
  const int top = strongest(134, 141), margin = strongest(142, 148);
  EXPECT_TRUE(BrightEdgeBelow(gy, x, top, -gy.at<float>(top, x), 10));
  EXPECT_FALSE(BrightEdgeBelow(gy, x, margin, -gy.at<float>(margin, x), 10));
  // Without the band, the lid's one edge over the pupil is the margin.
  const cv::Mat bare = Gy(DrawnPupil(145));
  EXPECT_FALSE(BrightEdgeBelow(bare, x, 144, -bare.at<float>(144, x), 10));
}

TEST(DarkBandBelow, TheTopOfALashBandOverTheIrisIsNotTheMargin) {
  // The lid at row 125, over the iris beside the pupil (column 180); a 6-row
  // lash band over its lowest rows, its top at row 118.5.
  const int x = 180, top = 119;
  // A band of 30 over a light iris (160) or a dark one (60): its lower side
  // steps up by at least a fifth of its top's step down (from the skin's 120).
  for (double iris : {160.0, 60.0}) {
    const cv::Mat gy = Gy(DrawnPupil(125, 6, 30, iris));
    EXPECT_TRUE(DarkBandBelow(gy, x, top, -gy.at<float>(top, x), 10, 2)) << iris;
  }
  // A band of 50 over an iris of 60: the step up (10) is a seventh of the top's
  // (70), the band merging into the iris, and its top may be the margin.
  const cv::Mat merged = Gy(DrawnPupil(125, 6, 50, 60));
  EXPECT_FALSE(DarkBandBelow(merged, x, top, -merged.at<float>(top, x), 10, 2));
  // The band's lower edge must run along the lid: a short bright spot under the
  // top in one column alone is no band.
  cv::Mat spot = DrawnPupil(125, 6, 50, 60);
  cv::circle(spot, {x, 123}, 1, 200, -1);
  const cv::Mat spot_gy = Gy(spot);
  const float strength = -spot_gy.at<float>(top, x);
  EXPECT_TRUE(DarkBandBelow(spot_gy, x, top, strength, 10, 0));  // its own column alone
  EXPECT_FALSE(DarkBandBelow(spot_gy, x, top, strength, 10, 4));
}

}  // namespace
}  // namespace lidcal::measure::detail
