// `lidcal place` through the real binary, on face meshes the renderer draws:
// a rig definition that fit and deform take, the same bytes twice, mesh units
// carried through, and one-line errors with no output for meshes it cannot use.
#include <filesystem>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace lidcal {
namespace {

using testing::RunBinary;
using testing::RunResult;

class PlaceCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string render = testing::Env("LIDCAL_RENDER_BIN");
    RunResult r = RunBinary(render, {"--face-mesh", "--mesh-vertices", "8000", "-o", P("mm")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = RunBinary(
        render, {"--face-mesh", "--mesh-vertices", "8000", "--mesh-units", "cm", "--mesh-triangles",
                 "--mesh-eye-shape", "narrow", "--mesh-yaw", "20", "-o", P("cm")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // MODEL.md Table 4.2's tip displacements, and a validation angle halfway.
    testing::WriteFile(dir_ / "meas.json", R"({"format": "lidcal.measurements/1",
      "images": [{"file": "a.jpg", "gaze_deg": 0}, {"file": "b.jpg", "gaze_deg": 15}, {"file": "c.jpg", "gaze_deg": -15},
                 {"file": "d.jpg", "gaze_deg": 7.5, "role": "validation"}],
      "displacements": [
        {"gaze_deg": 15, "right_upper_mm": [null, 2.1], "left_upper_mm": [null, 1.8], "right_lower_mm": [null, 0.8], "left_lower_mm": [null, 1.2]},
        {"gaze_deg": -15, "right_upper_mm": [null, -3.0], "left_upper_mm": [null, -2.9], "right_lower_mm": [null, -1.4], "left_lower_mm": [null, -1.5]},
        {"gaze_deg": 7.5, "right_upper_mm": [null, 1.05], "left_upper_mm": [null, 0.9], "right_lower_mm": [null, 0.4], "left_lower_mm": [null, 0.6]}]})");
  }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  testing::TempDir dir_;
};

TEST_F(PlaceCli, PlacedRigFitsAndDeformsAndIsDeterministic) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  RunResult r = RunBinary(bin, {"place", P("mm/face.obj"), "--eyeballs", P("mm/eyes.obj"), "-o",
                                P("mm/rig_def.json"), "--overlay", P("mm/overlay")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("right eye (boundary loop)"), std::string::npos) << r.out;
  const std::string first = testing::ReadFile(P("mm/rig_def.json"));
  for (const char* png : {"mm/overlay/place_right.png", "mm/overlay/place_left.png"}) {
    const std::string bytes = testing::ReadFile(P(png));
    EXPECT_GT(bytes.size(), 1000u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
  r = RunBinary(bin, {"place", P("mm/face.obj"), "--eyeballs", P("mm/eyes.obj"), "-o",
                      P("mm/rig_def2.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(first, testing::ReadFile(P("mm/rig_def2.json")));
  const auto def = nlohmann::json::parse(first);
  EXPECT_EQ(def["format"], "lidcal.rig_definition/1");
  EXPECT_EQ(def["mesh"], "face.obj");
  EXPECT_EQ(def["muscles"].size(), 4u);
  EXPECT_FALSE(def.contains("head_axes"));  // a head square to the file's axes
  // The truth's tip vertex is the feature point.
  const auto truth = nlohmann::json::parse(testing::ReadFile(P("mm/mesh_truth.json")));
  EXPECT_NE(r.out.find("tips at vertices " +
                       std::to_string(truth["right"]["upper_tip_vertex"].get<int>() + 1)),
            std::string::npos)
      << r.out;
  r = RunBinary(bin,
                {"fit", P("meas.json"), "--rig-def", P("mm/rig_def.json"), "-o", P("mm/rig.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunBinary(bin, {"validate", P("mm/rig.json"), P("meas.json"), "-o", P("mm/val.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunBinary(bin, {"deform", P("mm/rig.json"), P("mm/face.obj"), "--gaze-deg", "7.5", "-o",
                      P("mm/out.obj")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// A mesh in cm with the head turned in the file: the rig definition keeps cm
// and writes the head's axes; fit reproduces the measured dy in mm.
TEST_F(PlaceCli, UnitsAndATurnedHeadCarryThroughTheFit) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  RunResult r =
      RunBinary(bin, {"place", P("cm/face.obj"), "--units", "cm", "-o", P("cm/rig_def.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("the head is turned 20°"), std::string::npos) << r.err;
  const auto def = nlohmann::json::parse(testing::ReadFile(P("cm/rig_def.json")));
  ASSERT_EQ(def["warnings"].size(), 1u);
  EXPECT_NE(def["warnings"][0].get<std::string>().find("the head is turned 20°"),
            std::string::npos);
  EXPECT_EQ(def["units"], "cm");
  ASSERT_TRUE(def.contains("head_axes"));
  EXPECT_NEAR(def["eyeball"]["right"]["radius_mm"].get<double>(), 12.0, 1.0);
  r = RunBinary(bin,
                {"fit", P("meas.json"), "--rig-def", P("cm/rig_def.json"), "-o", P("cm/rig.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rig = nlohmann::json::parse(testing::ReadFile(P("cm/rig.json")));
  EXPECT_EQ(rig["units"], "cm");
  ASSERT_TRUE(rig.contains("head_axes"));
  ASSERT_EQ(rig["fit"]["residuals"].size(), 8u);
  for (const auto& res : rig["fit"]["residuals"])
    EXPECT_LT(std::abs(res["residual_mm"][1].get<double>()), 1e-6) << res;
  // Declared in mm, the same mesh is 10 times too small: place says so.
  r = RunBinary(bin, {"place", P("cm/face.obj"), "-o", P("cm/rig_def_mm.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("check --units"), std::string::npos) << r.err;
}

// A session that names a face mesh instead of a rig definition: run places
// the muscles itself, then fits, validates and reports.
TEST_F(PlaceCli, RunPlacesTheMusclesWhenTheSessionNamesAMesh) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  RunResult r =
      RunBinary(testing::Env("LIDCAL_RENDER_BIN"),
                {"-o", P("s"), "--seed", "3", "--px-per-mm", "10", "--supersamples", "13"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::filesystem::copy_file(P("mm/face.obj"), P("s/face.obj"));
  std::filesystem::copy_file(P("mm/eyes.obj"), P("s/eyes.obj"));
  auto session = nlohmann::json::parse(testing::ReadFile(P("s/session.json")));
  session["mesh"] = "face.obj";
  session["eyeballs"] = "eyes.obj";
  testing::WriteFile(dir_ / "s" / "session.json", session.dump(2));
  r = RunBinary(bin, {"run", P("s"), "-o", P("out")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto def = nlohmann::json::parse(testing::ReadFile(P("out/rig_def.json")));
  EXPECT_EQ(def["muscles"].size(), 4u);
  const auto rig = nlohmann::json::parse(testing::ReadFile(P("out/rig.json")));
  EXPECT_EQ(rig["muscles"].size(), 4u);
  EXPECT_LT(rig["fit"]["residual_dy_rms_mm"].get<double>(), 1e-6);
  EXPECT_TRUE(std::filesystem::exists(P("out/validation.json")));
  // Both a rig definition and a mesh: the manifest is refused, naming the field.
  session["rig_definition"] = "../out/rig_def.json";
  testing::WriteFile(dir_ / "s" / "session.json", session.dump(2));
  r = RunBinary(bin, {"check", P("s/session.json")});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("mesh: give rig_definition or mesh, not both"), std::string::npos) << r.err;
}

TEST_F(PlaceCli, MeshesItCannotUseGiveOneLineAndNoOutput) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  testing::WriteFile(dir_ / "flat.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  RunResult r = RunBinary(bin, {"place", P("flat.obj"), "-o", P("flat.json")});
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_EQ(r.ErrLines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("no pair of eye openings found"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(P("flat.json")));
  testing::WriteFile(dir_ / "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  r = RunBinary(bin, {"place", P("bad.obj"), "-o", P("bad.json")});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("bad.obj: line 3"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(P("bad.json")));
  r = RunBinary(bin, {"place", P("missing.obj"), "-o", P("m.json")});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  r = RunBinary(bin, {"place", P("mm/face.obj"), "--units", "inch", "-o", P("m.json")});
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

}  // namespace
}  // namespace lidcal
