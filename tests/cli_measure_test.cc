// `lidcal measure` through the real binary: a rendered session with its
// calibration, --image, the overlay, determinism, and bad inputs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_util.h"

namespace lidcal {
namespace {

using testing::RunBinary;
using testing::RunResult;

class MeasureCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    RunResult r = RunBinary(testing::Env("LIDCAL_RENDER_BIN"),
                            {"-o", (*dir_ / "s").string(), "--px-per-mm", "12", "--seed", "23",
                             "--head-motion-mm", "0.3", "--supersamples", "21"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = RunBinary(testing::Env("LIDCAL_BIN"), {"calib", P("s/session.json"), "-o", P("cal.json")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string P(const std::string& name) { return (*dir_ / name).string(); }
  static testing::TempDir* dir_;
};
testing::TempDir* MeasureCli::dir_ = nullptr;

TEST_F(MeasureCli, SessionWithCalibrationAgreesWithTruthAndIsDeterministic) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  RunResult r = RunBinary(bin, {"measure", P("s/session.json"), "--calibration", P("cal.json"),
                                "-o", P("m1.json"), "--overlay", P("ov")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("20 of 20 lid tips measured"), std::string::npos) << r.out;
  const auto m = nlohmann::json::parse(testing::ReadFile(P("m1.json")));
  const auto truth = nlohmann::json::parse(testing::ReadFile(P("s/truth.json")));
  EXPECT_EQ(m["format"], "lidcal.measurements/1");
  ASSERT_EQ(m["images"].size(), 5u);
  EXPECT_EQ(m["images"][0]["file"], "gaze_000.jpg");
  EXPECT_TRUE(m["images"][0]["eyes"]["right"]["upper"]["contour_px"].size() > 30);
  EXPECT_TRUE(m["provenance"]["inputs_sha256"].contains("cal.json"));
  ASSERT_EQ(m["displacements"].size(), 4u);
  for (size_t d = 0; d < 4; ++d) {
    const auto& md = m["displacements"][d];
    const auto& td = truth["displacements"][d];
    EXPECT_EQ(md["gaze_deg"], td["gaze_deg"]);
    EXPECT_EQ(md["role"], td["role"]);
    for (const char* key : {"right_upper_mm", "left_upper_mm"})
      EXPECT_NEAR(md[key][1].get<double>(), td[key][1].get<double>(), 0.1) << key;
    for (const char* key : {"right_lower_mm", "left_lower_mm"})
      EXPECT_NEAR(md[key][1].get<double>(), td[key][1].get<double>(), 0.2) << key;
  }
  EXPECT_EQ(testing::ListFiles(P("ov")).size(), 5u);
  // fit reads it as it is.
  r = RunBinary(
      bin, {"measure", P("s/session.json"), "--calibration", P("cal.json"), "-o", P("m2.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(testing::ReadFile(P("m1.json")), testing::ReadFile(P("m2.json")));
}

// The gaze check: silent on a correctly labelled session, each eye's estimate
// near its label; with +15° and -15° swapped, both photos are named, on the
// console and in measurements.json's warnings.
TEST_F(MeasureCli, GazeCheckFlagsSwappedLabelsAndStaysSilentOnTrueOnes) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  RunResult r = RunBinary(
      bin, {"measure", P("s/session.json"), "--calibration", P("cal.json"), "-o", P("g1.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("gaze check"), std::string::npos) << r.err;
  auto m = nlohmann::json::parse(testing::ReadFile(P("g1.json")));
  const double radius = m["gaze_check"]["eye_rotation_radius_mm"].get<double>();
  EXPECT_GT(radius, 11.5);  // the renderer turns its eyes about 12.5-13.5 mm
  EXPECT_LT(radius, 14.5);
  for (const auto& im : m["images"]) {
    for (const char* eye : {"right", "left"}) {
      const auto& e = im["eyes"][eye];
      ASSERT_TRUE(e.contains("gaze_estimated_deg")) << im["file"];
      EXPECT_NEAR(e["gaze_estimated_deg"].get<double>(), im["gaze_deg"].get<double>(), 1.0)
          << im["file"] << " " << eye;
      EXPECT_LT(e["gaze_estimated_sigma_deg"].get<double>(), 1.0);
    }
  }
  auto manifest = nlohmann::json::parse(testing::ReadFile(P("s/session.json")));
  for (auto& im : manifest["images"])
    if (std::abs(im["gaze_deg"].get<double>()) == 15)
      im["gaze_deg"] = -im["gaze_deg"].get<double>();
  testing::WriteFile(*dir_ / "s" / "swapped.json", manifest.dump(1));
  r = RunBinary(
      bin, {"measure", P("s/swapped.json"), "--calibration", P("cal.json"), "-o", P("g2.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  m = nlohmann::json::parse(testing::ReadFile(P("g2.json")));
  for (const char* needle : {"gaze_up15.jpg: the irises moved up", "labelled -15.0°",
                             "gaze_dn15.jpg: the irises moved down", "labelled +15.0°"}) {
    EXPECT_NE(r.err.find(needle), std::string::npos) << needle << "\n" << r.err;
    bool in_json = false;
    for (const auto& w : m["warnings"])
      in_json = in_json || w.get<std::string>().find(needle) != std::string::npos;
    EXPECT_TRUE(in_json) << needle;
  }
  EXPECT_EQ(r.err.find("gaze_up07p5.jpg"), std::string::npos) << r.err;

  // fit --gaze measured keys each muscle's table by its eye's estimates.
  r = RunBinary(testing::Env("LIDCAL_RENDER_BIN"), {"--sample-rig", "-o", P("rig")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunBinary(bin, {"fit", P("g1.json"), "--rig-def", P("rig/rig_def.json"), "-o",
                      P("rig_m.json"), "--gaze", "measured"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rig = nlohmann::json::parse(testing::ReadFile(P("rig_m.json")));
  const auto g1 = nlohmann::json::parse(testing::ReadFile(P("g1.json")));
  EXPECT_EQ(rig["provenance"]["options"]["gaze"], "measured");
  double up15_right = 0;
  for (const auto& im : g1["images"])
    if (im["gaze_deg"] == 15) up15_right = im["eyes"]["right"]["gaze_estimated_deg"].get<double>();
  bool keyed = false;
  for (const auto& mus : rig["muscles"])
    if (mus["name"] == "right_upper")
      for (const auto& row : mus["table"])
        keyed = keyed || std::abs(row["gaze_deg"].get<double>() - up15_right) < 1e-9;
  EXPECT_TRUE(keyed) << rig.dump();
  // Without the estimates (no calibration: no gaze check), a one-line error.
  r = RunBinary(bin, {"measure", P("s/session.json"), "-o", P("g3.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunBinary(bin, {"fit", P("g3.json"), "--rig-def", P("rig/rig_def.json"), "-o",
                      P("rig_x.json"), "--gaze", "measured"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(std::filesystem::exists(P("rig_x.json")));
}

TEST_F(MeasureCli, OnePhotoInPixels) {
  const RunResult r = RunBinary(testing::Env("LIDCAL_BIN"),
                                {"measure", "--image", P("s/gaze_dn15.jpg"), "-o", P("one.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(testing::ReadFile(P("one.json")));
  EXPECT_FALSE(m.contains("displacements"));
  EXPECT_EQ(m["eye_source"], "iris pair");
  EXPECT_TRUE(m["images"][0]["eyes"]["left"]["lower"]["tip_px"].is_array());
}

TEST_F(MeasureCli, MarginAndSideOptions) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  RunResult r = RunBinary(
      bin, {"measure", "--image", P("s/gaze_000.jpg"), "--margin", "lash", "-o", P("lash.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunBinary(bin, {"measure", "--image", P("s/gaze_000.jpg"), "-o", P("globe.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lash = nlohmann::json::parse(testing::ReadFile(P("lash.json")));
  const auto globe = nlohmann::json::parse(testing::ReadFile(P("globe.json")));
  EXPECT_EQ(lash["provenance"]["options"]["lids"]["margin"], "lash");
  EXPECT_EQ(globe["provenance"]["options"]["lids"]["margin"], "globe");
  // The lash line lies above the globe edge, the wet line's lower side below it.
  for (const char* eye : {"right", "left"}) {
    const auto& l = lash["images"][0]["eyes"][eye];
    const auto& g = globe["images"][0]["eyes"][eye];
    EXPECT_LT(l["upper"]["tip_px"][1].get<double>(), g["upper"]["tip_px"][1].get<double>()) << eye;
    EXPECT_GT(l["lower"]["tip_px"][1].get<double>(), g["lower"]["tip_px"][1].get<double>()) << eye;
  }
  // Bad values and --side without --image are command-line errors.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"measure", "--image", P("s/gaze_000.jpg"), "--margin", "skin",
                                 "-o", P("x.json")},
        std::vector<std::string>{"measure", "--image", P("s/gaze_000.jpg"), "--side", "middle",
                                 "-o", P("x.json")},
        std::vector<std::string>{"measure", P("s/session.json"), "--side", "left", "-o",
                                 P("x.json")}}) {
    r = RunBinary(bin, args);
    EXPECT_EQ(r.exit_code, 2) << args[3] << " " << r.err;
    EXPECT_FALSE(std::filesystem::exists(P("x.json")));
  }
}

TEST_F(MeasureCli, OneEyeCloseUp) {
  // The right eye cut out of the 0° photo (7 x 5 iris radii): measured on its
  // own, named as --side says, the other eye "not in the photo".
  const auto truth = nlohmann::json::parse(testing::ReadFile(P("s/truth.json")));
  const auto& te = truth["images"][0]["eyes"]["right"];
  const double r = te["iris_radius_px"].get<double>();
  const cv::Mat photo = cv::imread(P("s/gaze_000.jpg"));
  const cv::Rect box = cv::Rect(static_cast<int>(te["pupil_px"][0].get<double>() - 3.5 * r),
                                static_cast<int>(te["pupil_px"][1].get<double>() - 2.5 * r),
                                static_cast<int>(7 * r), static_cast<int>(5 * r)) &
                       cv::Rect(0, 0, photo.cols, photo.rows);
  ASSERT_TRUE(cv::imwrite(P("close_up.png"), photo(box)));
  const RunResult r1 = RunBinary(
      testing::Env("LIDCAL_BIN"),
      {"measure", "--image", P("close_up.png"), "--side", "left", "-o", P("close_up.json")});
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  EXPECT_NE(r1.out.find("2 of 2 lid tips measured"), std::string::npos) << r1.out;
  const auto m = nlohmann::json::parse(testing::ReadFile(P("close_up.json")));
  const auto& im = m["images"][0];
  EXPECT_EQ(im["side_source"], "--side");
  EXPECT_EQ(im["eyes"]["right"]["reason"], "not in the photo");
  EXPECT_TRUE(im["eyes"]["right"]["upper"]["tip_px"].is_null());
  ASSERT_TRUE(im["eyes"]["left"]["upper"]["tip_px"].is_array()) << im.dump();
  // 12 px/mm: 0.15 mm is 1.8 px.
  EXPECT_NEAR(im["eyes"]["left"]["upper"]["tip_px"][1].get<double>() + box.y,
              te["upper"]["tip_px"][1].get<double>(), 1.8);
  // Without --side: reported as the right eye, with a warning that says so.
  const RunResult r2 = RunBinary(testing::Env("LIDCAL_BIN"),
                                 {"measure", "--image", P("close_up.png"), "-o", P("c2.json")});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_NE(r2.err.find("--side"), std::string::npos) << r2.err;
  const auto m2 = nlohmann::json::parse(testing::ReadFile(P("c2.json")));
  EXPECT_TRUE(m2["images"][0]["eyes"]["right"]["lower"]["tip_px"].is_array());
}

TEST_F(MeasureCli, FailuresWriteNothing) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  testing::WriteFile(*dir_ / "bad_cal.json",
                     R"({"format": "lidcal.calibration/1", "mm_per_px": 1})");
  testing::WriteFile(*dir_ / "wrong.json", R"({"format": "lidcal.rig/1"})");
  // A photo with no eyes in it: flat grey (binary PGM).
  testing::WriteFile(*dir_ / "flat.pgm", "P5\n400 200\n255\n" + std::string(400 * 200, '\x8c'));
  struct Case {
    std::vector<std::string> args;
    int code;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {{"measure", "--image", P("flat.pgm"), "-o", P("x.json"), "--overlay", P("ov_x")},
       5,
       {"flat.pgm", "no lid tip measurable", "right eye: eye not found",
        "left eye: eye not found"}},
      {{"measure", P("s/session.json"), "--calibration", P("nope.json"), "-o", P("x.json")},
       3,
       {"nope.json", "file not found"}},
      {{"measure", P("s/session.json"), "--calibration", P("bad_cal.json"), "-o", P("x.json")},
       3,
       {"bad_cal.json", "board_mm_from_px"}},
      {{"measure", P("s/session.json"), "--calibration", P("wrong.json"), "-o", P("x.json")},
       3,
       {"wrong.json", "format"}},
      {{"measure", "--image", P("s/missing.jpg"), "-o", P("x.json")}, 3, {"missing.jpg"}},
      {{"measure", P("s/session.json"), "--image", P("s/gaze_000.jpg"), "-o", P("x.json")},
       2,
       {"not both"}},
      {{"measure", "--image", P("s/gaze_000.jpg"), "--calibration", P("cal.json"), "-o",
        P("x.json")},
       2,
       {"--calibration"}},
  };
  for (const Case& c : cases) {
    const RunResult r = RunBinary(bin, c.args);
    EXPECT_EQ(r.exit_code, c.code) << c.args[1] << " " << r.err;
    const auto lines = r.ErrLines();
    ASSERT_GE(lines.size(), 1u);
    if (c.code != 2) {
      EXPECT_EQ(lines.size(), 1u) << r.err;
    }
    for (const std::string& n : c.needles) EXPECT_NE(r.err.find(n), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(P("x.json")));
  }
  EXPECT_TRUE(!std::filesystem::exists(P("ov_x")) || testing::ListFiles(P("ov_x")).empty());
}

}  // namespace
}  // namespace lidcal
