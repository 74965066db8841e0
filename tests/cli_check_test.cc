// `lidcal check` and the CLI core through the real binary: every bad input gets
// one line on stderr naming the file (and field), a documented exit code, and
// nothing on stdout.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "test_util.h"

namespace lidcal {
namespace {

using testing::RunBinary;
using testing::RunResult;

const std::string& Bin() {
  static const std::string bin = testing::Env("LIDCAL_BIN");
  return bin;
}

class CheckCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(Bin().empty()) << "LIDCAL_BIN is not set (run through ctest)";
    cv::Mat img(120, 240, CV_8UC3);
    cv::randu(img, 0, 255);
    for (const char* name : {"board.jpg", "gaze_000.jpg", "gaze_up15.jpg", "gaze_dn15.jpg"}) {
      cv::imwrite((dir_ / name).string(), img);
    }
    manifest_ = R"({"format": "lidcal.session/1",
      "board": {"image": "board.jpg", "type": "checkerboard", "inner_corners": [9, 6], "square_mm": 4},
      "images": [{"file": "gaze_000.jpg", "gaze_deg": 0}, {"file": "gaze_up15.jpg", "gaze_deg": 15},
                 {"file": "gaze_dn15.jpg", "gaze_deg": -15}]})";
    testing::WriteFile(dir_ / "session.json", manifest_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // Expects exit `code`, empty stdout, and exactly one stderr line holding `needles`.
  void ExpectOneLineError(const RunResult& r, int code, const std::vector<std::string>& needles) {
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    const auto lines = r.ErrLines();
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind("lidcal check: ", 0), 0u) << lines[0];
    for (const std::string& n : needles) EXPECT_NE(lines[0].find(n), std::string::npos) << lines[0];
  }
  testing::TempDir dir_;
  std::string manifest_;
};

TEST_F(CheckCli, HelpAndUsage) {
  RunResult r = RunBinary(Bin(), {"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("check"), std::string::npos);
  r = RunBinary(Bin(), {"check", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--image"), std::string::npos);
  r = RunBinary(Bin(), {"--version"});
  EXPECT_EQ(r.exit_code, 0);
  // The version, the commit built and the libraries' versions.
  for (const char* part : {"lidcal 0.", "(commit ", "OpenCV 4.", "Ceres 2.", "AprilTag 3."})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << " in " << r.out;
  EXPECT_EQ(RunBinary(Bin(), {}).exit_code, 2);
  EXPECT_EQ(RunBinary(Bin(), {"check", "--no-such-flag"}).exit_code, 2);
  EXPECT_EQ(RunBinary(Bin(), {"frobnicate"}).exit_code, 2);
  EXPECT_EQ(RunBinary(Bin(), {"check"}).exit_code, 2);
}

TEST_F(CheckCli, ValidSessionPrintsWhatItHolds) {
  const RunResult r = RunBinary(Bin(), {"check", Path("session.json")});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("checkerboard, 9x6 inner corners, 4 mm squares"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("3 angles (3 fit, 0 validation), 240x120 px"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ok: the session is valid"), std::string::npos);
}

TEST_F(CheckCli, BadManifests) {
  ExpectOneLineError(RunBinary(Bin(), {"check", Path("nope.json")}), 3,
                     {Path("nope.json"), "file not found"});
  ExpectOneLineError(RunBinary(Bin(), {"check", dir_.path().string()}), 3, {"is a directory"});
  testing::WriteFile(dir_ / "empty.json", "");
  ExpectOneLineError(RunBinary(Bin(), {"check", Path("empty.json")}), 3, {"empty.json", "empty"});
  testing::WriteFile(dir_ / "bad.json", "{\"format\": \"lidcal.session/1\",\n\"board\": [}");
  ExpectOneLineError(RunBinary(Bin(), {"check", Path("bad.json")}), 3,
                     {"bad.json", "malformed JSON", "line 2"});
  std::string m = manifest_;
  m.replace(m.find("\"gaze_deg\": 0"), 13, "\"gaze_deg\": 5");
  testing::WriteFile(dir_ / "no0.json", m);
  ExpectOneLineError(RunBinary(Bin(), {"check", Path("no0.json")}), 3,
                     {"no0.json", "images:", "gaze_deg 0"});
  m = manifest_;
  m.replace(m.find("\"gaze_deg\": -15"), 15, "\"gaze_deg\": \"down\"");
  testing::WriteFile(dir_ / "nan.json", m);
  ExpectOneLineError(RunBinary(Bin(), {"check", Path("nan.json")}), 3,
                     {"images[2].gaze_deg: expected a number"});
}

TEST_F(CheckCli, TruncatedPhotoInASessionIsFoundByDecoding) {
  cv::Mat img(120, 240, CV_8UC3);
  cv::randu(img, 0, 255);
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", img, buf);
  testing::WriteFile(dir_ / "gaze_up15.jpg",
                     std::string(buf.begin(), buf.begin() + buf.size() * 2 / 3));
  ExpectOneLineError(RunBinary(Bin(), {"check", Path("session.json")}), 3,
                     {Path("gaze_up15.jpg"), "corrupt or truncated JPEG"});
}

TEST_F(CheckCli, BadImages) {
  testing::WriteFile(dir_ / "text.jpg", "this is not a photo\n");
  ExpectOneLineError(RunBinary(Bin(), {"check", "--image", Path("text.jpg")}), 3,
                     {"text.jpg", "not an image"});
  testing::WriteFile(dir_ / "zero.jpg", "");
  ExpectOneLineError(RunBinary(Bin(), {"check", "--image", Path("zero.jpg")}), 3,
                     {"zero.jpg", "empty"});
  ExpectOneLineError(
      RunBinary(Bin(), {"check", "--image", Path("gaze_000.jpg"), "--max-pixels", "1000"}), 3,
      {"gaze_000.jpg", "over the limit of 1000 pixels"});
  // A PNG header claiming 100000 x 100000 pixels.
  std::vector<unsigned char> buf;
  cv::imencode(".png", cv::Mat(1, 1, CV_8UC1, cv::Scalar(0)), buf);
  std::string png(buf.begin(), buf.end());
  for (int i = 0; i < 4; ++i)
    png[16 + i] = png[20 + i] = static_cast<char>((100000u >> (24 - 8 * i)) & 0xFF);
  testing::WriteFile(dir_ / "huge.png", png);
  ExpectOneLineError(RunBinary(Bin(), {"check", "--image", Path("huge.png")}), 3,
                     {"huge.png", "100000x100000"});
  ExpectOneLineError(RunBinary(Bin(), {"check", "--image", Path("space and ünïcode \xff.jpg")}), 3,
                     {"space and", "file not found"});
  const RunResult ok = RunBinary(Bin(), {"check", "--image", Path("gaze_000.jpg")});
  EXPECT_EQ(ok.exit_code, 0);
  EXPECT_NE(ok.out.find("240x120 JPEG, 8-bit, 3 channels"), std::string::npos) << ok.out;
}

TEST_F(CheckCli, RenderedSampleSessionIsValid) {
  const std::string render = testing::Env("LIDCAL_RENDER_BIN");
  ASSERT_FALSE(render.empty());
  const RunResult r =
      RunBinary(render, {"-o", Path("rendered"), "--px-per-mm", "5", "--board", "apriltag"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const RunResult c = RunBinary(Bin(), {"check", Path("rendered/session.json")});
  EXPECT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("AprilTag grid tag36h11, 6x4 tags"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("5 angles (3 fit, 2 validation)"), std::string::npos) << c.out;
}

}  // namespace
}  // namespace lidcal
