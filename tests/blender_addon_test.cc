// The Blender add-on in real Blender (Debian's blender, installed by
// `scripts/setup.sh --test`; skipped when it is not installed): installed from
// its zip, it imports the sample rig both ways (Blender's glTF importer on
// `lidcal export`'s morph targets, and OBJ + rig.json), and at gaze +7.5°, −15°
// and +25° (clamped) the evaluated mesh matches `lidcal deform` at the same
// angle within float precision; so does an eye bone pitched by those angles.
// A second rig whose k changes sign between two rows checks the weight's kink.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "test_util.h"

namespace lidcal {
namespace {

using testing::RunBinary;
using testing::RunResult;

const char* kBlender = "/usr/bin/blender";

// Float precision of a comparison between Blender (float32 metres) and an OBJ
// that `lidcal deform` printed with 7 significant digits: 4 float32 ulps at
// the largest coordinate, plus half the OBJ's last printed digit.
double FloatTolerance(double max_coordinate_mm) {
  const double metres = max_coordinate_mm / 1000;
  const double ulp = std::ldexp(1.0, std::ilogb(metres) - 23) * 1000;  // in mm
  const double digit = std::pow(10.0, std::floor(std::log10(max_coordinate_mm)) - 6);
  return 4 * ulp + 0.5 * digit;
}

class BlenderAddon : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kBlender))
      GTEST_SKIP() << "blender not installed: add-on untested";
    ASSERT_TRUE(std::filesystem::exists(LIDCAL_ADDON_ZIP)) << LIDCAL_ADDON_ZIP;
  }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }

  // Fits the sample rig on the thesis's Table 4.2 displacements into `name`/.
  void FitSampleRig(const std::string& name) {
    std::filesystem::create_directories(dir_ / name);
    RunResult r = RunBinary(testing::Env("LIDCAL_RENDER_BIN"), {"--sample-rig", "-o", P("sample")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    testing::WriteFile(dir_ / "m.json", R"({"format": "lidcal.measurements/1", "displacements": [
      {"gaze_deg": 15, "right_upper_mm": [null, 2.1], "left_upper_mm": [null, 1.8],
       "right_lower_mm": [null, 0.8], "left_lower_mm": [null, 1.2]},
      {"gaze_deg": -15, "right_upper_mm": [null, -3.0], "left_upper_mm": [null, -2.9],
       "right_lower_mm": [null, -1.4], "left_lower_mm": [null, -1.5]}]})");
    r = RunBinary(
        testing::Env("LIDCAL_BIN"),
        {"fit", P("m.json"), "--rig-def", P("sample/rig_def.json"), "-o", P(name + "/rig.json")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  void Export(const std::string& name) {
    const RunResult r = RunBinary(testing::Env("LIDCAL_BIN"),
                                  {"export", P(name + "/rig.json"), "-o", P(name + "/export")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  // Runs blender/tests/check_addon.py on the rig in `name`/ at `angles`.
  nlohmann::json CheckInBlender(const std::string& name, const std::vector<double>& angles) {
    std::vector<std::string> args = {
        "-b",
        "--factory-startup",
        "--python-exit-code",
        "3",
        "--python",
        testing::Env("LIDCAL_SOURCE_DIR") + "/blender/tests/check_addon.py",
        "--",
        "--zip",
        LIDCAL_ADDON_ZIP,
        "--rig",
        P(name + "/rig.json"),
        "--rest",
        P("sample/face.obj"),
        "--out",
        P(name + "/result.json")};
    if (!bad_rig_.empty()) args.push_back("--bad-rig=" + bad_rig_);
    for (double a : angles) {
      const std::string obj = P(name + "/face_" + std::to_string(a) + ".obj");
      const RunResult r = RunBinary(testing::Env("LIDCAL_BIN"),
                                    {"deform", P(name + "/rig.json"), P("sample/face.obj"),
                                     "--gaze-deg", std::to_string(a), "-o", obj});
      EXPECT_EQ(r.exit_code, 0) << r.err;
      args.push_back("--deformed=" + std::to_string(a) + "=" + obj);
    }
    // Blender's user folders in the test's own folder: the add-on is installed there.
    args.insert(args.begin(), {"BLENDER_USER_CONFIG=" + P("bl_config"),
                               "BLENDER_USER_SCRIPTS=" + P("bl_scripts"), kBlender});
    const RunResult r = RunBinary("/usr/bin/env", args);
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    return nlohmann::json::parse(testing::ReadFile(dir_ / name / "result.json"));
  }

  testing::TempDir dir_;
  std::string bad_rig_;
};

// k(θ) as rig.json says: linear between rows, clamped outside.
double K(const nlohmann::json& table, double gaze_deg) {
  if (gaze_deg <= table.front()["gaze_deg"].get<double>()) return table.front()["k"];
  for (size_t i = 0; i + 1 < table.size(); ++i) {
    const double g0 = table[i]["gaze_deg"], g1 = table[i + 1]["gaze_deg"];
    if (gaze_deg <= g1) {
      const double s = (gaze_deg - g0) / (g1 - g0);
      return (1 - s) * table[i]["k"].get<double>() + s * table[i + 1]["k"].get<double>();
    }
  }
  return table.back()["k"];
}

// Each shape key's driven weight is k(θ) / k_at_weight_1 clamped to 0..1, the
// target's k_at_weight_1 as `lidcal export` wrote it in driver_curves.json.
void ExpectWeights(const nlohmann::json& mode, const nlohmann::json& rig,
                   const nlohmann::json& curves, const std::string& what) {
  ASSERT_EQ(mode["weights"].size(), curves["curves"].size()) << what;
  for (const auto& c : curves["curves"]) {
    const std::string target = c["target"];
    const nlohmann::json* table = nullptr;
    for (const auto& m : rig["muscles"])
      if (m["name"] == c["muscle"]) table = &m["table"];
    ASSERT_NE(table, nullptr) << target;
    ASSERT_TRUE(mode["weights"].contains(target)) << what << ": no driver for " << target;
    for (const auto& [angle, w] : mode["weights"][target].items()) {
      const double want =
          std::clamp(K(*table, std::stod(angle)) / c["k_at_weight_1"].get<double>(), 0.0, 1.0);
      EXPECT_NEAR(w.get<double>(), want, 1e-6) << what << ": " << target << " at " << angle;
    }
  }
}

void ExpectMatchesDeform(const nlohmann::json& mode, const std::string& what, size_t keys,
                         double min_moved_mm) {
  ASSERT_EQ(mode["operator"], nlohmann::json::array({"FINISHED"})) << what;
  ASSERT_EQ(mode["rig_objects"], 1) << what;
  EXPECT_EQ(mode["shape_keys"].size(), keys) << what;
  EXPECT_EQ(mode["drivers"], keys) << what;
  EXPECT_EQ(mode["vertices"], 30000) << what;
  for (const auto& [angle, a] : mode["angles"].items()) {
    const double tol = FloatTolerance(a["max_abs_coordinate_mm"]);
    EXPECT_LE(a["max_abs_error_mm"].get<double>(), tol) << what << " at " << angle;
    // The lids did move: the comparison is not rest against rest.
    EXPECT_GT(a["max_displacement_mm"].get<double>(), min_moved_mm) << what << " at " << angle;
  }
}

TEST_F(BlenderAddon, GazeAndEyeBoneMatchLidcalDeformBothWays) {
  FitSampleRig("a");
  Export("a");
  // A rig.json with a muscle's table missing: one line naming the file and the
  // field, nothing imported.
  nlohmann::json bad = nlohmann::json::parse(testing::ReadFile(dir_ / "a/rig.json"));
  bad["muscles"][1].erase("table");
  testing::WriteFile(dir_ / "bad_rig.json", bad.dump());
  bad_rig_ = P("bad_rig.json");
  const nlohmann::json result = CheckInBlender("a", {7.5, -15, 25});
  EXPECT_NE(result["bad_rig"].dump().find(bad_rig_ + ": muscles[1].table: expected"),
            std::string::npos)
      << result["bad_rig"];
  EXPECT_EQ(result["bad_rig_objects"], 0);
  EXPECT_NE(result["addon_file"].get<std::string>().find(P("bl_scripts")), std::string::npos)
      << "the add-on must come from the zip";
  ExpectMatchesDeform(result["modes"]["GLTF"], "glTF", 8, 1.0);
  ExpectMatchesDeform(result["modes"]["OBJ"], "OBJ + rig.json", 8, 1.0);
  const auto rig = nlohmann::json::parse(testing::ReadFile(dir_ / "a/rig.json"));
  const auto curves =
      nlohmann::json::parse(testing::ReadFile(dir_ / "a/export/driver_curves.json"));
  ExpectWeights(result["modes"]["GLTF"], rig, curves, "glTF");
  ExpectWeights(result["modes"]["OBJ"], rig, curves, "OBJ + rig.json");
  const nlohmann::json& gltf = result["modes"]["GLTF"];
  ASSERT_EQ(gltf["bone_operator"], nlohmann::json::array({"FINISHED"}));
  for (const auto& [angle, b] : gltf["bone"].items()) {
    EXPECT_NEAR(b["gaze_deg"].get<double>(), std::stod(angle), 1e-4) << angle;
    EXPECT_LE(b["max_abs_error_mm"].get<double>(), FloatTolerance(55)) << "bone at " << angle;
  }
}

// k changes sign between −15° and −7.5°: each shape key's weight, k / k_at_one
// clamped to 0..1, has a kink where k = 0, which the driver's keys must carry.
TEST_F(BlenderAddon, WeightKinkWhereKChangesSignBetweenRows) {
  FitSampleRig("a");
  nlohmann::json rig = nlohmann::json::parse(testing::ReadFile(dir_ / "a/rig.json"));
  for (auto& m : rig["muscles"]) {
    auto& t = m["table"];
    const double k_dn = t[0]["k"].get<double>();
    t.insert(t.begin() + 1,
             nlohmann::json::object({{"gaze_deg", -7.5}, {"k", -0.5 * k_dn}, {"k_sigma", 0.01}}));
  }
  rig["mesh"] = P("sample/face.obj");
  std::filesystem::create_directories(dir_ / "b");
  testing::WriteFile(dir_ / "b/rig.json", rig.dump(1));
  Export("b");
  // k = 0 at −10°. Keyed only at the rows, the mesh would still be right (a
  // muscle's two keys share one field) but each key's weight would be off by
  // 0.2 at −12° and −9°.
  const nlohmann::json result = CheckInBlender("b", {-12, -9, -4});
  ExpectMatchesDeform(result["modes"]["GLTF"], "glTF", 8, 0.2);
  ExpectMatchesDeform(result["modes"]["OBJ"], "OBJ + rig.json", 8, 0.2);
  const auto curves =
      nlohmann::json::parse(testing::ReadFile(dir_ / "b/export/driver_curves.json"));
  ExpectWeights(result["modes"]["GLTF"], rig, curves, "glTF");
  ExpectWeights(result["modes"]["OBJ"], rig, curves, "OBJ + rig.json");
}

}  // namespace
}  // namespace lidcal
