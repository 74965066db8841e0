#include <filesystem>
#include <ostream>
#include <sstream>

#include "lidcal/cli/commands.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/session.h"
#include "report.h"

namespace lidcal::cli {
namespace fs = std::filesystem;

ExitCode RunRun(const RunCommand& command, std::ostream& out, std::ostream& err) {
  fs::path manifest = command.session;
  std::error_code ec;
  if (fs::is_directory(manifest, ec)) manifest /= "session.json";
  SessionLoadOptions load;
  load.image.max_pixels = command.max_pixels;
  std::string why;
  if (!load.image.IsValid(&why)) throw InputError("--max-pixels", "", why);
  const Session session = LoadSession(manifest, load);
  const fs::path dir = command.output_dir;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec))
    throw OutputError(dir.string(), "cannot create the output folder");
  const std::string overlays = command.overlays ? (dir / "overlays").string() : "";
  const auto stop = [&](const char* stage, ExitCode rc) {
    err << "lidcal run: stopped at " << stage << "; the files written before it stay valid\n";
    return rc;
  };

  // 1. calib
  CalibCommand calib;
  calib.session = manifest.string();
  calib.output = (dir / "calibration.json").string();
  calib.overlay_dir = overlays;
  calib.options = command.calib;
  calib.max_pixels = command.max_pixels;
  if (ExitCode rc = RunCalib(calib, out, err); rc != ExitCode::kOk) return stop("calib", rc);

  // 2. measure
  MeasureCommand measure;
  measure.session = manifest.string();
  measure.calibration = calib.output;
  measure.output = (dir / "measurements.json").string();
  measure.overlay_dir = overlays;
  measure.options = command.measure;
  measure.max_pixels = command.max_pixels;
  if (ExitCode rc = RunMeasure(measure, out, err); rc != ExitCode::kOk) return stop("measure", rc);

  // 3. fit, when the manifest names a rig definition; 4. validate, when it has
  //    validation photos.
  bool fitted = false;
  if (session.rig_definition) {
    FitCommand fit;
    fit.measurements = measure.output;
    fit.rig_definition = session.rig_definition->string();
    fit.output = (dir / "rig.json").string();
    fit.options = command.fit;
    if (ExitCode rc = RunFit(fit, out, err); rc != ExitCode::kOk) return stop("fit", rc);
    fitted = true;
  } else {
    err << "note: " << manifest.string()
        << ": no rig_definition in the manifest, so no fit (rig.json) and no validation\n";
  }
  bool has_validation = false;
  for (const GazeEntry& g : session.images) has_validation |= g.role == ImageRole::kValidation;
  if (fitted && has_validation) {
    ValidateCommand validate;
    validate.rig = (dir / "rig.json").string();
    validate.measurements = measure.output;
    validate.output = (dir / "validation.json").string();
    validate.calibration = calib.output;
    validate.overlay_dir = overlays;
    validate.photos_dir = manifest.parent_path().empty() ? "." : manifest.parent_path().string();
    validate.max_pixels = command.max_pixels;
    if (ExitCode rc = RunValidate(validate, out, err); rc != ExitCode::kOk)
      return stop("validate", rc);
  }

  // 5. report.html
  const std::string subject = session.subject.empty() ? manifest.string() : session.subject;
  WriteFileAtomic(dir / "report.html", RenderReport(dir, subject));
  out << (dir / "report.html").string() << ": the report; open it in a browser\n";
  return ExitCode::kOk;
}

}  // namespace lidcal::cli
