#include <filesystem>
#include <iomanip>
#include <optional>
#include <ostream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "lidcal/calib/calib.h"
#include "lidcal/cli/commands.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/image_io.h"
#include "lidcal/core/session.h"

namespace lidcal::cli {
namespace fs = std::filesystem;
namespace {

const char* RoleName(ImageRole role) {
  return role == ImageRole::kValidation ? "validation" : "fit";
}

// Why the lids of one eye were not measured ("" when both were).
std::string EyeReason(const measure::EyeMeasurement& e) {
  if (!e.found) return e.reason;
  const measure::LidMargin& u = e.lids.upper;
  const measure::LidMargin& l = e.lids.lower;
  if (u.found && l.found) return "";
  if (!u.found && !l.found && u.reason == l.reason) return u.reason;
  std::string out;
  if (!u.found) out = "upper: " + u.reason;
  if (!l.found) out += (out.empty() ? "" : "; ") + std::string("lower: ") + l.reason;
  return out;
}

// Each eye's reason for the tips a photo could not measure: "right eye: ...;
// left eye: ...". With `all` false, the missing eye of a one-eye close-up
// ("not in the photo") is left out.
std::string Reasons(const measure::PhotoMeasurement& p, bool all) {
  std::string out;
  for (size_t k = 0; k < 2; ++k) {
    const measure::EyeMeasurement& e = p.eyes[k];
    const std::string eye_why = EyeReason(e);
    if (eye_why.empty() || (!all && !p.side_source.empty() && !e.found)) continue;
    out += (out.empty() ? "" : "; ") +
           std::string(measure::EyeName(static_cast<measure::EyeSide>(k))) + " eye: " + eye_why;
  }
  return out;
}

}  // namespace

ExitCode RunMeasure(const MeasureCommand& command, std::ostream& out, std::ostream& err) {
  std::string why;
  if (!command.options.IsValid(&why)) throw InputError("command line", "", why);
  ImageLoadOptions image_options;
  image_options.max_pixels = command.max_pixels;
  if (!image_options.IsValid(&why)) throw InputError("--max-pixels", "", why);

  std::vector<measure::SessionPhoto> photos;
  std::vector<fs::path> paths;
  std::vector<cv::Mat> colour;  // for the overlays
  std::array<std::optional<cv::Rect>, 2> rois;
  std::vector<std::pair<std::string, std::string>> hashes;
  const auto load = [&](const fs::path& path, const std::string& name, double gaze_deg,
                        const std::string& role) {
    const std::string bytes = ReadFileBytes(path, image_options.max_file_bytes);
    hashes.emplace_back(name, Sha256Hex(bytes));
    Image image = DecodeImage(bytes, path.string(), image_options);
    photos.push_back({name, gaze_deg, role, ToGrey(image)});
    paths.push_back(path);
    if (!command.overlay_dir.empty()) colour.push_back(image.bgr);
  };
  if (!command.session.empty()) {
    SessionLoadOptions options;
    options.image = image_options;
    const Session s = LoadSession(command.session, options);
    for (const std::string& w : s.warnings) err << "warning: " << w << "\n";
    hashes.emplace_back(fs::path(command.session).filename().string(),
                        Sha256Hex(ReadFileBytes(command.session, kMaxJsonBytes)));
    const fs::path base = fs::path(command.session).parent_path();
    for (const GazeEntry& g : s.images) {
      for (const fs::path& f : g.files)
        load(f, fs::relative(f, base.empty() ? "." : base).generic_string(), g.gaze_deg,
             RoleName(g.role));
    }
    const auto to_rect = [](const RoiPx& r) {
      return cv::Rect(static_cast<int>(std::lround(r.x)), static_cast<int>(std::lround(r.y)),
                      static_cast<int>(std::lround(r.w)), static_cast<int>(std::lround(r.h)));
    };
    if (s.eyes.right) rois[0] = to_rect(*s.eyes.right);
    if (s.eyes.left) rois[1] = to_rect(*s.eyes.left);
  } else {
    if (!command.calibration.empty())
      throw InputError("--calibration", "", "measure --image works in pixels only; give a session");
    load(command.image, fs::path(command.image).filename().string(), 0, "fit");
  }

  std::optional<calib::PlaneMm> plane;
  if (!command.calibration.empty()) {
    const std::string bytes = ReadFileBytes(command.calibration, kMaxJsonBytes);
    const Json doc = ParseJsonDocument(bytes, command.calibration, "lidcal.calibration", 1);
    hashes.emplace_back(fs::path(command.calibration).filename().string(), Sha256Hex(bytes));
    const calib::CalibrationFile c = calib::ParseCalibration(JsonView(doc, command.calibration));
    if (c.camera && c.camera->image_size != photos.front().grey.size()) {
      std::ostringstream m;
      m << c.camera->image_size.width << "x" << c.camera->image_size.height
        << " differs from the gaze photos' " << photos.front().grey.cols << "x"
        << photos.front().grey.rows << "; calibrate with the camera the photos were taken with";
      throw InputError(command.calibration, "camera.image_size", m.str());
    }
    plane.emplace(c.board_mm_from_px, c.board_center_px, c.camera);
  }

  const measure::SessionMeasurement m =
      measure::MeasureSession(photos, rois, plane ? &*plane : nullptr, command.options);
  size_t ref = 0;
  while (ref < photos.size() && photos[ref].gaze_deg != 0) ++ref;
  if (measure::TipsFound(m.photos[ref]) == 0) {
    err << "lidcal measure: " << paths[ref].string()
        << ": no lid tip measurable: " << OneLine(Reasons(m.photos[ref], true)) << "\n";
    return ExitCode::kNotMeasurable;
  }
  for (const std::string& w : m.warnings) err << "warning: " << w << "\n";
  for (const measure::PhotoMeasurement& p : m.photos) {
    const std::string tips_why = Reasons(p, false);
    if (!tips_why.empty()) err << "warning: " << p.file << ": " << OneLine(tips_why) << "\n";
    if (p.side_source == measure::kSideUnknown)
      err << "warning: " << p.file << ": one eye in the photo; " << measure::kSideUnknown << "\n";
  }

  OrderedJson doc = measure::MeasurementsToJson(m);
  OrderedJson provenance = Provenance(hashes, measure::MeasureOptionsToJson(command.options));
  doc["provenance"] = provenance;

  OutputBatch batch;
  if (!command.overlay_dir.empty()) {
    std::error_code ec;
    fs::create_directories(command.overlay_dir, ec);
    for (size_t i = 0; i < photos.size(); ++i) {
      std::vector<unsigned char> png;
      cv::imencode(".png", measure::DrawMeasurement(colour[i], m.photos[i]), png);
      batch.Add(fs::path(command.overlay_dir) / (paths[i].stem().string() + "_lids.png"),
                std::string(png.begin(), png.end()));
    }
  }
  batch.Add(command.output, DumpJson(doc));
  batch.Commit();
  int tips = 0, in_photos = 0;  // a one-eye close-up shows 2 tips
  for (const measure::PhotoMeasurement& p : m.photos) {
    tips += measure::TipsFound(p);
    in_photos += p.side_source.empty() ? 4 : 2;
  }
  out << command.output << ": " << photos.size() << " photo(s), " << tips << " of " << in_photos
      << " lid tips measured, " << m.displacements.size() << " displacement set(s); eyes from "
      << m.eye_source << "\n";
  return ExitCode::kOk;
}

}  // namespace lidcal::cli
