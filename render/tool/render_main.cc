// lidcal-render: writes a rendered session with exact ground truth.
//   lidcal-render -o DIR [--seed N] [--board checkerboard|apriltag] [--spec SPEC.json] ...
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "lidcal/core/error.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/json_io.h"
#include "lidcal/render/face_mesh.h"
#include "lidcal/render/render.h"
#include "lidcal/render/sample_rig.h"

int main(int argc, char** argv) {
  using lidcal::ExitCode;
  CLI::App app{
      "lidcal-render: render a head-fixed eyelid photo session (board photo, gaze photos at "
      "0/+15/-15 deg fit and +-7.5 deg validation) with exact ground truth: writes "
      "session.json, truth.json and the images into the output folder."};
  std::string out_dir, spec_file, board = "checkerboard";
  std::uint64_t seed = 1;
  double px_per_mm = 0, head_motion_mm = -1;
  int supersamples = 0, jpeg_quality = -1;
  bool no_rois = false, sample_rig = false;
  app.add_option("-o,--out", out_dir, "Output folder (created if missing)")->required();
  app.add_option("--spec", spec_file, "Render spec JSON (lidcal.render_spec/1); flags override it");
  app.add_option("--seed", seed, "Seed: subject, board pose, noise (default 1)");
  app.add_option(
         "--board", board,
         "Board type: checkerboard (9x6, 4 mm) or apriltag (tag36h11 6x4, 5 mm tags, 1.5 mm gaps)")
      ->check(CLI::IsMember({"checkerboard", "apriltag"}));
  app.add_option("--px-per-mm", px_per_mm, "Image scale at the eyelid plane (default 14)");
  app.add_option("--head-motion-mm", head_motion_mm,
                 "Largest head shift between shots (default 0)");
  app.add_option("--supersamples", supersamples,
                 "Samples in a pixel an edge crosses: 13, 21, 34, 55, 89 (default 89)");
  app.add_option("--jpeg-quality", jpeg_quality, "JPEG quality 1..100, 0 for PNG (default 92)");
  app.add_flag("--no-rois", no_rois, "Leave the eye ROIs out of session.json");
  std::string rig_definition;
  app.add_option("--rig-definition", rig_definition,
                 "rig_definition to name in session.json (path relative to it)");
  std::string session_mesh, session_eyeballs;
  app.add_option("--mesh", session_mesh,
                 "Face mesh to name in session.json instead of a rig_definition, so that lidcal "
                 "run places the muscles (path relative to it)");
  app.add_option("--eyeballs", session_eyeballs,
                 "Eyeball mesh to name in session.json beside --mesh (path relative to it)");
  app.add_flag(
      "--sample-rig", sample_rig,
      "Write the sample rig instead of a session: face.obj (30,000 vertices) and rig_def.json");
  bool face_mesh = false;
  lidcal::render::FaceMeshSpec mesh;
  app.add_flag("--face-mesh", face_mesh,
               "Write a face mesh with both eye openings instead of a session: face.obj, eyes.obj "
               "(the eyeballs) and mesh_truth.json (canthi, margin vertices, tips, eyeballs)");
  app.add_option("--mesh-vertices", mesh.vertices,
                 "Face mesh: about this many vertices (default 20000)");
  app.add_option("--mesh-eye-shape", mesh.eye_shape, "Face mesh: base, narrow, round or hooded")
      ->check(CLI::IsMember({"base", "narrow", "round", "hooded"}));
  app.add_flag("--mesh-triangles", mesh.triangles, "Face mesh: triangles instead of quads");
  app.add_option("--mesh-units", mesh.units, "Face mesh: mm (default), cm or m")
      ->check(CLI::IsMember({"mm", "cm", "m"}));
  app.add_option("--mesh-yaw", mesh.yaw_deg, "Face mesh: head turned about y in the file, degrees");
  app.add_option("--mesh-pitch", mesh.pitch_deg, "Face mesh: head turned about x, degrees");
  app.add_option("--mesh-roll", mesh.roll_deg, "Face mesh: head turned about z, degrees");
  app.add_flag("--mesh-closed", mesh.closed,
               "Face mesh: the openings closed by caps in groups right_eye and left_eye");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : static_cast<int>(ExitCode::kUsage);
  }
  try {
    if (sample_rig) {
      std::error_code ec;
      std::filesystem::create_directories(out_dir, ec);
      const lidcal::render::SampleRig rig = lidcal::render::MakeSampleRig();
      lidcal::OutputBatch batch;
      batch.Add(std::filesystem::path(out_dir) / "face.obj", rig.obj);
      batch.Add(std::filesystem::path(out_dir) / "rig_def.json",
                lidcal::DumpJson(rig.rig_definition));
      batch.Commit();
      std::cout << "wrote face.obj and rig_def.json to " << out_dir << "\n";
      return 0;
    }
    if (face_mesh) {
      std::string why;
      if (!mesh.IsValid(&why)) {
        std::cerr << "lidcal-render: " << why << "\n";
        return static_cast<int>(ExitCode::kUsage);
      }
      std::error_code ec;
      std::filesystem::create_directories(out_dir, ec);
      const lidcal::render::FaceMesh m = lidcal::render::MakeFaceMesh(mesh);
      lidcal::OutputBatch batch;
      batch.Add(std::filesystem::path(out_dir) / "face.obj", m.face_obj);
      batch.Add(std::filesystem::path(out_dir) / "eyes.obj", m.eyeballs_obj);
      batch.Add(std::filesystem::path(out_dir) / "mesh_truth.json", lidcal::DumpJson(m.truth));
      batch.Commit();
      std::cout << "wrote face.obj (" << m.vertex_count
                << " vertices), eyes.obj and mesh_truth.json to " << out_dir << "\n";
      return 0;
    }
    lidcal::render::SessionSpec spec;
    if (!spec_file.empty()) {
      const lidcal::Json doc = lidcal::ReadJsonDocument(spec_file, "lidcal.render_spec", 1);
      spec = lidcal::render::SessionSpecFromJson(lidcal::JsonView(doc, spec_file));
    }
    if (app.count("--seed")) spec.seed = seed;
    if (app.count("--board") && board == "apriltag") {
      spec.board.type = lidcal::BoardSpec::Type::kAprilTagGrid;
      spec.board.apriltag_grid = {"tag36h11", 6, 4, 5.0, 1.5, 0};
    }
    if (px_per_mm > 0) spec.camera.px_per_mm = px_per_mm;
    if (head_motion_mm >= 0) spec.head_motion_mm = head_motion_mm;
    if (supersamples > 0) spec.supersamples = supersamples;
    if (jpeg_quality >= 0) spec.effects.jpeg_quality = jpeg_quality;
    if (no_rois) spec.write_rois = false;
    if (!rig_definition.empty()) spec.rig_definition = rig_definition;
    if (!session_mesh.empty()) spec.mesh = session_mesh;
    if (!session_eyeballs.empty()) spec.eyeballs = session_eyeballs;
    std::string why;
    if (!spec.IsValid(&why)) {
      std::cerr << "lidcal-render: " << why << "\n";
      return static_cast<int>(ExitCode::kUsage);
    }
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    const lidcal::render::RenderedSession session = lidcal::render::RenderSession(spec);
    lidcal::render::WriteSession(session, out_dir);
    std::cout << "wrote " << session.images.size() << " images, session.json and truth.json to "
              << out_dir << "\n";
    return 0;
  } catch (const lidcal::InputError& e) {
    std::cerr << "lidcal-render: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kInvalidInput);
  } catch (const lidcal::OutputError& e) {
    std::cerr << "lidcal-render: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kOutputFailed);
  } catch (const std::exception& e) {
    std::cerr << "lidcal-render: internal error: " << lidcal::OneLine(e.what()) << "\n";
    return static_cast<int>(ExitCode::kInternal);
  }
}
