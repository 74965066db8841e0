#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <ostream>
#include <sstream>

#include "lidcal/cli/commands.h"
#include "lidcal/core/file_io.h"
#include "lidcal/fit/deformer.h"
#include "lidcal/fit/fit.h"

namespace lidcal::cli {
namespace fs = std::filesystem;
namespace {

struct LoadedJson {
  Json doc;
  std::string sha256;
};

LoadedJson LoadDocument(const std::string& path, std::string_view format) {
  const std::string bytes = ReadFileBytes(path, kMaxJsonBytes);
  LoadedJson l{ParseJson(bytes, path), Sha256Hex(bytes)};
  const JsonView root(l.doc, path);
  if (!root.IsObject()) root.Fail("expected a JSON object");
  const std::string expected = std::string(format) + "/1";
  const std::string got = root.Get("format").String();
  if (got != expected)
    root.Get("format").Fail("expected \"" + expected + "\", got \"" + got + "\"");
  return l;
}

}  // namespace

ExitCode RunFit(const FitCommand& command, std::ostream& out, std::ostream& err) {
  std::string why;
  if (!command.options.IsValid(&why)) throw InputError("command line", "", why);
  const LoadedJson meas = LoadDocument(command.measurements, "lidcal.measurements");
  const LoadedJson def_doc = LoadDocument(command.rig_definition, "lidcal.rig_definition");
  const JsonView def_root(def_doc.doc, command.rig_definition);
  std::vector<std::pair<std::string, std::string>> hashes = {
      {fs::path(command.measurements).filename().string(), meas.sha256},
      {fs::path(command.rig_definition).filename().string(), def_doc.sha256}};
  // feature_vertex needs the mesh.
  std::vector<Eigen::Vector3d> vertices;
  const bool needs_mesh = def_doc.doc.dump().find("\"feature_vertex\"") != std::string::npos;
  if (needs_mesh) {
    const fs::path mesh =
        fs::path(command.rig_definition).parent_path() / def_root.Get("mesh").String();
    const std::string bytes = ReadFileBytes(mesh);
    const fit::ObjMesh obj = fit::ParseObj(bytes, mesh.string());
    for (size_t v = 0; v < obj.vertex_count(); ++v) {
      vertices.emplace_back(obj.positions[3 * v], obj.positions[3 * v + 1],
                            obj.positions[3 * v + 2]);
    }
    hashes.emplace_back(mesh.filename().string(), Sha256Hex(bytes));
  }
  const fit::RigDefinition def =
      fit::ParseRigDefinition(def_root, needs_mesh ? &vertices : nullptr);
  const std::vector<fit::Observation> obs =
      fit::ReadObservations(JsonView(meas.doc, command.measurements));
  const fit::FitResult result = fit::FitRig(def, obs, command.options);
  if (!result.ok) {
    err << "lidcal fit: " << command.measurements << ": " << OneLine(result.reason) << "\n";
    return ExitCode::kNotMeasurable;
  }
  for (const std::string& w : result.warnings) err << "warning: " << w << "\n";
  OrderedJson doc = fit::RigToJson(result, command.options);
  doc["provenance"] = Provenance(hashes, command.options.ToJson());
  if (def_root.Has("mesh")) doc["mesh"] = def_root.Get("mesh").String();
  WriteJsonFile(command.output, doc);
  std::ostringstream s;
  s << command.output << ": " << result.rig.muscles.size() << " muscles, " << result.observations
    << " observations, residual RMS " << std::setprecision(3) << result.residual_rms_mm << " mm\n";
  for (const fit::FittedMuscle& m : result.rig.muscles) {
    s << "  " << std::left << std::setw(14) << m.def.name;
    for (const fit::TableRow& r : m.table) {
      s << "  " << std::showpos << r.gaze_deg << std::noshowpos << " deg: k "
        << std::setprecision(4) << r.k;
      if (r.k_sigma > 0) s << " ± " << std::setprecision(2) << r.k_sigma;
    }
    s << "\n";
  }
  out << s.str();
  return ExitCode::kOk;
}

ExitCode RunDeform(const DeformCommand& command, std::ostream& out, std::ostream& err) {
  if (!std::isfinite(command.gaze_deg) || std::abs(command.gaze_deg) > 90) {
    throw InputError("--gaze-deg", "", "must be a finite angle within ±90°");
  }
  const LoadedJson rig_doc = LoadDocument(command.rig, "lidcal.rig");
  const fit::Rig rig = fit::ParseRig(JsonView(rig_doc.doc, command.rig));
  const std::string bytes = ReadFileBytes(command.mesh);
  const fit::ObjMesh mesh = fit::ParseObj(bytes, command.mesh);
  std::string why;
  if (!command.options.IsValid(&why)) throw InputError("command line", "", why);
  if (command.options.project_to_eyeball && !rig.right_eyeball && !rig.left_eyeball) {
    throw InputError(
        command.rig, "eyeball",
        "missing: --project-to-eyeball needs the eyeballs (rig definition's \"eyeball\" block)");
  }
  const fit::Deformer deformer(rig, mesh.positions, command.options);
  std::vector<float> positions(mesh.positions.size());
  if (deformer.Deform(command.gaze_deg, positions.data())) {
    err << "warning: " << command.gaze_deg
        << "° lies outside the rig's table; k is clamped to its end\n";
  }
  WriteFileAtomic(command.output, fit::WriteObj(mesh, positions));
  out << command.output << ": " << mesh.vertex_count() << " vertices at " << command.gaze_deg
      << "°";
  if (command.options.project_to_eyeball) {
    out << ", " << deformer.ShellVertexCount() << " lid vertices kept on the eyeballs";
  }
  out << "\n";
  return ExitCode::kOk;
}

ExitCode RunValidate(const ValidateCommand& command, std::ostream& out, std::ostream& err) {
  const LoadedJson rig_doc = LoadDocument(command.rig, "lidcal.rig");
  const LoadedJson meas = LoadDocument(command.measurements, "lidcal.measurements");
  const fit::Rig rig = fit::ParseRig(JsonView(rig_doc.doc, command.rig));
  const std::vector<fit::Observation> obs =
      fit::ReadObservations(JsonView(meas.doc, command.measurements), /*validation=*/true);
  if (obs.empty()) {
    err << "lidcal validate: " << command.measurements
        << ": no validation displacement (role \"validation\") to compare with\n";
    return ExitCode::kNotMeasurable;
  }
  OrderedJson rows = OrderedJson::array();
  std::map<std::string, std::pair<double, int>> per_muscle;
  double ss = 0;
  int n = 0;
  std::ostringstream table;
  table << "gaze_deg  muscle          measured_dy  predicted_dy  error_mm\n";
  for (const fit::Observation& o : obs) {
    const fit::FittedMuscle* m = nullptr;
    for (const fit::FittedMuscle& fm : rig.muscles) {
      if (fm.def.name == o.muscle) m = &fm;
    }
    if (!m) {
      err << "warning: " << o.source << ": the rig has no muscle \"" << o.muscle
          << "\" (skipped)\n";
      continue;
    }
    bool clamped = false;
    const double k = fit::Rig::K(*m, o.gaze_deg, &clamped);
    const Eigen::Vector2d predicted =
        k * fit::MuscleField(m->def.geometry, m->def.feature_point).head<2>();
    Eigen::Vector2d error = predicted - o.d_mm;
    if (!o.has_x) error[0] = 0;
    rows.push_back(
        {{"gaze_deg", o.gaze_deg},
         {"muscle", o.muscle},
         {"source", o.source},
         {"measured_mm", {o.has_x ? OrderedJson(o.d_mm[0]) : OrderedJson(nullptr), o.d_mm[1]}},
         {"predicted_mm", {predicted[0], predicted[1]}},
         {"error_mm", {error[0], error[1]}},
         {"k", k},
         {"clamped", clamped}});
    per_muscle[o.muscle].first += error.squaredNorm();
    per_muscle[o.muscle].second += o.has_x ? 2 : 1;
    ss += error.squaredNorm();
    n += o.has_x ? 2 : 1;
    char line[160];
    std::snprintf(line, sizeof(line), "%+8.2f  %-14s  %+11.3f  %+12.3f  %+8.3f%s\n", o.gaze_deg,
                  o.muscle.c_str(), o.d_mm[1], predicted[1], error[1],
                  clamped ? "  (clamped)" : "");
    table << line;
  }
  OrderedJson summary = OrderedJson::object();
  for (const auto& [name, acc] : per_muscle)
    summary[name] = {{"rms_error_mm", std::sqrt(acc.first / acc.second)}};
  OrderedJson doc = {
      {"format", "lidcal.validation/1"},
      {"comparisons", rows},
      {"rms_error_mm", n ? std::sqrt(ss / n) : 0.0},
      {"per_muscle", summary},
      {"provenance", Provenance({{fs::path(command.rig).filename().string(), rig_doc.sha256},
                                 {fs::path(command.measurements).filename().string(), meas.sha256}},
                                OrderedJson::object())}};
  WriteJsonFile(command.output, doc);
  table << "RMS error " << std::setprecision(3) << (n ? std::sqrt(ss / n) : 0.0) << " mm over "
        << rows.size() << " comparisons -> " << command.output << "\n";
  out << table.str();
  return ExitCode::kOk;
}

}  // namespace lidcal::cli
