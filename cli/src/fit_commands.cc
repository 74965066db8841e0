#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <ostream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "head_frame.h"
#include "lidcal/calib/calib.h"
#include "lidcal/cli/commands.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/image_io.h"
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
  return {ParseJsonDocument(bytes, path, format, 1), Sha256Hex(bytes)};
}

// image.eyes.<side>.<lid>.tip_px for muscle "<side>_<lid>", if measured.
std::optional<cv::Point2d> TipPxIn(const JsonView& image, const std::string& muscle) {
  const auto cut = muscle.find('_');
  const auto eyes = image.Find("eyes");
  if (cut == std::string::npos || !eyes) return std::nullopt;
  const std::string side = muscle.substr(0, cut), lid = muscle.substr(cut + 1);
  if (!eyes->Has(side) || !eyes->Get(side).Has(lid)) return std::nullopt;
  const JsonView l = eyes->Get(side).Get(lid);
  if (!l.Has("tip_px") || l.Get("tip_px").IsNull()) return std::nullopt;
  const std::vector<double> t = l.Get("tip_px").Numbers(2);
  return cv::Point2d(t[0], t[1]);
}

// The first image with `gaze_deg`, if any.
std::optional<JsonView> FirstAt(const JsonView& root, double gaze_deg) {
  const auto images = root.Find("images");
  if (!images) return std::nullopt;
  for (const JsonView& im : images->Elements())
    if (im.Has("gaze_deg") && im.Get("gaze_deg").Number() == gaze_deg) return im;
  return std::nullopt;
}

// The tip of `muscle` in the first image with `gaze_deg`, if measured there.
std::optional<cv::Point2d> TipPx(const JsonView& root, double gaze_deg, const std::string& muscle) {
  const auto im = FirstAt(root, gaze_deg);
  return im ? TipPxIn(*im, muscle) : std::nullopt;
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
  const std::vector<fit::Observation> obs = fit::ReadObservations(
      JsonView(meas.doc, command.measurements), false, command.gaze == "measured");
  const fit::FitResult result = fit::FitRig(def, obs, command.options);
  if (!result.ok) {
    err << "lidcal fit: " << command.measurements << ": " << OneLine(result.reason) << "\n";
    return ExitCode::kNotMeasurable;
  }
  for (const std::string& w : result.warnings) err << "warning: " << w << "\n";
  OrderedJson doc = fit::RigToJson(result, command.options);
  OrderedJson options = command.options.ToJson();
  options["gaze"] = command.gaze;
  doc["provenance"] = Provenance(hashes, options);
  if (def_root.Has("mesh")) {
    // The rig definition names its mesh relative to itself; rig.json names it
    // relative to rig.json (where export looks for it).
    const fs::path mesh = def_root.Get("mesh").String();
    const fs::path from_def = fs::path(command.rig_definition).parent_path() / mesh;
    doc["mesh"] =
        mesh.is_absolute()
            ? mesh.generic_string()
            : fs::absolute(from_def)
                  .lexically_normal()
                  .lexically_relative(fs::absolute(command.output).parent_path().lexically_normal())
                  .generic_string();
  }
  WriteJsonFile(command.output, doc);
  std::ostringstream s;
  s << command.output << ": " << result.rig.muscles.size() << " muscles, " << result.observations
    << " observations, residual RMS dy " << std::setprecision(3) << result.residual_dy_rms_mm
    << " mm, dx " << result.residual_dx_rms_mm << " mm (" << result.observations_with_dx
    << " with dx, weighted by its σ_x)\n";
  for (const fit::FittedMuscle& m : result.rig.muscles) {
    s << "  " << std::left << std::setw(14) << m.def.name;
    for (const fit::TableRow& r : m.table) {
      s << "  " << std::setprecision(4) << std::showpos << r.gaze_deg << std::noshowpos
        << " deg: k " << r.k;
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
  std::optional<calib::PlaneMm> plane;
  std::string calibration_sha;
  if (!command.calibration.empty()) {
    const LoadedJson cal = LoadDocument(command.calibration, "lidcal.calibration");
    const calib::CalibrationFile c =
        calib::ParseCalibration(JsonView(cal.doc, command.calibration));
    plane.emplace(c.board_mm_from_px, c.board_center_px, c.camera);
    calibration_sha = cal.sha256;
  } else if (!command.overlay_dir.empty()) {
    throw InputError("--overlay", "",
                     "needs --calibration to place the predicted tips in the photos");
  }
  const JsonView meas_root(meas.doc, command.measurements);
  const HeadFrame head = plane ? HeadFrameOf(meas.doc, *plane) : HeadFrame{};
  struct Mark {
    cv::Point2d predicted;  // in the 0° photo's pixels
    std::string muscle;
  };
  std::map<double, std::vector<Mark>> marks;  // per validation angle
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
        rig.ImagePlaneMm(k * fit::MuscleField(m->def.geometry, m->def.feature_point));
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
    if (plane) {
      if (const auto tip0 = TipPx(meas_root, 0.0, o.muscle)) {
        // In the 0° photo's frame: the displacement is along the head's axes.
        const cv::Point2d at0 = plane->FromPx(*tip0);
        const cv::Point2d predicted_px =
            plane->ToPx(at0 + head.ToPlane({predicted[0], predicted[1]}));
        // In the first photo at this angle (the measured tip's), which the
        // head may have moved: px = 0° frame px + its head shift.
        const auto first = FirstAt(meas_root, o.gaze_deg);
        const cv::Point2d shift = first ? HeadShiftPx(first->json()) : cv::Point2d(0, 0);
        rows.back()["predicted_tip_px"] = {predicted_px.x + shift.x, predicted_px.y + shift.y};
        const auto measured_px = TipPx(meas_root, o.gaze_deg, o.muscle);
        if (measured_px) rows.back()["measured_tip_px"] = {measured_px->x, measured_px->y};
        marks[o.gaze_deg].push_back({predicted_px, o.muscle});
      }
    }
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
  if (plane)
    doc["provenance"]["inputs_sha256"][fs::path(command.calibration).filename().string()] =
        calibration_sha;
  OutputBatch batch;
  if (!command.overlay_dir.empty()) {
    const fs::path photos = command.photos_dir.empty()
                                ? fs::path(command.measurements).parent_path()
                                : fs::path(command.photos_dir);
    ImageLoadOptions image_options;
    image_options.max_pixels = command.max_pixels;
    std::error_code ec;
    fs::create_directories(command.overlay_dir, ec);
    for (const JsonView& im : meas_root.Get("images").Elements()) {
      const double gaze = im.Get("gaze_deg").Number();
      if (!marks.count(gaze) || !im.Has("file")) continue;
      const fs::path file = photos / im.Get("file").String();
      cv::Mat bgr = LoadImage(file, image_options).bgr;
      const int s = std::max(4, bgr.cols / 300);
      // The prediction moves with the head in this photo.
      const cv::Point2d shift = HeadShiftPx(im.json());
      for (const Mark& m : marks[gaze]) {
        const cv::Point p(static_cast<int>(std::lround(m.predicted.x + shift.x)),
                          static_cast<int>(std::lround(m.predicted.y + shift.y)));
        cv::drawMarker(bgr, p, cv::Scalar(0, 0, 255), cv::MARKER_CROSS, 3 * s, std::max(1, s / 3),
                       cv::LINE_AA);
        // The tip measured in this photo (each photo at an angle has its own).
        if (const auto measured = TipPxIn(im, m.muscle)) {
          cv::circle(bgr,
                     cv::Point(static_cast<int>(std::lround(measured->x)),
                               static_cast<int>(std::lround(measured->y))),
                     s, cv::Scalar(0, 200, 0), std::max(1, s / 3), cv::LINE_AA);
        }
      }
      std::vector<unsigned char> png;
      cv::imencode(".png", bgr, png);
      batch.Add(fs::path(command.overlay_dir) / (file.stem().string() + "_validation.png"),
                std::string(png.begin(), png.end()));
    }
  }
  batch.Add(command.output, DumpJson(doc));
  batch.Commit();
  table << "RMS error " << std::setprecision(3) << (n ? std::sqrt(ss / n) : 0.0) << " mm over "
        << rows.size() << " comparisons -> " << command.output << "\n";
  out << table.str();
  return ExitCode::kOk;
}

}  // namespace lidcal::cli
