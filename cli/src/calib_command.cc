#include <filesystem>
#include <iomanip>
#include <ostream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "lidcal/calib/calib.h"
#include "lidcal/cli/commands.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/image_io.h"
#include "lidcal/core/session.h"
#include "lidcal/core/version.h"

namespace lidcal::cli {
namespace fs = std::filesystem;
namespace {

OrderedJson Matrix(const cv::Matx33d& m) {
  OrderedJson rows = OrderedJson::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

struct BoardInput {
  std::string name;  // as written in the output ("board.jpg")
  fs::path path;
};

}  // namespace

OrderedJson Provenance(const std::vector<std::pair<std::string, std::string>>& input_sha256,
                       const OrderedJson& options) {
  OrderedJson hashes = OrderedJson::object();
  for (const auto& [name, sha] : input_sha256) hashes[name] = sha;
  return {{"tool", "lidcal"},
          {"tool_version", kVersion},
          {"inputs_sha256", hashes},
          {"options", options}};
}

ExitCode RunCalib(const CalibCommand& command, std::ostream& out, std::ostream& err) {
  std::string why;
  if (!command.options.IsValid(&why)) throw InputError("command line", "", why);
  ImageLoadOptions image_options;
  image_options.max_pixels = command.max_pixels;
  if (!image_options.IsValid(&why)) throw InputError("--max-pixels", "", why);

  // Board spec and photos.
  BoardSpec board;
  std::vector<BoardInput> inputs;
  std::vector<std::pair<std::string, std::string>> hashes;
  std::vector<std::string> warnings;
  if (!command.session.empty()) {
    SessionLoadOptions options;
    options.image = image_options;
    const Session s = LoadSession(command.session, options);
    for (const std::string& w : s.warnings) err << "warning: " << w << "\n";
    board = s.board;
    const fs::path base = fs::path(command.session).parent_path();
    for (const fs::path& p : s.board_images)
      inputs.push_back({fs::relative(p, base.empty() ? "." : base).string(), p});
    hashes.emplace_back(fs::path(command.session).filename().string(),
                        Sha256Hex(ReadFileBytes(command.session, kMaxJsonBytes)));
  } else {
    const std::string bytes = ReadFileBytes(command.board_file, kMaxJsonBytes);
    const Json doc = ParseJson(bytes, command.board_file);
    const JsonView root(doc, command.board_file);
    if (!root.IsObject()) root.Fail("expected a JSON object (the manifest's board object)");
    if (auto f = root.Find("format")) {
      if (f->String() != "lidcal.board/1")
        f->Fail("expected \"lidcal.board/1\", got \"" + f->String() + "\"");
    }
    std::vector<std::string> unknown;
    board = ParseBoardSpec(root, &unknown);
    for (const std::string& w : unknown) {
      if (w.find(": format:") == std::string::npos) err << "warning: " << w << "\n";
    }
    hashes.emplace_back(fs::path(command.board_file).filename().string(), Sha256Hex(bytes));
    for (const std::string& i : command.images) inputs.push_back({i, fs::path(i)});
  }

  // Detect.
  std::vector<calib::BoardDetection> detections;
  std::vector<cv::Mat> photos;
  for (const BoardInput& in : inputs) {
    const std::string bytes = ReadFileBytes(in.path, image_options.max_file_bytes);
    hashes.emplace_back(in.name, Sha256Hex(bytes));
    Image image = DecodeImage(bytes, in.path.string(), image_options);
    detections.push_back(calib::DetectBoard(ToGrey(image), board, command.options));
    if (!command.overlay_dir.empty()) photos.push_back(image.bgr);
  }
  const calib::Calibration cal = calib::Calibrate(detections, board, command.options);
  if (!cal.ok) {
    err << "lidcal calib: " << inputs[0].path.string() << ": " << OneLine(cal.reason) << "\n";
    return ExitCode::kNotMeasurable;
  }
  for (const std::string& w : cal.warnings) err << "warning: " << w << "\n";

  // calibration.json
  OrderedJson doc;
  doc["format"] = "lidcal.calibration/1";
  doc["board"] = BoardSpecToJson(board);
  OrderedJson images = OrderedJson::array();
  for (size_t i = 0; i < inputs.size(); ++i) {
    OrderedJson v = {{"file", inputs[i].name},
                     {"found", detections[i].found},
                     {"points_found", cal.views[i].points_found},
                     {"inliers", cal.views[i].inliers},
                     {"reprojection_rms_px", cal.views[i].reprojection_rms_px}};
    if (board.type == BoardSpec::Type::kAprilTagGrid) {
      v["tags_seen"] = detections[i].tags_seen;
      v["tag_layout"] = detections[i].tag_layout;
    }
    if (!detections[i].found) v["reason"] = detections[i].reason;
    images.push_back(v);
  }
  doc["images"] = images;
  doc["board_mm_from_px"] = Matrix(cal.board_mm_from_px);
  doc["board_mm_from_px_input"] =
      cal.camera ? "undistorted pixels (apply camera first)" : "image pixels";
  doc["board_center_px"] = {cal.board_center_px.x, cal.board_center_px.y};
  doc["mm_per_px"] = cal.mm_per_px;
  doc["mm_per_px_sigma"] = cal.mm_per_px_sigma;
  if (cal.camera) {
    const calib::CameraModel& c = *cal.camera;
    doc["camera"] = {{"image_size", {c.image_size.width, c.image_size.height}},
                     {"K", Matrix(c.K)},
                     {"dist", c.dist},
                     {"dist_model", "opencv k1 k2 p1 p2 k3"},
                     {"rms_px", c.rms_px},
                     {"view_rms_px", c.view_rms_px}};
  }
  doc["warnings"] = cal.warnings;
  doc["provenance"] = Provenance(hashes, command.options.ToJson());

  OutputBatch batch;
  if (!command.overlay_dir.empty()) {
    std::error_code ec;
    fs::create_directories(command.overlay_dir, ec);
    for (size_t i = 0; i < inputs.size(); ++i) {
      std::vector<unsigned char> png;
      cv::imencode(".png", calib::DrawDetection(photos[i], detections[i], board), png);
      batch.Add(
          fs::path(command.overlay_dir) / (fs::path(inputs[i].name).stem().string() + "_board.png"),
          std::string(png.begin(), png.end()));
    }
  }
  batch.Add(command.output, DumpJson(doc));
  batch.Commit();
  std::ostringstream line;
  line << std::setprecision(6) << command.output << ": " << cal.mm_per_px << " mm/px (sigma "
       << std::setprecision(2) << cal.mm_per_px_sigma << "), " << cal.views[0].inliers
       << " points, RMS " << std::setprecision(3) << cal.views[0].reprojection_rms_px << " px";
  if (cal.camera)
    line << "; camera fx " << std::setprecision(6) << cal.camera->K(0, 0) << " px, RMS "
         << std::setprecision(3) << cal.camera->rms_px << " px";
  out << line.str() << "\n";
  return ExitCode::kOk;
}

}  // namespace lidcal::cli
