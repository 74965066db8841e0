// `lidcal export` through the real binary: the driver curves, the glTF with one
// morph target per muscle (Khronos' validator must report no error, when
// node and the npm package gltf-validator are installed), morph targets
// weighted by k(θ) reproducing `lidcal deform` exactly, and the camera as
// OpenCV YAML that cv::FileStorage reads back.
#include <gtest/gtest.h>

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cstring>

#include "test_util.h"

namespace lidcal {
namespace {

using testing::RunBinary;
using testing::RunResult;

class ExportCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    RunResult r = RunBinary(testing::Env("LIDCAL_RENDER_BIN"), {"--sample-rig", "-o", P("rig")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // The thesis's Table 4.2 displacements as measurements.
    testing::WriteFile(*dir_ / "m.json", R"({"format": "lidcal.measurements/1", "displacements": [
      {"gaze_deg": 15, "right_upper_mm": [null, 2.1], "left_upper_mm": [null, 1.8],
       "right_lower_mm": [null, 0.8], "left_lower_mm": [null, 1.2]},
      {"gaze_deg": -15, "right_upper_mm": [null, -3.0], "left_upper_mm": [null, -2.9],
       "right_lower_mm": [null, -1.4], "left_lower_mm": [null, -1.5]}]})");
    r = RunBinary(testing::Env("LIDCAL_BIN"),
                  {"fit", P("m.json"), "--rig-def", P("rig/rig_def.json"), "-o", P("rig.json")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string P(const std::string& name) { return (*dir_ / name).string(); }
  static testing::TempDir* dir_;
};
testing::TempDir* ExportCli::dir_ = nullptr;

// The glTF's morph targets weighted by the driver curves at a gaze between the
// table's angles reproduce `lidcal deform` there, in both weight modes.
void ExpectTargetsReproduceDeform(const std::string& bin, const std::string& dir,
                                  const std::string& rig, const std::string& face, size_t targets,
                                  bool weights_in_0_1) {
  const auto curves = nlohmann::json::parse(testing::ReadFile(dir + "/driver_curves.json"));
  ASSERT_EQ(curves["curves"].size(), targets);
  EXPECT_NE(testing::ReadFile(dir + "/driver_curves.csv").find("gaze_deg,"), std::string::npos);

  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &error, &warning, dir + "/rig_morphs.glb"))
      << error;
  ASSERT_EQ(model.meshes.size(), 1u);
  const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
  ASSERT_EQ(prim.targets.size(), targets);
  const auto floats = [&](int accessor) {
    const tinygltf::Accessor& a = model.accessors[static_cast<size_t>(accessor)];
    const tinygltf::BufferView& v = model.bufferViews[static_cast<size_t>(a.bufferView)];
    std::vector<float> out(a.count * 3);
    std::memcpy(out.data(), model.buffers[0].data.data() + v.byteOffset + a.byteOffset,
                out.size() * sizeof(float));
    return out;
  };
  std::vector<float> pos = floats(prim.attributes.at("POSITION"));
  const double gaze = 7.5;
  double w_min = 0, w_max = 0;
  for (size_t m = 0; m < targets; ++m) {
    // The weight at 7.5° from the driver curve: linear between its keys.
    const auto& keys = curves["curves"][m]["keys"];
    double w = 0;
    for (size_t i = 0; i + 1 < keys.size(); ++i) {
      const double g0 = keys[i][0], g1 = keys[i + 1][0];
      if (g0 <= gaze && gaze <= g1)
        w = keys[i][1].get<double>() +
            (keys[i + 1][1].get<double>() - keys[i][1].get<double>()) * (gaze - g0) / (g1 - g0);
    }
    for (const auto& key : keys) {
      w_min = std::min(w_min, key[1].get<double>());
      w_max = std::max(w_max, key[1].get<double>());
    }
    const std::vector<float> d = floats(prim.targets[m].at("POSITION"));
    for (size_t i = 0; i < pos.size(); ++i) pos[i] += static_cast<float>(w) * d[i];
  }
  if (weights_in_0_1) {
    EXPECT_GE(w_min, 0.0);
    EXPECT_DOUBLE_EQ(w_max, 1.0);
  } else {
    EXPECT_LT(w_min, 0.0);  // k itself
  }
  const std::string out_obj = dir + "/d.obj";
  const RunResult r = RunBinary(bin, {"deform", rig, face, "--gaze-deg", "7.5", "-o", out_obj});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream obj(testing::ReadFile(out_obj));
  size_t v = 0;
  double worst = 0;
  for (std::string line; std::getline(obj, line);) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream s(line.substr(2));
    double x, y, z;
    s >> x >> y >> z;
    // glTF is in metres; the OBJ (7 significant digits) in mm.
    worst = std::max({worst, std::abs(pos[3 * v] - 0.001 * x), std::abs(pos[3 * v + 1] - 0.001 * y),
                      std::abs(pos[3 * v + 2] - 0.001 * z)});
    ++v;
  }
  EXPECT_EQ(v, pos.size() / 3);
  EXPECT_LT(worst, 2e-7) << "metres";  // float and 7-digit OBJ rounding at ~100 mm
}

TEST_F(ExportCli, MorphTargetsWeightedByTheDriverCurvesAreTheDeformer) {
  const std::string bin = testing::Env("LIDCAL_BIN");
  // Default: two targets per muscle, named by how they move the lid, weights 0..1.
  RunResult r = RunBinary(bin, {"export", P("rig.json"), P("rig/face.obj"), "-o", P("ex")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectTargetsReproduceDeform(bin, P("ex"), P("rig.json"), P("rig/face.obj"), 8, true);
  const auto curves = nlohmann::json::parse(testing::ReadFile(P("ex/driver_curves.json")));
  EXPECT_EQ(curves["weights"], "normalized");
  EXPECT_EQ(curves["curves"][0]["target"], "right_upper_raise");  // k > 0 at +15° lifts it
  EXPECT_GT(curves["curves"][0]["k_at_weight_1"].get<double>(), 0);
  // --weights k: one unit target per muscle, weighted by k, as before.
  r = RunBinary(bin,
                {"export", P("rig.json"), P("rig/face.obj"), "-o", P("ex_k"), "--weights", "k"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectTargetsReproduceDeform(bin, P("ex_k"), P("rig.json"), P("rig/face.obj"), 4, false);
  r = RunBinary(bin, {"export", P("rig.json"), "-o", P("ex_x"), "--weights", "percent"});
  EXPECT_EQ(r.exit_code, 2) << r.err;

  // Khronos' validator, when it is installed (test.sh installs it with npm).
  const std::string node_modules = testing::Env("LIDCAL_NODE_MODULES");
  if (node_modules.empty() ||
      !std::filesystem::exists(std::filesystem::path(node_modules) / "gltf-validator"))
    GTEST_SKIP() << "gltf-validator (npm) not installed: glTF not validated";
  setenv("NODE_PATH", node_modules.c_str(), 1);
  const RunResult val = RunBinary(
      "/usr/bin/env", {"node", testing::Env("LIDCAL_SOURCE_DIR") + "/tests/gltf_validate.js",
                       P("ex/rig_morphs.glb")});
  EXPECT_EQ(val.exit_code, 0) << val.out << val.err;
  EXPECT_NE(val.out.find("\"errors\":0"), std::string::npos) << val.out;
}

// Where k changes sign between two rows, a 0..1 weight has a kink at k = 0:
// the driver curve carries a key there, so that each target's weight,
// interpolated linearly between its keys, is k / k_at_weight_1 clamped to 0..1.
TEST_F(ExportCli, DriverCurvesKeyTheKinkWhereKChangesSign) {
  nlohmann::json rig = nlohmann::json::parse(testing::ReadFile(P("rig.json")));
  for (auto& m : rig["muscles"]) {
    auto& t = m["table"];  // rows -15, 0, +15: k at -7.5 made of the other sign
    const double k_dn = t[0]["k"];
    t.insert(t.begin() + 1,
             nlohmann::json::object({{"gaze_deg", -7.5}, {"k", -0.5 * k_dn}, {"k_sigma", 0.01}}));
  }
  testing::WriteFile(*dir_ / "rig_kink.json", rig.dump());
  const RunResult r =
      RunBinary(testing::Env("LIDCAL_BIN"), {"export", P("rig_kink.json"), "-o", P("ex_kink")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto curves = nlohmann::json::parse(testing::ReadFile(P("ex_kink/driver_curves.json")));
  ASSERT_EQ(curves["curves"].size(), 8u);
  const auto k_of = [](const nlohmann::json& table, double g) {
    for (size_t i = 0; i + 1 < table.size(); ++i) {
      const double g0 = table[i]["gaze_deg"], g1 = table[i + 1]["gaze_deg"];
      if (g0 <= g && g <= g1)
        return table[i]["k"].get<double>() +
               (table[i + 1]["k"].get<double>() - table[i]["k"].get<double>()) * (g - g0) /
                   (g1 - g0);
    }
    return 0.0;
  };
  for (const auto& c : curves["curves"]) {
    const nlohmann::json* table = nullptr;
    for (const auto& m : rig["muscles"])
      if (m["name"] == c["muscle"]) table = &m["table"];
    ASSERT_NE(table, nullptr);
    EXPECT_EQ(c["keys"].size(), 5u) << c["target"];  // 4 rows and the crossing at -10
    nlohmann::json keys = nlohmann::json::array();   // the keys as (gaze_deg, k := weight) rows
    for (const auto& key : c["keys"]) keys.push_back({{"gaze_deg", key[0]}, {"k", key[1]}});
    for (double g : {-13.0, -12.0, -10.0, -9.0, -4.0, 7.0}) {
      const double want = std::clamp(k_of(*table, g) / c["k_at_weight_1"].get<double>(), 0.0, 1.0);
      EXPECT_NEAR(k_of(keys, g), want, 1e-9) << c["target"] << " at " << g;
    }
  }
}

TEST_F(ExportCli, CameraYamlReadsBack) {
  testing::WriteFile(*dir_ / "cal.json", R"({"format": "lidcal.calibration/1",
    "board_mm_from_px": [[0.07, 0, -50], [0, 0.07, -25], [0, 0, 1]], "board_center_px": [700, 350],
    "mm_per_px": 0.07, "camera": {"image_size": [1400, 700],
    "K": [[3000, 0, 699.5], [0, 3001, 349.5], [0, 0, 1]], "dist": [-0.1, 0.02, 0.001, -0.002, 0]}})");
  const RunResult r = RunBinary(
      testing::Env("LIDCAL_BIN"),
      {"export", P("rig.json"), P("rig/face.obj"), "-o", P("ex2"), "--calibration", P("cal.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  cv::FileStorage fs(P("ex2/camera.yml"), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat k, dist;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> dist;
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 1400);
  EXPECT_DOUBLE_EQ(k.at<double>(1, 1), 3001);
  EXPECT_DOUBLE_EQ(dist.at<double>(0, 3), -0.002);
  EXPECT_TRUE(std::filesystem::exists(*dir_ / "ex2" / "rig_morphs.glb"));
}

TEST_F(ExportCli, BadInputsWriteNothing) {
  testing::WriteFile(*dir_ / "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n");
  RunResult r = RunBinary(testing::Env("LIDCAL_BIN"),
                          {"export", P("rig.json"), P("bad.obj"), "-o", P("ex3")});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("bad.obj: line 3"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "ex3" / "driver_curves.json"));
  r = RunBinary(testing::Env("LIDCAL_BIN"), {"export", P("m.json"), "-o", P("ex4")});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("format"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lidcal
