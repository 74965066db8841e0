#include <iomanip>
#include <ostream>
#include <sstream>

#include "lidcal/cli/commands.h"
#include "lidcal/core/image_io.h"
#include "lidcal/core/session.h"

namespace lidcal::cli {
namespace {

std::string Describe(const ImageInfo& info) {
  std::ostringstream s;
  s << info.width << "x" << info.height << " " << ImageFormatName(info.format) << ", "
    << info.bit_depth << "-bit, " << info.channels
    << (info.channels == 1 ? " channel" : " channels");
  if (info.orientation != 1) s << ", orientation " << info.orientation << " applied";
  return s.str();
}

std::string DescribeBoard(const BoardSpec& b) {
  std::ostringstream s;
  if (b.type == BoardSpec::Type::kCheckerboard) {
    s << "checkerboard, " << b.checkerboard.cols << "x" << b.checkerboard.rows << " inner corners, "
      << b.checkerboard.square_mm << " mm squares";
  } else {
    const AprilTagGridSpec& g = b.apriltag_grid;
    s << "AprilTag grid " << g.family << ", " << g.cols << "x" << g.rows << " tags (ids "
      << g.first_id << ".." << g.first_id + g.cols * g.rows - 1 << "), " << g.tag_mm << " mm tags, "
      << g.gap_mm << " mm gaps";
  }
  return s.str();
}

std::string DescribeRoi(const RoiPx& r) {
  std::ostringstream s;
  s << "[" << r.x << ", " << r.y << ", " << r.w << ", " << r.h << "]";
  return s.str();
}

}  // namespace

int RunGuarded(const std::string& name, std::ostream& err, const std::function<ExitCode()>& body) {
  try {
    return static_cast<int>(body());
  } catch (const InputError& e) {
    err << "lidcal " << name << ": " << e.what() << "\n";
    return static_cast<int>(ExitCode::kInvalidInput);
  } catch (const OutputError& e) {
    err << "lidcal " << name << ": " << e.what() << "\n";
    return static_cast<int>(ExitCode::kOutputFailed);
  } catch (const std::bad_alloc&) {
    err << "lidcal " << name << ": out of memory\n";
    return static_cast<int>(ExitCode::kInternal);
  } catch (const std::exception& e) {
    err << "lidcal " << name << ": internal error: " << OneLine(e.what()) << "\n";
    return static_cast<int>(ExitCode::kInternal);
  }
}

ExitCode RunCheck(const CheckCommand& command, std::ostream& final_out, std::ostream& err) {
  // The report is printed only once everything has loaded: no partial output.
  std::ostringstream out;
  ImageLoadOptions image_options;
  image_options.max_pixels = command.max_pixels;
  std::string why;
  if (!image_options.IsValid(&why)) throw InputError("--max-pixels", "", why);

  if (command.session.empty()) {
    for (const std::string& path : command.images) {
      const Image image = LoadImage(path, image_options);
      out << path << ": " << Describe(image.info) << "\n";
    }
    final_out << out.str();
    return ExitCode::kOk;
  }

  SessionLoadOptions options;
  options.image = image_options;
  const Session s = LoadSession(command.session, options);
  // Decode every photo fully: a header can be intact while the data is cut off.
  std::vector<std::string> lines;
  for (const auto& p : s.board_images) {
    lines.push_back("  " + p.filename().string() + "  " +
                    Describe(LoadImage(p, image_options).info));
  }
  for (const std::string& w : s.warnings) err << "warning: " << w << "\n";
  out << "session   " << command.session << "\n";
  out << "subject   " << (s.subject.empty() ? "(not given)" : s.subject) << "\n";
  out << "board     " << DescribeBoard(s.board) << "; " << s.board_images.size()
      << (s.board_images.size() == 1 ? " photo" : " photos") << "\n";
  for (const std::string& l : lines) out << l << "\n";
  int fit = 0, validation = 0;
  for (const GazeEntry& g : s.images) (g.role == ImageRole::kFit ? fit : validation)++;
  out << "gaze      " << s.images.size() << " angles (" << fit << " fit, " << validation
      << " validation), " << s.image_width << "x" << s.image_height << " px\n";
  for (const GazeEntry& g : s.images) {
    for (const auto& p : g.files) {
      const Image image = LoadImage(p, image_options);
      std::ostringstream deg;
      deg << std::showpos << g.gaze_deg << " deg";
      out << "  " << std::left << std::setw(11) << deg.str() << std::setw(11)
          << ImageRoleName(g.role) << p.filename().string() << "  " << Describe(image.info) << "\n";
    }
  }
  out << "eyes      right " << (s.eyes.right ? "roi " + DescribeRoi(*s.eyes.right) : "automatic")
      << ", left " << (s.eyes.left ? "roi " + DescribeRoi(*s.eyes.left) : "automatic") << "\n";
  out << "rig       "
      << (s.rig_definition ? s.rig_definition->string()
          : s.mesh         ? "placed on the mesh " + s.mesh->string() + " (" + s.mesh_units + ")"
                           : std::string("(none)"))
      << "\n";
  out << "ok: the session is valid\n";
  final_out << out.str();
  return ExitCode::kOk;
}

}  // namespace lidcal::cli
