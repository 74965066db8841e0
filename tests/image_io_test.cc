#include "lidcal/core/image_io.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "lidcal/core/error.h"
#include "test_util.h"

namespace lidcal {
namespace {

std::string Encode(const cv::Mat& m, const std::string& ext, std::vector<int> params = {}) {
  std::vector<unsigned char> buf;
  EXPECT_TRUE(cv::imencode(ext, m, buf, params));
  return std::string(buf.begin(), buf.end());
}

cv::Mat Noise(int w, int h, int type) {
  cv::Mat m(h, w, type);
  cv::randu(m, 0, 255);
  return m;
}

std::string ErrorOf(const std::string& bytes, const ImageLoadOptions& options = {}) {
  try {
    DecodeImage(bytes, "photo.jpg", options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ImageIo, ColourJpegRoundTrip) {
  const cv::Mat src(30, 40, CV_8UC3, cv::Scalar(10, 120, 240));
  const Image img = DecodeImage(Encode(src, ".jpg", {cv::IMWRITE_JPEG_QUALITY, 100}), "a.jpg");
  EXPECT_EQ(img.info.format, ImageFormat::kJpeg);
  ASSERT_EQ(img.bgr.type(), CV_8UC3);
  EXPECT_EQ(img.bgr.size(), cv::Size(40, 30));
  const cv::Vec3b p = img.bgr.at<cv::Vec3b>(15, 20);
  EXPECT_NEAR(p[0], 10, 3);  // BGR order kept
  EXPECT_NEAR(p[2], 240, 3);
}

TEST(ImageIo, GreyJpegBecomesThreeEqualChannels) {
  const cv::Mat src(20, 20, CV_8UC1, cv::Scalar(77));
  const Image img = DecodeImage(Encode(src, ".jpg"), "g.jpg");
  EXPECT_EQ(img.info.channels, 1);
  const cv::Vec3b p = img.bgr.at<cv::Vec3b>(5, 5);
  EXPECT_EQ(p[0], p[1]);
  EXPECT_EQ(p[1], p[2]);
  EXPECT_NEAR(p[0], 77, 2);
}

TEST(ImageIo, SixteenBitAndAlphaPng) {
  cv::Mat deep(10, 12, CV_16UC1, cv::Scalar(65535));
  deep.at<unsigned short>(0, 0) = 0;
  const Image a = DecodeImage(Encode(deep, ".png"), "d.png");
  EXPECT_EQ(a.info.bit_depth, 16);
  EXPECT_EQ(a.bgr.at<cv::Vec3b>(5, 5)[0], 255);
  EXPECT_EQ(a.bgr.at<cv::Vec3b>(0, 0)[0], 0);

  cv::Mat rgba(10, 12, CV_8UC4, cv::Scalar(1, 2, 3, 0));
  const Image b = DecodeImage(Encode(rgba, ".png"), "a.png");
  EXPECT_EQ(b.info.channels, 4);
  EXPECT_EQ(b.bgr.type(), CV_8UC3);
  EXPECT_EQ(b.bgr.at<cv::Vec3b>(3, 3), cv::Vec3b(1, 2, 3));  // colour kept, alpha dropped
}

TEST(ImageIo, OtherFormats) {
  const cv::Mat src = Noise(16, 9, CV_8UC3);
  for (const char* ext : {".bmp", ".ppm", ".tiff"}) {
    const Image img = DecodeImage(Encode(src, ext), std::string("x") + ext);
    EXPECT_EQ(img.bgr.size(), cv::Size(16, 9)) << ext;
    EXPECT_EQ(cv::norm(img.bgr, src, cv::NORM_INF), 0) << ext;
  }
}

TEST(ImageIo, ExifOrientationIsApplied) {
  cv::Mat src(20, 40, CV_8UC1, cv::Scalar(0));
  src(cv::Rect(0, 0, 8, 8)).setTo(255);  // bright block at the stored top-left
  const std::string jpeg = Encode(src, ".jpg", {cv::IMWRITE_JPEG_QUALITY, 100});
  const std::string rotated = jpeg.substr(0, 2) + testing::ExifApp1(6) + jpeg.substr(2);
  const Image img = DecodeImage(rotated, "r.jpg");
  EXPECT_EQ(img.info.orientation, 6);
  EXPECT_EQ(img.info.width, 20);
  EXPECT_EQ(img.info.height, 40);
  ASSERT_EQ(img.bgr.size(), cv::Size(20, 40));
  // Orientation 6: rotate 90° clockwise, so the stored top-left lands top-right.
  EXPECT_GT(img.bgr.at<cv::Vec3b>(3, 16)[0], 200);
  EXPECT_LT(img.bgr.at<cv::Vec3b>(3, 3)[0], 50);

  ImageLoadOptions raw;
  raw.apply_orientation = false;
  EXPECT_EQ(DecodeImage(rotated, "r.jpg", raw).bgr.size(), cv::Size(40, 20));
  EXPECT_EQ(ParseImageHeader(rotated, "r.jpg").width, 20);
}

TEST(ImageIo, TruncatedAndCorruptData) {
  const std::string jpeg = Encode(Noise(200, 150, CV_8UC3), ".jpg");
  EXPECT_EQ(
      ErrorOf(jpeg.substr(0, jpeg.size() * 6 / 10)).find("photo.jpg: corrupt or truncated JPEG"),
      0u);
  EXPECT_EQ(ErrorOf(jpeg.substr(0, 100)).find("photo.jpg: truncated JPEG"), 0u)
      << ErrorOf(jpeg.substr(0, 100));
  const std::string png = Encode(Noise(200, 150, CV_8UC3), ".png");
  EXPECT_EQ(ErrorOf(png.substr(0, png.size() / 2)),
            "photo.jpg: truncated PNG (no IEND chunk at the end)");
  EXPECT_EQ(ErrorOf(png.substr(0, 20)), "photo.jpg: truncated or corrupt PNG header");
  EXPECT_EQ(ErrorOf("hello, I am text\n"),
            "photo.jpg: not an image lidcal can read (expected JPEG, PNG, TIFF, BMP or PNM data)");
  EXPECT_EQ(ErrorOf(""), "photo.jpg: file is empty (0 bytes)");
}

TEST(ImageIo, PixelLimitIsCheckedBeforeDecoding) {
  // A PNG whose header claims 100000 x 100000 pixels; no pixel data follows.
  std::string png = Encode(cv::Mat(1, 1, CV_8UC1, cv::Scalar(0)), ".png");
  const auto put32 = [&](size_t pos, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) png[pos + i] = static_cast<char>(v >> (24 - 8 * i));
  };
  put32(16, 100000);
  put32(20, 100000);
  EXPECT_EQ(ErrorOf(png),
            "photo.jpg: image is 100000x100000 pixels, over the limit of 100000000 pixels "
            "(--max-pixels)");
  ImageLoadOptions small;
  small.max_pixels = 100;
  EXPECT_NE(
      ErrorOf(Encode(Noise(20, 20, CV_8UC3), ".jpg"), small).find("over the limit of 100 pixels"),
      std::string::npos);
  ImageLoadOptions bad;
  bad.max_pixels = std::int64_t{1} << 31;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_pixels"), std::string::npos);
}

TEST(ImageIo, FileErrorsNameTheFile) {
  testing::TempDir dir;
  try {
    LoadImage(dir / "nope.jpg");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "nope.jpg").string() + ": file not found");
  }
  try {
    LoadImage(dir.path());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir.path().string() + ": is a directory, expected a file");
  }
}

}  // namespace
}  // namespace lidcal
