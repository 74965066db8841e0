#include "lidcal/core/session.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "lidcal/core/error.h"
#include "test_util.h"

namespace lidcal {
namespace {

// A small valid session on disk; tests change `manifest` and call Load().
class SessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const cv::Mat img(100, 200, CV_8UC3, cv::Scalar(90, 100, 110));
    for (const char* name : {"board.jpg", "g0.jpg", "g15.jpg", "gm15.jpg", "g7.jpg"}) {
      cv::imwrite((dir_ / name).string(), img);
    }
    cv::imwrite((dir_ / "small.jpg").string(), cv::Mat(50, 100, CV_8UC3, cv::Scalar(0)));
    manifest_ = Json::parse(R"({
      "format": "lidcal.session/1", "subject": "actor_017",
      "board": {"image": "board.jpg", "type": "checkerboard", "inner_corners": [9, 6], "square_mm": 4.0},
      "images": [
        {"file": "g0.jpg", "gaze_deg": 0},
        {"file": "g15.jpg", "gaze_deg": 15},
        {"file": "gm15.jpg", "gaze_deg": -15},
        {"file": "g7.jpg", "gaze_deg": 7.5, "role": "validation"}],
      "eyes": {"right": {"roi": [10, 10, 60, 40]}, "left": {"roi": [120, 10, 60, 40]}}
    })");
  }
  Session Load() {
    testing::WriteFile(dir_ / "session.json", manifest_.dump());
    return LoadSession(dir_ / "session.json");
  }
  // The error text after the manifest path and ": ".
  std::string Error() {
    try {
      Load();
    } catch (const InputError& e) {
      const std::string prefix = (dir_ / "session.json").string() + ": ";
      const std::string what = e.what();
      EXPECT_EQ(what.find(prefix), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos);
      return what.substr(prefix.size());
    }
    return "(no error)";
  }
  testing::TempDir dir_;
  Json manifest_;
};

TEST_F(SessionTest, ValidSessionLoads) {
  manifest_["images"][1]["file"] = Json::array({"g15.jpg", "g7.jpg"});
  manifest_["images"][0]["gaze"] = 1;  // unknown: a warning, not an error
  const Session s = Load();
  EXPECT_EQ(s.subject, "actor_017");
  EXPECT_EQ(s.board.type, BoardSpec::Type::kCheckerboard);
  EXPECT_EQ(s.board.checkerboard.cols, 9);
  EXPECT_EQ(s.board.checkerboard.rows, 6);
  EXPECT_DOUBLE_EQ(s.board.checkerboard.square_mm, 4.0);
  ASSERT_EQ(s.images.size(), 4u);
  EXPECT_EQ(s.images[1].files.size(), 2u);
  EXPECT_EQ(s.images[3].role, ImageRole::kValidation);
  EXPECT_EQ(s.Neutral().files[0].filename(), "g0.jpg");
  EXPECT_EQ(s.image_width, 200);
  EXPECT_EQ(s.image_height, 100);
  ASSERT_TRUE(s.eyes.right.has_value());
  EXPECT_DOUBLE_EQ(s.eyes.right->w, 60);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("images[0].gaze: unknown field (ignored)"), std::string::npos);
}

TEST_F(SessionTest, AMistypedFieldIsAnErrorNamingTheKnownOne) {
  manifest_["images"][3].erase("role");
  manifest_["images"][3]["rol"] = "validation";
  EXPECT_EQ(Error(), "images[3].rol: unknown field; did you mean role?");
  manifest_["images"][3].erase("rol");
  manifest_["images"][3]["gaze_dge"] = 1;  // two letters swapped: distance 1
  EXPECT_EQ(Error(), "images[3].gaze_dge: unknown field; did you mean gaze_deg?");
  manifest_["images"][3].erase("gaze_dge");
  manifest_["bord"] = manifest_["board"];
  EXPECT_EQ(Error(), "bord: unknown field; did you mean board?");
  manifest_.erase("bord");
  manifest_["images"][3]["comment"] = "far from every known name";  // stays a warning
  EXPECT_EQ(Error(), "(no error)");
}

TEST_F(SessionTest, ExactlyOneNeutralImage) {
  manifest_["images"][0]["gaze_deg"] = 5;
  EXPECT_EQ(Error(), "images: no image has gaze_deg 0; exactly one is required");
  manifest_["images"][0]["gaze_deg"] = 0;
  manifest_["images"][2]["gaze_deg"] = -0.0;
  EXPECT_EQ(
      Error(),
      "images[2].gaze_deg: a second 0° image (images[0] is one); exactly one image has gaze_deg 0");
}

TEST_F(SessionTest, NoDuplicateAngleWithinARole) {
  manifest_["images"][2]["gaze_deg"] = 15;
  EXPECT_EQ(Error().find("images[2].gaze_deg: 15 is already given by images[1] (role fit)"), 0u);
  // The same angle in the other role is fine.
  manifest_["images"][2]["gaze_deg"] = 7.5;
  EXPECT_NO_THROW(Load());
}

TEST_F(SessionTest, AngleTypeAndRange) {
  manifest_["images"][1]["gaze_deg"] = "15";
  EXPECT_EQ(Error(), "images[1].gaze_deg: expected a number, got a string \"15\"");
  manifest_["images"][1]["gaze_deg"] = 75;
  EXPECT_EQ(Error(), "images[1].gaze_deg: value 75 is out of range [-60, 60]");
  manifest_["images"][1].erase("gaze_deg");
  EXPECT_EQ(Error(), "images[1].gaze_deg: missing field");
}

TEST_F(SessionTest, Roles) {
  manifest_["images"][3]["role"] = "test";
  EXPECT_EQ(Error(), "images[3].role: expected \"fit\" or \"validation\", got \"test\"");
  manifest_["images"][3]["role"] = "fit";
  manifest_["images"][0]["role"] = "validation";
  EXPECT_EQ(Error(), "images[0].role: the 0° image must have role \"fit\"");
}

TEST_F(SessionTest, Format) {
  manifest_["format"] = "lidcal.session/9";
  EXPECT_EQ(Error(),
            "format: version \"lidcal.session/9\" is not supported (this lidcal reads "
            "\"lidcal.session/1\")");
}

TEST_F(SessionTest, Files) {
  manifest_["images"][1]["file"] = "missing.jpg";
  EXPECT_EQ(Error(), "images[1].file: " + (dir_ / "missing.jpg").string() + ": file not found");
  manifest_["images"][1]["file"] = "small.jpg";
  EXPECT_EQ(Error(),
            "images[1].file: 100x50 differs from images[0].file (200x100); gaze photos must come "
            "from one fixed camera");
  manifest_["images"][1]["file"] = Json::array();
  EXPECT_EQ(Error(), "images[1].file: expected at least one file");
  manifest_["images"][1]["file"] = "g15.jpg";
  testing::WriteFile(dir_ / "text.jpg", "not a photo");
  manifest_["board"]["image"] = "text.jpg";
  EXPECT_EQ(Error().find("board.image: " + (dir_ / "text.jpg").string() + ": not an image"), 0u);
  manifest_["board"]["image"] = Json::array({"board.jpg", ""});
  EXPECT_EQ(Error(), "board.image[1]: expected a file name, got an empty string");
}

TEST_F(SessionTest, BoardSpec) {
  manifest_["board"]["square_mm"] = -4;
  EXPECT_EQ(Error(), "board.square_mm: expected a positive number, got -4");
  manifest_["board"].erase("square_mm");
  EXPECT_EQ(Error(), "board.square_mm: missing field");
  manifest_["board"]["square_mm"] = 4;
  manifest_["board"]["inner_corners"] = {9};
  EXPECT_EQ(Error(), "board.inner_corners: expected [cols, rows]");
  manifest_["board"]["inner_corners"] = {9, 1};
  EXPECT_EQ(Error(), "board.inner_corners[1]: value 1 is out of range [2, 200]");
  manifest_["board"]["type"] = "charuco";
  EXPECT_EQ(Error(), "board.type: expected \"checkerboard\" or \"apriltag_grid\", got \"charuco\"");
}

TEST_F(SessionTest, AprilTagGridSpec) {
  manifest_["board"] = Json::parse(R"({"image": "board.jpg", "type": "apriltag_grid",
      "family": "tag36h11", "cols": 6, "rows": 4, "tag_mm": 5, "gap_mm": 1.5, "first_id": 10})");
  const Session s = Load();
  EXPECT_EQ(s.board.type, BoardSpec::Type::kAprilTagGrid);
  EXPECT_EQ(s.board.apriltag_grid.first_id, 10);
  manifest_["board"]["family"] = "tag99h1";
  EXPECT_EQ(Error().find("board.family: unknown AprilTag family \"tag99h1\""), 0u);
  manifest_["board"]["family"] = "tag16h5";
  EXPECT_EQ(Error(), "board: ids 10..33 exceed family tag16h5 (30 codes)");
  manifest_["board"]["family"] = "tag36h11";
  manifest_["board"]["gap_mm"] = -1;
  EXPECT_EQ(Error(), "board.gap_mm: value -1 is out of range [0, 1000]");
}

TEST_F(SessionTest, EyeRois) {
  manifest_["eyes"]["right"]["roi"] = {150, 10, 60, 40};
  EXPECT_EQ(Error(), "eyes.right.roi: [150, 10, 60, 40] is not inside the 200x100 image");
  manifest_["eyes"]["right"]["roi"] = {10, 10, 0, 40};
  EXPECT_EQ(Error(), "eyes.right.roi: width and height must be positive");
  manifest_["eyes"]["right"]["roi"] = {120, 10, 60, 40};
  manifest_["eyes"]["left"]["roi"] = {10, 10, 60, 40};
  EXPECT_EQ(Error().find("eyes.right.roi: lies right of eyes.left.roi"), 0u);
  manifest_.erase("eyes");
  EXPECT_FALSE(Load().eyes.right.has_value());
}

TEST_F(SessionTest, RigDefinitionMustExist) {
  manifest_["rig_definition"] = "rig_def.json";
  EXPECT_EQ(Error(), "rig_definition: file not found: " + (dir_ / "rig_def.json").string());
  testing::WriteFile(dir_ / "rig_def.json", "{}");
  EXPECT_EQ(Load().rig_definition->filename(), "rig_def.json");
}

TEST_F(SessionTest, MalformedJson) {
  testing::WriteFile(dir_ / "session.json", "{\"format\": \"lidcal.session/1\", ");
  try {
    LoadSession(dir_ / "session.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("session.json: malformed JSON"), std::string::npos);
  }
}

}  // namespace
}  // namespace lidcal
