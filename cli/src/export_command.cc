// lidcal export: the rig for the tools riggers use (see ExportCommand).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <ostream>
#include <sstream>

#include <tiny_gltf.h>
#include <opencv2/core/persistence.hpp>

#include "lidcal/calib/calib.h"
#include "lidcal/cli/commands.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/version.h"
#include "lidcal/fit/deformer.h"
#include "lidcal/fit/rig.h"

namespace lidcal::cli {
namespace fs = std::filesystem;
namespace {

// Appends `bytes` to the buffer (4-byte aligned) and returns its bufferView.
int AddView(tinygltf::Model& model, const void* data, size_t bytes, int target) {
  std::vector<unsigned char>& buf = model.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buf.size();
  view.byteLength = bytes;
  view.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size() - 1);
}

int AddVec3Accessor(tinygltf::Model& model, const std::vector<float>& xyz) {
  tinygltf::Accessor a;
  a.bufferView =
      AddView(model, xyz.data(), xyz.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = TINYGLTF_TYPE_VEC3;
  a.count = xyz.size() / 3;
  a.minValues = {1e30, 1e30, 1e30};
  a.maxValues = {-1e30, -1e30, -1e30};
  for (size_t i = 0; i < xyz.size(); ++i) {
    a.minValues[i % 3] = std::min(a.minValues[i % 3], static_cast<double>(xyz[i]));
    a.maxValues[i % 3] = std::max(a.maxValues[i % 3], static_cast<double>(xyz[i]));
  }
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size() - 1);
}

std::string Number(double v) {
  std::ostringstream s;
  s << std::setprecision(9) << v;
  return s.str();
}

// The table's angles plus, between two rows where k changes sign, the angle
// where it is 0, in increasing order.
std::vector<double> KeyAngles(const std::vector<fit::TableRow>& table) {
  std::vector<double> out;
  for (size_t i = 0; i < table.size(); ++i) {
    if (i > 0) {
      const fit::TableRow& a = table[i - 1];
      const fit::TableRow& b = table[i];
      if ((a.k < 0 && b.k > 0) || (a.k > 0 && b.k < 0))
        out.push_back(a.gaze_deg + (b.gaze_deg - a.gaze_deg) * (0 - a.k) / (b.k - a.k));
    }
    out.push_back(table[i].gaze_deg);
  }
  return out;
}

}  // namespace

ExitCode RunExport(const ExportCommand& command, std::ostream& out, std::ostream& err) {
  const std::string rig_bytes = ReadFileBytes(command.rig, kMaxJsonBytes);
  const Json rig_doc = ParseJsonDocument(rig_bytes, command.rig, "lidcal.rig", 1);
  const fit::Rig rig = fit::ParseRig(JsonView(rig_doc, command.rig));
  const fs::path dir = command.output_dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec))
    throw OutputError(dir.string(), "cannot create the output folder");
  OutputBatch batch;

  // The morph targets. With --weights normalized (the default) each muscle has
  // two, one at the table's largest k and one at its smallest, so that every
  // weight lies in 0..1 as engines and DCC tools expect (Unity clamps shape
  // weights to 0-100 %); each is named by the way it moves the lid's feature
  // point (y up): "<muscle>_raise" and "<muscle>_lower". With --weights k there
  // is one target per muscle, its unit field, weighted by k itself.
  if (command.weights != "normalized" && command.weights != "k")
    throw InputError("--weights", "", "must be normalized or k, not \"" + command.weights + "\"");
  const bool by_k = command.weights == "k";
  struct Target {
    std::string name;
    size_t muscle;
    double k_at_one;  // the muscle's k at weight 1
  };
  std::vector<Target> targets;
  {
    std::vector<float> features;
    for (const fit::FittedMuscle& m : rig.muscles)
      for (int a = 0; a < 3; ++a) features.push_back(static_cast<float>(m.def.feature_point[a]));
    const fit::Deformer at_features(rig, features);
    for (size_t i = 0; i < rig.muscles.size(); ++i) {
      const fit::FittedMuscle& m = rig.muscles[i];
      if (by_k) {
        targets.push_back({m.def.name, i, 1.0});
        continue;
      }
      double k_lo = 0, k_hi = 0;
      for (const fit::TableRow& r : m.table) {
        k_lo = std::min(k_lo, r.k);
        k_hi = std::max(k_hi, r.k);
      }
      const bool up_for_positive_k = at_features.UnitField(i)[3 * i + 1] >= 0;
      if (k_hi > 0)
        targets.push_back({m.def.name + (up_for_positive_k ? "_raise" : "_lower"), i, k_hi});
      if (k_lo < 0)
        targets.push_back({m.def.name + (up_for_positive_k ? "_lower" : "_raise"), i, k_lo});
    }
  }
  const auto weight = [&](const Target& t, double k) {
    return by_k ? k : std::clamp(k / t.k_at_one, 0.0, 1.0) + 0.0;  // + 0.0: no "-0"
  };

  // Driver curves: each target's weight against the gaze, JSON and CSV. The
  // keys are the table's rows plus, where k changes sign between two rows, the
  // angle where it is 0: there a 0..1 weight has a kink, so that linear
  // interpolation between the keys gives each weight exactly.
  OrderedJson curves = OrderedJson::array();
  std::vector<double> angles;
  for (const fit::FittedMuscle& m : rig.muscles)
    for (double g : KeyAngles(m.table)) angles.push_back(g);
  std::sort(angles.begin(), angles.end());
  angles.erase(std::unique(angles.begin(), angles.end()), angles.end());
  for (const Target& t : targets) {
    OrderedJson keys = OrderedJson::array();
    for (double g : KeyAngles(rig.muscles[t.muscle].table))
      keys.push_back({g, weight(t, fit::Rig::K(rig.muscles[t.muscle], g))});
    OrderedJson c = {{"target", t.name}, {"muscle", rig.muscles[t.muscle].def.name}};
    if (!by_k) c["k_at_weight_1"] = t.k_at_one;
    c["keys"] = keys;
    curves.push_back(c);
  }
  OrderedJson dc;
  dc["format"] = "lidcal.driver_curves/1";
  dc["driver"] = "eye pitch: gaze_deg, degrees, up positive (0 = neutral, all weights 0)";
  dc["weights"] = command.weights;
  dc["value"] = by_k ? "morph target weight = muscle parameter k"
                     : "morph target weight in 0..1 = k / k_at_weight_1 where k has that sign, "
                       "else 0; the target is the muscle's field at k_at_weight_1";
  dc["interpolation"] = "linear";
  dc["extrapolation"] = "clamp";
  dc["curves"] = curves;
  const std::string rig_name = fs::path(command.rig).filename().string();
  dc["provenance"] =
      Provenance({{rig_name, Sha256Hex(rig_bytes)}}, OrderedJson{{"weights", command.weights}});
  batch.Add(dir / "driver_curves.json", DumpJson(dc));
  std::ostringstream csv;
  csv << "gaze_deg";
  for (const Target& t : targets) csv << "," << t.name;
  csv << "\n";
  for (double g : angles) {
    csv << Number(g);
    for (const Target& t : targets)
      csv << "," << Number(weight(t, fit::Rig::K(rig.muscles[t.muscle], g)));
    csv << "\n";
  }
  batch.Add(dir / "driver_curves.csv", csv.str());

  // glTF 2.0 binary: the mesh (metres, as glTF wants) with one morph target per
  // muscle, its unit displacement field; default weights 0.
  std::string mesh_path = command.mesh;
  if (mesh_path.empty() && rig_doc.contains("mesh") && rig_doc["mesh"].is_string())
    mesh_path = (fs::path(command.rig).parent_path() / rig_doc["mesh"].get<std::string>()).string();
  if (!mesh_path.empty()) {
    const fit::ObjMesh mesh = fit::ParseObj(ReadFileBytes(mesh_path, 1LL << 31), mesh_path);
    const std::vector<std::uint32_t> tri = fit::ObjTriangles(mesh, mesh_path);
    if (tri.empty()) throw InputError(mesh_path, "", "no faces: a glTF mesh needs triangles");
    const fit::Deformer deformer(rig, mesh.positions);
    const float kMetresPerUnit = static_cast<float>(0.001 * rig.mm_per_unit);
    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = std::string("lidcal ") + kVersion;
    {
      // Provenance: the rig's hash, as every lidcal output carries it.
      tinygltf::Value::Object p;
      p["source_rig"] = tinygltf::Value(rig_name);
      p["source_rig_sha256"] = tinygltf::Value(Sha256Hex(rig_bytes));
      p["units"] = tinygltf::Value(std::string("metres (the rig is in " + rig.units + ")"));
      tinygltf::Value::Object extras;
      extras["lidcal"] = tinygltf::Value(p);
      model.asset.extras = tinygltf::Value(extras);
    }
    model.buffers.resize(1);
    std::vector<float> rest = mesh.positions;
    for (float& v : rest) v *= kMetresPerUnit;
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = AddVec3Accessor(model, rest);
    tinygltf::Accessor idx;
    idx.bufferView = AddView(model, tri.data(), tri.size() * sizeof(std::uint32_t),
                             TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    idx.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    idx.type = TINYGLTF_TYPE_SCALAR;
    idx.count = tri.size();
    model.accessors.push_back(idx);
    prim.indices = static_cast<int>(model.accessors.size() - 1);
    tinygltf::Mesh gmesh;
    gmesh.name = "face";
    std::vector<tinygltf::Value> names;
    for (const Target& t : targets) {
      std::vector<float> field = deformer.UnitField(t.muscle);
      for (float& v : field) v *= static_cast<float>(kMetresPerUnit * t.k_at_one);
      prim.targets.push_back({{"POSITION", AddVec3Accessor(model, field)}});
      gmesh.weights.push_back(0.0);
      names.emplace_back(t.name);
    }
    gmesh.primitives.push_back(prim);
    tinygltf::Value::Object extras;
    extras["targetNames"] = tinygltf::Value(names);
    gmesh.extras = tinygltf::Value(extras);
    model.meshes.push_back(gmesh);
    tinygltf::Node node;
    node.mesh = 0;
    node.name = "face";
    model.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes = {0};
    model.scenes.push_back(scene);
    model.defaultScene = 0;
    model.buffers[0].uri.clear();
    std::ostringstream glb;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model, glb, /*prettyPrint=*/false, /*writeBinary=*/true))
      throw OutputError((dir / "rig_morphs.glb").string(), "the glTF writer failed");
    batch.Add(dir / "rig_morphs.glb", glb.str());
  } else {
    err << "note: " << command.rig << ": no mesh named, so no glTF (give MESH.obj)\n";
  }

  // The camera as OpenCV FileStorage YAML.
  if (!command.calibration.empty()) {
    const Json cal = ParseJsonDocument(ReadFileBytes(command.calibration, kMaxJsonBytes),
                                       command.calibration, "lidcal.calibration", 1);
    const calib::CalibrationFile c = calib::ParseCalibration(JsonView(cal, command.calibration));
    if (!c.camera) {
      err << "note: " << command.calibration
          << ": no camera block (one board view), so no camera.yml\n";
    } else {
      cv::FileStorage fs_out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
      fs_out.writeComment(std::string("lidcal ") + kVersion + ", from " +
                          fs::path(command.calibration).filename().string() + " (sha256 " +
                          Sha256Hex(ReadFileBytes(command.calibration, kMaxJsonBytes)) + ")");
      fs_out << "image_width" << c.camera->image_size.width;
      fs_out << "image_height" << c.camera->image_size.height;
      fs_out << "camera_matrix" << cv::Mat(c.camera->K);
      fs_out << "distortion_coefficients" << cv::Mat(c.camera->dist).reshape(1, 1);
      fs_out << "distortion_model"
             << "opencv k1 k2 p1 p2 k3";
      batch.Add(dir / "camera.yml", fs_out.releaseAndGetString());
    }
  }
  batch.Commit();
  out << dir.string() << ": driver_curves.json, driver_curves.csv"
      << (mesh_path.empty()
              ? ""
              : ", rig_morphs.glb (" + std::to_string(targets.size()) + " morph targets)")
      << "\n";
  return ExitCode::kOk;
}

}  // namespace lidcal::cli
