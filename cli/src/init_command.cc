#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <optional>
#include <ostream>
#include <regex>

#include "lidcal/cli/commands.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/session.h"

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
      R"((?:^|[^a-z])(up|dn|down)[_-]?(\d+)(?:p(\d+))?(?:deg)?(?:[^0-9]|$))");
  static const std::regex signed_deg(R"((?:^|[^0-9])([+-])(\d+)(?:p(\d+))?deg)");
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

  OrderedJson doc;
  doc["format"] = "lidcal.session/1";
  doc["subject"] = fs::absolute(dir).lexically_normal().filename().string();
  OrderedJson board;
  if (!command.board_file.empty()) {
    const std::string bytes = ReadFileBytes(command.board_file, kMaxJsonBytes);
    const Json b = ParseJson(bytes, command.board_file);
    const JsonView root(b, command.board_file);
    std::vector<std::string> ignored;
    board = BoardSpecToJson(ParseBoardSpec(root, &ignored));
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
      << (files.size() - boards.size() - unknown.size()) << " with a gaze angle from "
      << "the file name, " << unknown.size() << " without\n";
  int todo = 0;
  if (command.board_file.empty()) {
    err << "to fill in: board (type, inner_corners and square_mm, or the apriltag_grid fields; "
           "or run init again with --board BOARD.json)\n";
    ++todo;
  }
  if (boards.empty()) {
    err << "to fill in: board.image (no file name has board, checker, apriltag, chart or calib)\n";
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
