// `lidcal fit`, `validate` and `deform` through the real binary, on the sample rig.
#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_util.h"

namespace lidcal {
namespace {

using testing::RunBinary;
using testing::RunResult;

class FitCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const RunResult r =
        RunBinary(testing::Env("LIDCAL_RENDER_BIN"), {"--sample-rig", "-o", P("rig")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    testing::WriteFile(dir_ / "meas.json", R"({"format": "lidcal.measurements/1",
      "images": [{"file": "a.jpg", "gaze_deg": 0}, {"file": "b.jpg", "gaze_deg": 15}, {"file": "c.jpg", "gaze_deg": -15},
                 {"file": "d.jpg", "gaze_deg": 7.5, "role": "validation"}],
      "displacements": [
        {"gaze_deg": 15, "right_upper_mm": [0.0, 2.1], "left_upper_mm": [0.0, 1.8], "right_lower_mm": [null, 0.8], "left_lower_mm": [0.0, 1.2]},
        {"gaze_deg": -15, "right_upper_mm": [0.0, -3.0], "left_upper_mm": [0.0, -2.9], "right_lower_mm": [0.0, -1.4], "left_lower_mm": [0.0, -1.5]},
        {"gaze_deg": 7.5, "right_upper_mm": [0.0, 1.05], "left_upper_mm": [0.0, 0.9], "right_lower_mm": [0.0, 0.4], "left_lower_mm": [0.0, 0.6]}]})");
  }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  testing::TempDir dir_;
};

TEST_F(FitCli, FitValidateDeform) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  RunResult r = RunBinary(
      bin, {"fit", P("meas.json"), "--rig-def", P("rig/rig_def.json"), "-o", P("rig.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rig = nlohmann::json::parse(testing::ReadFile(P("rig.json")));
  EXPECT_EQ(rig["format"], "lidcal.rig/1");
  EXPECT_EQ(rig["extrapolation"], "clamp");
  ASSERT_EQ(rig["muscles"].size(), 4u);
  EXPECT_EQ(rig["muscles"][0]["table"].size(), 3u);
  EXPECT_EQ(rig["fit"]["observations"], 8);
  EXPECT_LT(rig["fit"]["residual_rms_mm"].get<double>(), 1e-9);
  // dy and dx apart: every dy reproduced, the dx given (7 of 8, one is null) too here.
  EXPECT_LT(rig["fit"]["residual_dy_rms_mm"].get<double>(), 1e-9);
  EXPECT_EQ(rig["fit"]["observations_with_dx"].get<int>(), 7);
  EXPECT_NE(r.out.find("residual RMS dy "), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("no muscle"), std::string::npos) << r.err;
  // rig.json names the mesh relative to itself (the rig definition names it
  // relative to the definition), so export finds it from rig.json alone.
  EXPECT_EQ(rig["mesh"], "rig/face.obj");
  RunResult ex = RunBinary(bin, {"export", P("rig.json"), "-o", P("exp")});
  EXPECT_EQ(ex.exit_code, 0) << ex.err;
  // Several photos at an angle give "<muscle>_spread_mm": not a muscle.
  auto spread = nlohmann::json::parse(testing::ReadFile(P("meas.json")));
  spread["displacements"][0]["right_upper_spread_mm"] = {0.01, 0.02};
  testing::WriteFile(dir_ / "spread.json", spread.dump());
  ex = RunBinary(
      bin, {"fit", P("spread.json"), "--rig-def", P("rig/rig_def.json"), "-o", P("rig3.json")});
  EXPECT_EQ(ex.exit_code, 0) << ex.err;
  EXPECT_EQ(ex.err.find("no muscle"), std::string::npos) << ex.err;
  // Same inputs, same bytes.
  r = RunBinary(bin,
                {"fit", P("meas.json"), "--rig-def", P("rig/rig_def.json"), "-o", P("rig2.json")});
  EXPECT_EQ(testing::ReadFile(P("rig.json")), testing::ReadFile(P("rig2.json")));

  r = RunBinary(bin, {"validate", P("rig.json"), P("meas.json"), "-o", P("val.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto val = nlohmann::json::parse(testing::ReadFile(P("val.json")));
  ASSERT_EQ(val["comparisons"].size(), 4u);
  for (const auto& c : val["comparisons"]) {
    // At 7.5° the rig predicts half of the 15° displacement.
    const std::string m = c["muscle"];
    const double half = m == "right_upper"   ? 1.05
                        : m == "left_upper"  ? 0.9
                        : m == "right_lower" ? 0.4
                                             : 0.6;
    EXPECT_NEAR(c["predicted_mm"][1].get<double>(), half, 1e-9) << m;
  }
  EXPECT_NEAR(val["rms_error_mm"].get<double>(), 0, 1e-9);

  r = RunBinary(
      bin, {"deform", P("rig.json"), P("rig/face.obj"), "--gaze-deg", "-7.5", "-o", P("out.obj")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("30000 vertices"), std::string::npos);
  r = RunBinary(
      bin, {"deform", P("rig.json"), P("rig/face.obj"), "--gaze-deg", "40", "-o", P("out40.obj")});
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find("clamped"), std::string::npos);
}

TEST_F(FitCli, BadInputsWriteNothing) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  std::string def = testing::ReadFile(P("rig/rig_def.json"));
  int n_bad = 0;
  const auto bad_def = [&](const std::string& from, const std::string& to) {
    std::string s = def;
    const auto pos = s.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    s.replace(pos, from.size(), to);
    const std::string name = "bad_def_" + std::to_string(n_bad++) + ".json";
    testing::WriteFile(dir_ / name, s);
    return P(name);
  };
  struct Case {
    std::vector<std::string> args;
    int code;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {{"fit", P("meas.json"), "--rig-def", bad_def("\"eye_muscle\"", "\"bone\""), "-o",
        P("x.json")},
       3,
       "muscles[0].model: unknown model \"bone\""},
      {{"fit", P("meas.json"), "--rig-def",
        bad_def("\"inner_radii\": [\n        9.0", "\"inner_radii\": [\n        -9.0"), "-o",
        P("x.json")},
       3,
       "muscles[0].inner_radii[0]: radius must be positive"},
      {{"fit", P("meas.json"), "--rig-def",
        bad_def("\"format\": \"lidcal.rig_definition/1\"", "\"format\": \"lidcal.rig/1\""), "-o",
        P("x.json")},
       3,
       "format: expected \"lidcal.rig_definition/1\""},
      {{"fit", P("nope.json"), "--rig-def", P("rig/rig_def.json"), "-o", P("x.json")},
       3,
       "nope.json: file not found"},
      {{"fit", P("meas.json"), "--rig-def", P("rig/rig_def.json"), "-o", P("x.json"),
        "--smooth-degree", "4"},
       3,
       "smooth_degree"},
      {{"fit", P("meas.json"), "--rig-def", P("rig/rig_def.json"), "-o", P("missing/x.json")},
       4,
       "does not exist"},
      {{"deform", P("rig/rig_def.json"), P("rig/face.obj"), "--gaze-deg", "5", "-o", P("x.obj")},
       3,
       "format: expected \"lidcal.rig/1\""},
      {{"validate", P("meas.json"), P("meas.json"), "-o", P("x.json")},
       3,
       "format: expected \"lidcal.rig/1\""},
  };
  for (const Case& c : cases) {
    const RunResult r = RunBinary(bin, c.args);
    EXPECT_EQ(r.exit_code, c.code) << c.needle << ": " << r.err;
    EXPECT_EQ(r.ErrLines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(P("x.json")) || std::filesystem::exists(P("x.obj")));
  }
}

}  // namespace
}  // namespace lidcal

namespace lidcal {
namespace {

// The whole chain on a rendered session, with measurements taken from its truth:
// calib → fit (sample rig) → validate with the predicted tips drawn on the photos.
TEST(ValidateCli, PredictedTipsLandNearTheTrueTipsInTheValidationPhotos) {
  testing::TempDir dir;
  const auto P = [&](const std::string& n) { return (dir / n).string(); };
  const std::string bin = testing::Env("LIDCAL_BIN"), render = testing::Env("LIDCAL_RENDER_BIN");
  ASSERT_EQ(RunBinary(render, {"-o", P("s"), "--px-per-mm", "8", "--seed", "12"}).exit_code, 0);
  ASSERT_EQ(RunBinary(render, {"--sample-rig", "-o", P("rig")}).exit_code, 0);
  ASSERT_EQ(RunBinary(bin, {"calib", P("s/session.json"), "-o", P("cal.json")}).exit_code, 0);
  const auto truth = nlohmann::json::parse(testing::ReadFile(P("s/truth.json")));
  nlohmann::json meas = {{"format", "lidcal.measurements/1"}, {"images", nlohmann::json::array()}};
  for (const auto& im : truth["images"]) {
    nlohmann::json eyes;
    for (const char* side : {"right", "left"}) {
      for (const char* lid : {"upper", "lower"})
        eyes[side][lid]["tip_px"] = im["eyes"][side][lid]["tip_px"];
    }
    meas["images"].push_back(
        {{"file", im["file"]}, {"gaze_deg", im["gaze_deg"]}, {"role", im["role"]}, {"eyes", eyes}});
  }
  meas["displacements"] = truth["displacements"];
  testing::WriteFile(dir / "meas.json", meas.dump());
  ASSERT_EQ(RunBinary(bin, {"fit", P("meas.json"), "--rig-def", P("rig/rig_def.json"), "-o",
                            P("rig.json")})
                .exit_code,
            0);
  const RunResult r =
      RunBinary(bin, {"validate", P("rig.json"), P("meas.json"), "-o", P("val.json"),
                      "--calibration", P("cal.json"), "--overlay", P("ov"), "--photos", P("s")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(testing::ListFiles(P("ov")),
            (std::vector<std::string>{"gaze_dn07p5_validation.png", "gaze_up07p5_validation.png"}));
  const auto val = nlohmann::json::parse(testing::ReadFile(P("val.json")));
  ASSERT_EQ(val["comparisons"].size(), 8u);
  for (const auto& c : val["comparisons"]) {
    ASSERT_TRUE(c.contains("predicted_tip_px")) << c.dump();
    const double ex =
        c["predicted_tip_px"][0].get<double>() - c["measured_tip_px"][0].get<double>();
    const double ey =
        c["predicted_tip_px"][1].get<double>() - c["measured_tip_px"][1].get<double>();
    // The pixel error is the mm error seen through the board plane at about
    // 8 px/mm (x right, y up in mm; y down in px): the frame maps both ways.
    EXPECT_NEAR(ex, 8.0 * c["error_mm"][0].get<double>(), 0.3) << c.dump();
    EXPECT_NEAR(ey, -8.0 * c["error_mm"][1].get<double>(), 0.3) << c.dump();
    // The model error itself (linear k against the quadratic truth, no x in the
    // sample rig's field) stays near 0.25 mm.
    EXPECT_LT(std::hypot(ex, ey), 3.0) << c.dump();
  }
  EXPECT_EQ(RunBinary(bin, {"validate", P("rig.json"), P("meas.json"), "-o", P("v2.json"),
                            "--overlay", P("ov2")})
                .exit_code,
            3);

  // A second photo at +7.5°, its head 24 px to the right: its overlay draws
  // the tips measured in it, not the first photo's.
  std::filesystem::copy_file(P("s/gaze_up07p5.jpg"), P("s/gaze_up07p5b.jpg"));
  nlohmann::json twice = meas;
  for (const auto& im : meas["images"]) {
    if (im["file"] != "gaze_up07p5.jpg") continue;
    nlohmann::json b = im;
    b["file"] = "gaze_up07p5b.jpg";
    b["head_shift_px"] = {24.0, 0.0};
    for (auto& [side, eye] : b["eyes"].items())
      for (auto& [lid, l] : eye.items()) l["tip_px"][0] = l["tip_px"][0].get<double>() + 24;
    twice["images"].push_back(b);
  }
  testing::WriteFile(dir / "twice.json", twice.dump());
  ASSERT_EQ(
      RunBinary(bin, {"validate", P("rig.json"), P("twice.json"), "-o", P("v3.json"),
                      "--calibration", P("cal.json"), "--overlay", P("ov3"), "--photos", P("s")})
          .exit_code,
      0);
  const cv::Mat first = cv::imread(P("ov3/gaze_up07p5_validation.png"));
  const cv::Mat second = cv::imread(P("ov3/gaze_up07p5b_validation.png"));
  ASSERT_FALSE(first.empty());
  ASSERT_FALSE(second.empty());
  // Green (the measured tips' circles) within a circle's reach of a point.
  const auto green_near = [](const cv::Mat& img, double x, double y) {
    const int reach = std::max(4, img.cols / 300) + 3;
    int n = 0;
    for (int v = static_cast<int>(y) - reach; v <= static_cast<int>(y) + reach; ++v) {
      for (int u = static_cast<int>(x) - reach; u <= static_cast<int>(x) + reach; ++u) {
        if (u < 0 || v < 0 || u >= img.cols || v >= img.rows) continue;
        const cv::Vec3b p = img.at<cv::Vec3b>(v, u);
        n += p[1] > 150 && p[0] < 90 && p[2] < 90;
      }
    }
    return n;
  };
  for (const auto& im : meas["images"]) {
    if (im["file"] != "gaze_up07p5.jpg") continue;
    for (const auto& [side, eye] : im["eyes"].items()) {
      for (const auto& [lid, l] : eye.items()) {
        const double x = l["tip_px"][0].get<double>(), y = l["tip_px"][1].get<double>();
        EXPECT_GT(green_near(first, x, y), 0) << side << " " << lid;
        EXPECT_GT(green_near(second, x + 24, y), 0) << side << " " << lid;
        EXPECT_EQ(green_near(second, x, y), 0) << side << " " << lid;
      }
    }
  }
}

}  // namespace
}  // namespace lidcal
