// lidcal place: the lid muscles placed on a face mesh (place.h).
#include <filesystem>
#include <ostream>

#include <opencv2/imgcodecs.hpp>

#include "lidcal/cli/commands.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/json_io.h"
#include "lidcal/place/mesh_topology.h"
#include "lidcal/place/place.h"
#include "place_overlay.h"

namespace lidcal::cli {
namespace fs = std::filesystem;

ExitCode RunPlace(const PlaceCommand& command, std::ostream& out, std::ostream& err) {
  std::string why;
  if (!command.options.IsValid(&why)) throw InputError("command line", "", why);
  const place::MeshTopology mesh =
      place::ParseObjTopology(ReadFileBytes(command.mesh), command.mesh);
  std::optional<place::MeshTopology> eyeballs;
  if (!command.eyeballs.empty())
    eyeballs = place::ParseObjTopology(ReadFileBytes(command.eyeballs), command.eyeballs);
  // The rig definition names the mesh relative to its own folder.
  const fs::path out_dir = fs::absolute(command.output).parent_path();
  const std::string mesh_name =
      fs::absolute(command.mesh).lexically_relative(out_dir).generic_string();
  const place::PlaceResult r =
      place::PlaceMuscles(mesh, eyeballs ? &*eyeballs : nullptr, mesh_name, command.options);
  if (!r.ok) {
    err << "lidcal place: " << command.mesh << ": " << r.reason << "\n";
    return ExitCode::kNotMeasurable;
  }
  for (const std::string& w : r.warnings) err << "warning: " << command.mesh << ": " << w << "\n";
  OutputBatch batch;
  batch.Add(command.output, DumpJson(r.rig_definition));
  if (!command.overlay_dir.empty()) {
    std::error_code ec;
    fs::create_directories(command.overlay_dir, ec);
    for (const bool right : {true, false}) {
      std::vector<unsigned char> png;
      cv::imencode(".png", DrawPlacement(mesh, r, right), png);
      batch.Add(fs::path(command.overlay_dir) / (right ? "place_right.png" : "place_left.png"),
                std::string(png.begin(), png.end()));
    }
  }
  batch.Commit();
  const auto eye = [&](const char* side, const place::PlacedEye& e) {
    out << "  " << side << " eye (" << e.opening << "): fissure "
        << e.fissure_width * command.options.MmPerUnit() << " mm, " << e.upper_margin.size()
        << " upper and " << e.lower_margin.size() << " lower margin vertices, tips at vertices "
        << e.upper_tip + 1 << " and " << e.lower_tip + 1 << " (1-based, as in the OBJ), eyeball "
        << e.eyeball << " (radius " << e.eyeball_radius * command.options.MmPerUnit() << " mm)\n";
  };
  out << command.output << ": 4 " << command.options.model << " muscles placed on " << command.mesh
      << " (" << mesh.vertices.size() << " vertices, " << command.options.units << ")\n";
  eye("right", r.right);
  eye("left", r.left);
  return ExitCode::kOk;
}

}  // namespace lidcal::cli
