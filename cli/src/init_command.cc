#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <optional>
#include <ostream>
#include <regex>

#include "lidcal/calib/calib.h"
#include "lidcal/cli/commands.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/image_io.h"
#include "lidcal/core/session.h"
#include "lidcal/measure/measure.h"

namespace lidcal::cli {
namespace fs = std::filesystem;
namespace {

constexpr const char* kFillIn = "FILL IN";

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool IsImage(const fs::path& p) {
  const std::string e = Lower(p.extension().string());
  for (const char* x : {".jpg", ".jpeg", ".png", ".tif", ".tiff", ".bmp", ".pgm", ".ppm", ".pnm"})
    if (e == x) return true;
  return false;
}

bool IsBoard(const std::string& stem) {
  for (const char* w : {"board", "checker", "apriltag", "aprilgrid", "chart", "calib"})
    if (stem.find(w) != std::string::npos) return true;
  return false;
}

// The gaze angle a file name gives (InitCommand documents the patterns).
std::optional<double> GazeFromName(const std::string& stem) {
  static const std::regex updown(
      R"((?:^|[^a-z])(up|dn|down)[_-]?(\d+)(?:[p.](\d+))?(?:deg)?(?:[^0-9]|$))");
  static const std::regex signed_deg(R"((?:^|[^0-9])([+-])(\d+)(?:[p.](\d+))?deg)");
  static const std::regex zero(
      R"((?:^|[^a-z0-9])(0+|neutral|straight|centre|center|front)(?:deg)?(?:[^a-z0-9]|$))");
  std::smatch m;
  const auto value = [](const std::string& whole, const std::string& frac) {
    return std::stod(whole + (frac.empty() ? "" : "." + frac));
  };
  if (std::regex_search(stem, m, updown)) {
    const double v = value(m[2], m[3]);
    return m[1] == "up" ? v : -v;
  }
  if (std::regex_search(stem, m, signed_deg)) {
    const double v = value(m[2], m[3]);
    return m[1] == "+" ? v : -v;
  }
  if (std::regex_search(stem, m, zero)) return 0.0;
  return std::nullopt;
}

// The pupils' mean height in a photo (px, y down), when an eye is found.
std::optional<double> PupilHeightPx(const cv::Mat& grey) {
  measure::MeasureOptions o;
  o.finder.locator = "own";
  const measure::PhotoMeasurement m = measure::MeasurePhoto(grey, {}, o);
  double sum = 0;
  int n = 0;
  for (const measure::EyeMeasurement& e : m.eyes) {
    if (!e.found) continue;
    sum += e.iris.pupil_center_px.y;
    ++n;
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

}  // namespace

ExitCode RunInit(const InitCommand& command, std::ostream& out, std::ostream& err) {
  const fs::path dir = command.dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "", "not a folder");
  const fs::path manifest = dir / "session.json";
  if (fs::exists(manifest, ec) && !command.force)
    throw OutputError(manifest.string(), "exists already; use --force to replace it");

  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && IsImage(e.path())) files.push_back(e.path().filename());
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw InputError(dir.string(), "", "no photos in it (JPEG, PNG, TIFF, BMP, PNM)");

  std::vector<std::string> boards, unknown;
  std::map<double, std::vector<std::string>> by_angle;
  for (const fs::path& f : files) {
    const std::string stem = Lower(f.stem().string());
    if (IsBoard(stem)) {
      boards.push_back(f.string());
    } else if (auto g = GazeFromName(stem)) {
      by_angle[*g].push_back(f.string());
    } else {
      unknown.push_back(f.string());
    }
  }
  // What the names do not say, the photos may: a board is detected (its type
  // and grid; only its size in mm is left to fill in), and when no photo's name
  // gives an angle, the gaze photos are ordered by their pupils' height: the
  // middle one is 0°, the others spread evenly to ±15° above and below it,
  // each marked as estimated.
  std::optional<calib::IdentifiedBoard> seen_board;
  std::vector<std::string> estimated;
  {
    // Each photo decoded once, when first looked at.
    std::map<std::string, cv::Mat> greys;
    const auto grey = [&](const std::string& f) -> const cv::Mat& {
      auto it = greys.find(f);
      if (it == greys.end()) it = greys.emplace(f, ToGrey(LoadImage(dir / f))).first;
      return it->second;
    };
    std::vector<std::string> gaze_unknown;
    for (const std::string& f : unknown) {
      if (boards.empty()) {
        const calib::IdentifiedBoard b = calib::IdentifyBoard(grey(f));
        if (b.found) {
          boards.push_back(f);
          seen_board = b;
          continue;
        }
      }
      gaze_unknown.push_back(f);
    }
    if (!seen_board && boards.size() == 1 && command.board_file.empty()) {
      const calib::IdentifiedBoard b = calib::IdentifyBoard(grey(boards[0]));
      if (b.found) seen_board = b;
    }
    unknown = gaze_unknown;
    if (by_angle.empty() && !unknown.empty()) {
      std::vector<std::pair<double, std::string>> heights;
      std::vector<std::string> no_eye;
      for (const std::string& f : unknown) {
        if (auto h = PupilHeightPx(grey(f)))
          heights.emplace_back(*h, f);
        else
          no_eye.push_back(f);
      }
      std::stable_sort(heights.begin(), heights.end());  // highest pupils (up gaze) first
      const size_t n = heights.size();
      if (n > 0) {
        const size_t mid = (n - 1) / 2, up = mid, down = n - 1 - mid;
        for (size_t i = 0; i < n; ++i) {
          double g = 0;
          if (i < mid) g = 15.0 * static_cast<double>(mid - i) / static_cast<double>(up);
          if (i > mid) g = -15.0 * static_cast<double>(i - mid) / static_cast<double>(down);
          by_angle[g].push_back(heights[i].second);
          estimated.push_back(heights[i].second);
        }
      }
      unknown = no_eye;
    }
  }

  OrderedJson doc;
  doc["format"] = "lidcal.session/1";
  // The folder's name ("DIR/." and "DIR/" too).
  fs::path folder = fs::absolute(dir).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();
  doc["subject"] = folder.filename().string();
  OrderedJson board;
  if (!command.board_file.empty()) {
    const std::string bytes = ReadFileBytes(command.board_file, kMaxJsonBytes);
    const Json b = ParseJson(bytes, command.board_file);
    const JsonView root(b, command.board_file);
    std::vector<std::string> ignored;
    board = BoardSpecToJson(ParseBoardSpec(root, &ignored));
  } else if (seen_board && seen_board->spec.type == BoardSpec::Type::kCheckerboard) {
    board = {
        {"type", "checkerboard"},
        {"inner_corners", {seen_board->spec.checkerboard.cols, seen_board->spec.checkerboard.rows}},
        {"square_mm", "FILL IN (checkerboard square edge, mm)"}};
  } else if (seen_board) {
    const AprilTagGridSpec& g = seen_board->spec.apriltag_grid;
    char gap[120];
    std::snprintf(gap, sizeof gap, "FILL IN (mm between tags; the photo shows about %.2f tag_mm)",
                  seen_board->gap_to_tag);
    board = {
        {"type", "apriltag_grid"}, {"family", g.family},       {"cols", g.cols}, {"rows", g.rows},
        {"first_id", g.first_id},  {"tag_mm", "FILL IN (mm)"}, {"gap_mm", gap}};
  } else {
    board = {{"type", "checkerboard or apriltag_grid"},
             {"inner_corners", "FILL IN [cols, rows] (checkerboard)"},
             {"square_mm", "FILL IN (checkerboard square edge, mm)"}};
  }
  OrderedJson mb;
  if (boards.empty()) {
    mb["image"] = "FILL IN: the board photo's file name";
  } else if (boards.size() == 1) {
    mb["image"] = boards[0];
  } else {
    mb["image"] = boards;
  }
  for (const auto& [k, v] : board.items()) mb[k] = v;
  doc["board"] = mb;

  // Roles: 0° and the largest angles up and down fit the rig; the angles in
  // between validate it (as the thesis: fit at 0/±15, validate at ±7.5).
  double most_up = 0, most_down = 0;
  for (const auto& [g, f] : by_angle) {
    most_up = std::max(most_up, g);
    most_down = std::min(most_down, g);
  }
  OrderedJson images = OrderedJson::array();
  const auto add = [&](const std::vector<std::string>& f, const OrderedJson& gaze,
                       const char* role) {
    OrderedJson e;
    e["file"] = f.size() == 1 ? OrderedJson(f[0]) : OrderedJson(f);
    e["gaze_deg"] = gaze;
    if (role) e["role"] = role;
    if (std::find(estimated.begin(), estimated.end(), f[0]) != estimated.end())
      e["note"] = "gaze_deg estimated from the pupils' height (lidcal init): check";
    images.push_back(e);
  };
  if (by_angle.count(0.0)) add(by_angle[0.0], 0.0, nullptr);
  for (const auto& [g, f] : by_angle) {
    if (g == 0) continue;
    add(f, g, g == most_up || g == most_down ? nullptr : "validation");
  }
  for (const std::string& f : unknown)
    add({f}, std::string(kFillIn) + ": gaze angle in degrees, up positive", nullptr);
  doc["images"] = images;
  if (!command.rig_definition.empty()) doc["rig_definition"] = command.rig_definition;
  WriteFileAtomic(manifest, DumpJson(doc));

  out << manifest.string() << ": " << files.size() << " photo(s): " << boards.size() << " board, "
      << (files.size() - boards.size() - unknown.size() - estimated.size())
      << " with a gaze angle from the file name, " << estimated.size()
      << " estimated from the pupils, " << unknown.size() << " without\n";
  int todo = 0;
  if (!estimated.empty()) {
    err << "to check: gaze_deg of " << estimated.size()
        << " photo(s) estimated from the pupils' height (middle one 0 deg, spread to +-15 deg; "
           "each has a note)\n";
    ++todo;
  }
  if (seen_board && command.board_file.empty()) {
    err << "to fill in: board size in mm (the board's type and grid were detected in " << boards[0]
        << ")\n";
    ++todo;
  } else if (command.board_file.empty()) {
    err << "to fill in: board (type, inner_corners and square_mm, or the apriltag_grid fields; "
           "or run init again with --board BOARD.json)\n";
    ++todo;
  }
  if (boards.empty()) {
    err << "to fill in: board.image (no photo shows a board lidcal can detect, and no file name "
           "has board, checker, apriltag, chart or calib)\n";
    ++todo;
  }
  if (!unknown.empty()) {
    err << "to fill in: gaze_deg of " << unknown.size() << " photo(s), e.g. " << unknown[0] << "\n";
    ++todo;
  }
  if (!by_angle.count(0.0)) {
    err << "to fill in: no photo is named as the 0 deg one (e.g. gaze_000.jpg)\n";
    ++todo;
  }
  if (todo == 0) out << "ready: lidcal check " << manifest.string() << "\n";
  return ExitCode::kOk;
}

}  // namespace lidcal::cli
