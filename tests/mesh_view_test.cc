// The CG view the report draws (render/mesh_view.h): a known mesh and eyeball
// land where the homography puts them, the front-most surface wins, and the
// iris follows the gaze.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "lidcal/render/mesh_view.h"

namespace lidcal::render {
namespace {

// 10 px/mm, y up on the plane is up in the image, plane origin at (100, 100).
const cv::Matx33d kPxFromPlane(10, 0, 100, 0, -10, 100, 0, 0, 1);

// A square [-s, s]² at depth z, two triangles.
MeshDepth Square(double s, double z) {
  return MeshDepth({{-s, -s, z}, {s, -s, z}, {s, s, z}, {-s, s, z}}, {0, 1, 2, 0, 2, 3});
}

TEST(MeshView, DepthPicksTheFrontSurfaceAndItsNormal) {
  const MeshDepth two({{-5, -5, 0},
                       {5, -5, 0},
                       {5, 5, 0},
                       {-5, 5, 0},
                       {-1, -1, 2},
                       {1, -1, 2},
                       {1, 1, 2},
                       {-1, 1, 2}},
                      {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 7, 6 /* wound the other way */});
  const auto centre = two.At(0.2, 0.1);
  ASSERT_TRUE(centre);
  EXPECT_DOUBLE_EQ(centre->z_mm, 2);
  EXPECT_NEAR(centre->normal[2], 1, 1e-12);  // facing the camera whatever the winding
  const auto side = two.At(3, -4);
  ASSERT_TRUE(side);
  EXPECT_DOUBLE_EQ(side->z_mm, 0);
  EXPECT_FALSE(two.At(6, 0));
}

TEST(MeshView, TheMeshCoversTheAreaTheHomographyGivesIt) {
  const cv::Mat img = RenderMeshView(Square(5, 0), {}, kPxFromPlane, {200, 200});
  ASSERT_EQ(img.type(), CV_8UC3);
  cv::Mat grey, skin;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  // Background is near black; count skin pixels weighted by coverage.
  double covered = 0;
  const double bg = grey.at<unsigned char>(0, 0), full = grey.at<unsigned char>(100, 100);
  ASSERT_GT(full, bg + 50);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x)
      covered += std::clamp((grey.at<unsigned char>(y, x) - bg) / (full - bg), 0.0, 1.0);
  EXPECT_NEAR(covered, 100.0 * 100.0, 100.0);  // 10 mm square at 10 px/mm, edges antialiased
  EXPECT_LT(grey.at<unsigned char>(100, 48), bg + 2);  // 5.2 mm left of centre: outside
}

TEST(MeshView, TheIrisFollowsTheGazeAndHidesBehindTheSkin) {
  for (double gaze : {0.0, 15.0, -15.0}) {
    const std::vector<MeshViewEye> eye = {{cv::Vec3d(0, 0, 0), 12.0, gaze}};
    const cv::Mat img = RenderMeshView(MeshDepth({}, {}), eye, kPxFromPlane, {300, 300});
    cv::Mat grey, dark;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    cv::threshold(grey, dark, 60, 255, cv::THRESH_BINARY_INV);  // the pupil (darkest)
    // Only inside the eyeball's disc (the background is dark too).
    cv::Mat disc = cv::Mat::zeros(grey.size(), CV_8U);
    cv::circle(disc, {100, 100}, 110, 255, -1);
    dark &= disc;
    const cv::Moments m = cv::moments(dark, true);
    ASSERT_GT(m.m00, 0) << gaze;
    // The pupil's centre at 12 sin(gaze) mm up.
    EXPECT_NEAR((100 - m.m01 / m.m00) / 10, 12 * std::sin(gaze * M_PI / 180), 0.1) << gaze;
    // Its area: a 2 mm disc foreshortened by cos(gaze), at 100 px per mm².
    EXPECT_NEAR(m.m00, M_PI * 4 * 100 * std::cos(gaze * M_PI / 180), 60) << gaze;
  }
  // Skin 1 mm in front of the globe's apex hides it.
  const std::vector<MeshViewEye> eye = {{cv::Vec3d(0, 0, 0), 12.0, 0.0}};
  const cv::Mat covered = RenderMeshView(Square(20, 13), eye, kPxFromPlane, {200, 200});
  const cv::Mat bare = RenderMeshView(Square(20, 13), {}, kPxFromPlane, {200, 200});
  EXPECT_EQ(cv::norm(covered, bare, cv::NORM_INF), 0);
}

TEST(MeshView, OptionsAreChecked) {
  MeshViewOptions o;
  o.supersamples = 7;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("supersamples"), std::string::npos);
  EXPECT_THROW(RenderMeshView(Square(1, 0), {}, kPxFromPlane, {10, 10}, o), std::invalid_argument);
}

}  // namespace
}  // namespace lidcal::render
