#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <mutex>
#include <optional>
#include <thread>

#include <unistd.h>
#include <ostream>
#include <set>
#include <sstream>

#include "lidcal/cli/commands.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/session.h"
#include "report.h"

namespace lidcal::cli {
namespace fs = std::filesystem;

namespace {

// One session into `dir` (see RunCommand).
ExitCode RunSession(const RunCommand& command, fs::path manifest, const fs::path& dir,
                    std::ostream& out, std::ostream& err) {
  std::error_code ec;
  if (fs::is_directory(manifest, ec)) manifest /= "session.json";
  SessionLoadOptions load;
  load.image.max_pixels = command.max_pixels;
  std::string why;
  if (!load.image.IsValid(&why)) throw InputError("--max-pixels", "", why);
  const Session session = LoadSession(manifest, load);
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec))
    throw OutputError(dir.string(), "cannot create the output folder");
  const std::string overlays = command.overlays ? (dir / "overlays").string() : "";
  // Each stage's messages are held back: on success they pass on as they are;
  // a failing stage's reason becomes the run's one line. (An input error a
  // stage throws names its file and field and ends the run as it is.)
  // A warning that several stages give (each reads the manifest) is printed once.
  std::set<std::string> warned;
  const auto stage = [&](const char* name, const auto& body) {
    std::ostringstream held;
    const ExitCode rc = body(held);
    if (rc == ExitCode::kOk) {
      std::istringstream lines(held.str());
      for (std::string l; std::getline(lines, l);)
        if (l.rfind("warning:", 0) != 0 || warned.insert(l).second) err << l << "\n";
      return rc;
    }
    std::string reason;
    std::istringstream lines(held.str());
    for (std::string l; std::getline(lines, l);) {
      if (l.rfind("warning:", 0) == 0 || l.rfind("note:", 0) == 0) continue;
      reason = l.rfind("lidcal ", 0) == 0 ? l.substr(l.find(": ") + 2) : l;
      break;
    }
    err << "lidcal run: stopped at " << name << ": " << reason
        << " (the files written before it stay valid)\n";
    return rc;
  };

  // 1. calib
  CalibCommand calib;
  calib.session = manifest.string();
  calib.output = (dir / "calibration.json").string();
  calib.overlay_dir = overlays;
  calib.options = command.calib;
  calib.max_pixels = command.max_pixels;
  if (ExitCode rc = stage("calib", [&](std::ostream& e) { return RunCalib(calib, out, e); });
      rc != ExitCode::kOk)
    return rc;

  // 2. measure
  MeasureCommand measure;
  measure.session = manifest.string();
  measure.calibration = calib.output;
  measure.output = (dir / "measurements.json").string();
  measure.overlay_dir = overlays;
  measure.options = command.measure;
  measure.max_pixels = command.max_pixels;
  if (ExitCode rc = stage("measure", [&](std::ostream& e) { return RunMeasure(measure, out, e); });
      rc != ExitCode::kOk)
    return rc;

  // 3. fit and export, when the manifest names a rig definition; 4. validate,
  //    when it has validation photos.
  bool fitted = false;
  std::optional<fs::path> rig_definition = session.rig_definition;
  if (!rig_definition && session.mesh) {
    // 3a. place, when the manifest names a face mesh instead.
    PlaceCommand place;
    place.mesh = session.mesh->string();
    if (session.eyeballs) place.eyeballs = session.eyeballs->string();
    place.options.units = session.mesh_units;
    place.output = (dir / "rig_def.json").string();
    place.overlay_dir = overlays;
    if (ExitCode rc = stage("place", [&](std::ostream& e) { return RunPlace(place, out, e); });
        rc != ExitCode::kOk)
      return rc;
    rig_definition = place.output;
  }
  if (rig_definition) {
    FitCommand fit;
    fit.measurements = measure.output;
    fit.rig_definition = rig_definition->string();
    fit.output = (dir / "rig.json").string();
    fit.options = command.fit;
    if (ExitCode rc = stage("fit", [&](std::ostream& e) { return RunFit(fit, out, e); });
        rc != ExitCode::kOk)
      return rc;
    fitted = true;
    // Exports for DCC tools: the mesh is the rig definition's, relative to it.
    ExportCommand ex;
    ex.rig = fit.output;
    ex.output_dir = (dir / "export").string();
    ex.calibration = calib.output;
    const Json def =
        ParseJson(ReadFileBytes(fit.rig_definition, kMaxJsonBytes), fit.rig_definition);
    if (def.contains("mesh") && def["mesh"].is_string())
      ex.mesh = (rig_definition->parent_path() / def["mesh"].get<std::string>()).string();
    if (ExitCode rc = stage("export", [&](std::ostream& e) { return RunExport(ex, out, e); });
        rc != ExitCode::kOk)
      return rc;
  } else {
    err << "note: " << manifest.string()
        << ": no rig_definition or mesh in the manifest, so no fit (rig.json) and no validation\n";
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
    if (ExitCode rc =
            stage("validate", [&](std::ostream& e) { return RunValidate(validate, out, e); });
        rc != ExitCode::kOk)
      return rc;
  }

  // 5. report.html
  const std::string subject = session.subject.empty() ? manifest.string() : session.subject;
  WriteFileAtomic(
      dir / "report.html",
      RenderReport(dir, subject,
                   manifest.parent_path().empty() ? fs::path(".") : manifest.parent_path()));
  out << (dir / "report.html").string() << ": the report; open it in a browser\n";
  return ExitCode::kOk;
}

struct Outcome {
  ExitCode code = ExitCode::kOk;
  std::string log;   // everything the stages printed
  std::string line;  // the first error line, when failed
};

Outcome RunGuardedSession(const RunCommand& command, const fs::path& session, const fs::path& dir) {
  std::ostringstream out, err;
  Outcome o;
  try {
    o.code = RunSession(command, session, dir, out, err);
  } catch (const InputError& e) {
    err << "lidcal run: " << OneLine(e.what()) << "\n";
    o.code = ExitCode::kInvalidInput;
  } catch (const OutputError& e) {
    err << "lidcal run: " << OneLine(e.what()) << "\n";
    o.code = ExitCode::kOutputFailed;
  } catch (const std::exception& e) {
    err << "lidcal run: internal error: " << OneLine(e.what()) << "\n";
    o.code = ExitCode::kInternal;
  }
  o.log = out.str() + err.str();
  std::istringstream lines(err.str());
  for (std::string l; std::getline(lines, l);) {
    if (l.rfind("warning:", 0) == 0 || l.rfind("note:", 0) == 0) continue;
    o.line = l;
    break;
  }
  return o;
}

// Key numbers of a finished session, read back from what it wrote.
std::string KeyNumbers(const fs::path& dir) {
  std::ostringstream s;
  const auto load = [&](const char* name) -> std::optional<Json> {
    try {
      return ParseJson(ReadFileBytes(dir / name, kMaxJsonBytes), (dir / name).string());
    } catch (const std::exception&) {
      return std::nullopt;
    }
  };
  if (auto c = load("calibration.json")) s << (*c)["mm_per_px"].get<double>() << " mm/px";
  if (auto m = load("measurements.json")) {
    int tips = 0, total = 0;
    for (const auto& im : (*m)["images"]) {
      for (const char* side : {"right", "left"}) {
        for (const char* lid : {"upper", "lower"}) {
          ++total;
          tips += im["eyes"][side][lid]["tip_px"].is_array();
        }
      }
    }
    s << " | " << tips << "/" << total << " tips";
  } else {
    s << " | -";
  }
  if (auto v = load("validation.json")) {
    s << " | " << std::setprecision(3) << (*v)["rms_error_mm"].get<double>() << " mm";
  } else {
    s << " | -";
  }
  return s.str();
}

bool IsSession(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) || fs::is_regular_file(p / "session.json", ec);
}

}  // namespace

ExitCode RunRun(const RunCommand& command, std::ostream& out, std::ostream& err) {
  if (command.jobs < 1 || command.jobs > 64) throw InputError("--jobs", "", "must be in [1, 64]");
  if (command.sessions.empty()) throw InputError("command line", "", "no session given");
  // One session: its files go straight into OUT_DIR.
  if (command.sessions.size() == 1 && IsSession(command.sessions[0]))
    return RunSession(command, command.sessions[0], command.output_dir, out, err);

  // Batch: the sessions given, or the session folders inside the one folder given.
  std::vector<fs::path> sessions;
  std::error_code ec;
  if (command.sessions.size() == 1) {
    if (!fs::exists(command.sessions[0], ec))
      throw InputError(command.sessions[0], "", "no such file or folder");
    if (!fs::is_directory(command.sessions[0], ec))
      throw InputError(command.sessions[0], "",
                       "not a session folder, manifest or folder of sessions");
    for (const auto& e : fs::directory_iterator(command.sessions[0], ec))
      if (e.is_directory() && IsSession(e.path())) sessions.push_back(e.path());
    std::sort(sessions.begin(), sessions.end());
    if (sessions.empty())
      throw InputError(command.sessions[0], "", "no session.json in it or in its subfolders");
  } else {
    for (const std::string& s : command.sessions) sessions.emplace_back(s);
  }
  std::vector<std::string> names;
  for (const fs::path& s : sessions) {
    fs::path folder = fs::is_directory(s, ec) ? s : s.parent_path();
    std::string name = folder.filename().string();
    if (name.empty() || name == ".") name = "session";
    std::string unique = name;
    for (int k = 2; std::find(names.begin(), names.end(), unique) != names.end(); ++k)
      unique = name + "_" + std::to_string(k);
    names.push_back(unique);
  }
  fs::create_directories(command.output_dir, ec);
  if (!fs::is_directory(command.output_dir, ec))
    throw OutputError(command.output_dir, "cannot create the output folder");

  std::vector<Outcome> outcomes(sessions.size());
  std::atomic<size_t> next{0};
  std::mutex print;
  size_t done = 0;
  const bool tty = isatty(fileno(stderr));
  const auto worker = [&] {
    for (size_t i = next++; i < sessions.size(); i = next++) {
      const fs::path dir = fs::path(command.output_dir) / names[i];
      outcomes[i] = RunGuardedSession(command, sessions[i], dir);
      std::error_code e2;
      if (fs::is_directory(dir, e2)) {
        try {
          WriteFileAtomic(dir / "run.log", outcomes[i].log);
        } catch (const std::exception&) {
        }
      }
      std::lock_guard<std::mutex> lock(print);
      ++done;
      if (tty) err << "\r\033[K";
      err << "[" << done << "/" << sessions.size() << "] " << names[i] << ": "
          << (outcomes[i].code == ExitCode::kOk ? "ok" : "FAILED: " + outcomes[i].line) << "\n";
      if (tty && done < sessions.size())
        err << "running " << (sessions.size() - done) << " more..." << std::flush;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::min<int>(command.jobs, static_cast<int>(sessions.size())); ++t)
    pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();

  out << "| session | status | mm/px | lid tips | validation RMS | output |\n"
      << "|---|---|---|---|---|---|\n";
  ExitCode first_failure = ExitCode::kOk;
  for (size_t i = 0; i < sessions.size(); ++i) {
    const fs::path dir = fs::path(command.output_dir) / names[i];
    const bool ok = outcomes[i].code == ExitCode::kOk;
    if (!ok && first_failure == ExitCode::kOk) first_failure = outcomes[i].code;
    out << "| " << names[i] << " | "
        << (ok ? std::string("ok")
               : "failed (exit " + std::to_string(static_cast<int>(outcomes[i].code)) + ")")
        << " | " << KeyNumbers(dir) << " | " << dir.string() << " |\n";
  }
  return first_failure;
}

}  // namespace lidcal::cli
