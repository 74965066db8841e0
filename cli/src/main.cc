// lidcal: the command-line front end. It only parses flags into command structs
// and calls the Run functions of lidcal::cli (STYLE.md rule 1).
#include <iostream>

#include <CLI/CLI.hpp>

#include "lidcal/cli/commands.h"
#include "lidcal/core/version.h"

int main(int argc, char** argv) {
  using lidcal::ExitCode;
  CLI::App app{"lidcal " + std::string(lidcal::kVersion) +
               ": eyelid rig calibration from head-fixed gaze photos (board scale, lid "
               "measurement, muscle fit). Exit codes: 0 ok, 2 usage, 3 invalid input, 4 output "
               "failed, 5 not measurable, 70 internal error."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("lidcal ") + lidcal::kVersion + " (commit " +
                                        lidcal::kGitCommit + "), OpenCV " + lidcal::kOpenCvVersion +
                                        ", Ceres " + lidcal::kCeresVersion + ", AprilTag " +
                                        lidcal::kAprilTagVersion);

  lidcal::cli::CheckCommand check;
  CLI::App* check_app = app.add_subcommand(
      "check",
      "Load and validate a session manifest (session.json) and every photo it names, and print "
      "what it holds; or, with --image, load single photos.");
  check_app->add_option("session", check.session, "Session manifest (session.json)");
  check_app->add_option("--image", check.images, "Photo(s) to load instead of a manifest");
  check_app->add_option("--max-pixels", check.max_pixels,
                        "Largest accepted image in pixels (default 100000000)");

  lidcal::cli::CalibCommand calib;
  CLI::App* calib_app = app.add_subcommand(
      "calib",
      "Pixel-to-mm calibration from board photos: board-plane homography, mm_per_px with its "
      "sigma, and camera intrinsics from 3+ views. Writes calibration.json.");
  calib_app->add_option("session", calib.session,
                        "Session manifest: board spec and photos from it");
  calib_app->add_option("--board", calib.board_file,
                        "BOARD.json: the manifest's board object without \"image\"");
  calib_app->add_option("images", calib.images, "Board photos (with --board)");
  calib_app->add_option("-o,--output", calib.output, "Output calibration.json")->required();
  calib_app->add_option("--overlay", calib.overlay_dir,
                        "Folder for PNGs showing the detected points");
  calib_app->add_option("--max-pixels", calib.max_pixels,
                        "Largest accepted image in pixels (default 100000000)");
  calib_app->add_option("--detect-max-side", calib.options.detect_max_side_px,
                        "Checkerboards: detect on a copy reduced to this long side, refine at full "
                        "size (default 1000)");
  calib_app->add_option("--apriltag-decimate", calib.options.apriltag_decimate,
                        "AprilTag quad decimation, 0 = by photo size (default 0)");
  calib_app->add_option("--threads", calib.options.threads, "Detector threads (default 1)");
  calib_app->add_flag("--fix-aspect-ratio", calib.options.fix_aspect_ratio, "Intrinsics: fx = fy");

  lidcal::cli::MeasureCommand measure;
  CLI::App* measure_app = app.add_subcommand(
      "measure",
      "Find the eyes, pupils, upper and lower lid margins and tips in the gaze photos, register "
      "each photo to the 0 deg one, and write measurements.json (displacements in mm with "
      "--calibration).");
  measure_app->add_option("session", measure.session, "Session manifest (session.json)");
  measure_app->add_option("--image", measure.image,
                          "One photo instead of a manifest: pixels only, eyes found automatically");
  measure_app->add_option("--calibration", measure.calibration,
                          "calibration.json from lidcal calib (gives the displacements in mm)");
  measure_app->add_option("-o,--output", measure.output, "Output measurements.json")->required();
  measure_app->add_option("--overlay", measure.overlay_dir,
                          "Folder for PNGs showing pupil, margins, tips and canthi");
  measure_app->add_option("--max-pixels", measure.max_pixels,
                          "Largest accepted image in pixels (default 100000000)");
  measure_app->add_option("--cascade-dir", measure.options.finder.cascade_dir,
                          "Folder with OpenCV's haarcascade_frontalface_default.xml (default: "
                          "the opencv-data package's)");
  measure_app->add_flag("!--no-head-motion", measure.options.head.enabled,
                        "Do not register the photos on the skin (assume a perfectly fixed head)");
  measure_app
      ->add_option("--margin", measure.options.lids.margin,
                   "Which edge is the lid margin: globe (default; where the lid meets the "
                   "globe) or lash (the lash line and the wet line's lower side, as "
                   "landmark annotations such as iBUG-68 put it)")
      ->check(CLI::IsMember({"globe", "lash"}));
  measure_app
      ->add_option(
          "--side", measure.options.finder.side,
          "With --image, a photo showing one eye: which eye it is, right or left "
          "(default: reported as the right eye, with a warning that the side was not told)")
      ->check(CLI::IsMember({"right", "left"}));

  lidcal::cli::ExportCommand export_cmd;
  CLI::App* export_app = app.add_subcommand(
      "export",
      "Export a rig for DCC tools and engines: k(theta) driver curves (JSON, CSV), the mesh with "
      "one glTF morph target per muscle (.glb), and the camera as OpenCV YAML.");
  export_app->add_option("rig", export_cmd.rig, "rig.json")->required();
  export_app->add_option("mesh", export_cmd.mesh, "MESH.obj (default: the rig's mesh)");
  export_app->add_option("-o,--output", export_cmd.output_dir, "Output folder")->required();
  export_app
      ->add_option("--weights", export_cmd.weights,
                   "normalized: two morph targets per muscle (raise, lower), weights 0..1 "
                   "(default); k: one per muscle, weighted by k")
      ->check(CLI::IsMember({"normalized", "k"}));
  export_app->add_option("--calibration", export_cmd.calibration,
                         "calibration.json: also write its camera block as camera.yml");

  lidcal::cli::InitCommand init;
  CLI::App* init_app = app.add_subcommand(
      "init",
      "Write a starter session.json for a folder of photos: the board photo and gaze angles from "
      "the file names (board*, gaze_000, gaze_up15, gaze_dn15, gaze_up07p5, ...), FILL IN "
      "placeholders for the rest.");
  init_app->add_option("dir", init.dir, "Folder of photos")->required();
  init_app->add_option("--board", init.board_file, "BOARD.json for the board block");
  init_app->add_option("--rig-def", init.rig_definition,
                       "rig_definition to name (path relative to the folder)");
  init_app->add_flag("--force", init.force, "Replace an existing session.json");

  lidcal::cli::RunCommand run;
  CLI::App* run_app = app.add_subcommand(
      "run",
      "The main job: calib, measure, place (when the manifest names a face mesh), fit (when it "
      "names a rig definition or a mesh) and validate "
      "(when it has validation photos) a session folder, with overlays and report.html, into "
      "OUT_DIR.");
  run_app
      ->add_option("session", run.sessions,
                   "Session folder (holding session.json) or manifest; several, or a folder of "
                   "session folders, for a batch")
      ->required();
  run_app->add_option("-j,--jobs", run.jobs, "Batch: sessions run at once (default 1)");
  run_app->add_option("-o,--output", run.output_dir, "Output folder (created if missing)")
      ->required();
  run_app->add_flag("!--no-overlays", run.overlays,
                    "Write no overlay PNGs (the report then has no pictures)");
  run_app->add_option("--max-pixels", run.max_pixels,
                      "Largest accepted image in pixels (default 100000000)");
  run_app
      ->add_option("--margin", run.measure.lids.margin,
                   "Which edge is the lid margin: globe (default) or lash (see measure --help)")
      ->check(CLI::IsMember({"globe", "lash"}));

  lidcal::cli::FitCommand fit;
  CLI::App* fit_app = app.add_subcommand(
      "fit",
      "Fit the muscle parameter k per lid muscle and measured gaze angle (Ceres) from "
      "measurements.json and a rig definition; writes rig.json.");
  fit_app
      ->add_option("measurements", fit.measurements, "measurements.json (its displacements block)")
      ->required();
  fit_app
      ->add_option("--rig-def", fit.rig_definition,
                   "rig_def.json: where the muscles sit on the mesh")
      ->required();
  fit_app->add_option("-o,--output", fit.output, "Output rig.json")->required();
  fit_app
      ->add_option("--gaze", fit.gaze,
                   "label: the manifest's gaze angles (default); measured: the gaze check's "
                   "estimates in measurements.json")
      ->check(CLI::IsMember({"label", "measured"}));
  fit_app->add_flag("--tie-left-right", fit.options.tie_left_right,
                    "One k per lid and angle for both eyes");
  fit_app->add_option("--smooth-degree", fit.options.smooth_degree,
                      "0: k per angle (default); 2 or 3: smooth k(theta) through 0 (needs more "
                      "angles than the degree)");
  fit_app->add_option("--default-sigma-mm", fit.options.default_sigma_mm,
                      "Displacement uncertainty where measurements give none (default 0.05)");

  lidcal::cli::PlaceCommand place;
  CLI::App* place_app = app.add_subcommand(
      "place",
      "Place the lid muscles on a face mesh: find both eye openings, their canthi and margins "
      "and the eyeballs, and write the rig definition (rig_def.json) for fit.");
  place_app->add_option("mesh", place.mesh, "Face mesh (.obj) with both eye openings")->required();
  place_app->add_option("-o,--output", place.output, "Output rig_def.json")->required();
  place_app->add_option("--eyeballs", place.eyeballs,
                        "Eyeball mesh (.obj): both eyeballs, as objects, groups or separate parts");
  place_app->add_option("--units", place.options.units, "The mesh's units: mm (default), cm or m")
      ->check(CLI::IsMember({"mm", "cm", "m"}));
  place_app
      ->add_option("--model", place.options.model,
                   "Muscle model: eye_muscle (default) or waters_linear")
      ->check(CLI::IsMember({"eye_muscle", "waters_linear"}));
  place_app->add_option("--overlay", place.overlay_dir,
                        "Folder for PNGs of each eye: margins, canthi, ellipsoids, pulls, feature "
                        "points");

  lidcal::cli::DeformCommand deform;
  CLI::App* deform_app = app.add_subcommand(
      "deform",
      "Deform an OBJ mesh with a rig at a gaze angle (positions only; normals, UVs, faces kept).");
  deform_app->add_option("rig", deform.rig, "rig.json")->required();
  deform_app->add_option("mesh", deform.mesh, "Mesh (.obj)")->required();
  deform_app->add_option("--gaze-deg", deform.gaze_deg, "Gaze angle, degrees, up positive")
      ->required();
  deform_app->add_option("-o,--output", deform.output, "Output .obj")->required();
  deform_app->add_flag("--project-to-eyeball", deform.options.project_to_eyeball,
                       "Keep moved lid vertices on the eyeball sphere plus the lid thickness");
  deform_app->add_option("--lid-thickness-mm", deform.options.lid_thickness_mm,
                         "Lid thickness over the eyeball (default 1)");

  lidcal::cli::ValidateCommand validate;
  CLI::App* validate_app = app.add_subcommand(
      "validate",
      "Compare the rig's predicted lid-tip displacements with the measured ones at the "
      "validation angles (role \"validation\"); writes validation.json.");
  validate_app->add_option("rig", validate.rig, "rig.json")->required();
  validate_app->add_option("measurements", validate.measurements, "measurements.json")->required();
  validate_app->add_option("-o,--output", validate.output, "Output validation.json")->required();
  validate_app->add_option("--calibration", validate.calibration,
                           "calibration.json: also give the predicted tips in pixels");
  validate_app->add_option(
      "--overlay", validate.overlay_dir,
      "Folder for validation photos with measured (green) and predicted (red) tips");
  validate_app->add_option("--photos", validate.photos_dir,
                           "Folder of the photos (default: measurements.json's)");

  bool known = argc < 2 || argv[1][0] == '-';
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    known = known || sub->get_name() == argv[1];
  if (!known) {
    std::cerr << "lidcal: unknown subcommand '" << argv[1] << "' (see lidcal --help)\n";
    return static_cast<int>(ExitCode::kUsage);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : static_cast<int>(ExitCode::kUsage);
  }

  if (check_app->parsed()) {
    if (check.session.empty() == check.images.empty()) {
      std::cerr << "lidcal check: give a session manifest or --image FILE..., not both\n";
      return static_cast<int>(ExitCode::kUsage);
    }
    return lidcal::cli::RunGuarded(
        "check", std::cerr, [&] { return lidcal::cli::RunCheck(check, std::cout, std::cerr); });
  }
  if (export_app->parsed()) {
    return lidcal::cli::RunGuarded("export", std::cerr, [&] {
      return lidcal::cli::RunExport(export_cmd, std::cout, std::cerr);
    });
  }
  if (init_app->parsed()) {
    return lidcal::cli::RunGuarded(
        "init", std::cerr, [&] { return lidcal::cli::RunInit(init, std::cout, std::cerr); });
  }
  if (run_app->parsed()) {
    return lidcal::cli::RunGuarded("run", std::cerr,
                                   [&] { return lidcal::cli::RunRun(run, std::cout, std::cerr); });
  }
  if (measure_app->parsed()) {
    if (measure.session.empty() == measure.image.empty()) {
      std::cerr << "lidcal measure: give SESSION.json or --image FILE, not both\n";
      return static_cast<int>(ExitCode::kUsage);
    }
    if (!measure.image.empty() && !measure.calibration.empty()) {
      std::cerr << "lidcal measure: --image works in pixels only; --calibration is for a "
                   "session\n";
      return static_cast<int>(ExitCode::kUsage);
    }
    if (!measure.options.finder.side.empty() && measure.image.empty()) {
      std::cerr << "lidcal measure: --side is for --image (a session names each eye by its ROI)\n";
      return static_cast<int>(ExitCode::kUsage);
    }
    return lidcal::cli::RunGuarded("measure", std::cerr, [&] {
      return lidcal::cli::RunMeasure(measure, std::cout, std::cerr);
    });
  }
  if (fit_app->parsed()) {
    return lidcal::cli::RunGuarded("fit", std::cerr,
                                   [&] { return lidcal::cli::RunFit(fit, std::cout, std::cerr); });
  }
  if (place_app->parsed()) {
    return lidcal::cli::RunGuarded(
        "place", std::cerr, [&] { return lidcal::cli::RunPlace(place, std::cout, std::cerr); });
  }
  if (deform_app->parsed()) {
    return lidcal::cli::RunGuarded(
        "deform", std::cerr, [&] { return lidcal::cli::RunDeform(deform, std::cout, std::cerr); });
  }
  if (validate_app->parsed()) {
    return lidcal::cli::RunGuarded("validate", std::cerr, [&] {
      return lidcal::cli::RunValidate(validate, std::cout, std::cerr);
    });
  }
  if (calib_app->parsed()) {
    // CLI11 gives positionals in order: with --board every positional is a photo.
    if (!calib.board_file.empty() && !calib.session.empty()) {
      calib.images.insert(calib.images.begin(), calib.session);
      calib.session.clear();
    }
    if (calib.board_file.empty() == calib.session.empty() ||
        (!calib.board_file.empty() && calib.images.empty()) ||
        (calib.board_file.empty() && !calib.images.empty())) {
      std::cerr
          << "lidcal calib: give SESSION.json, or --board BOARD.json with one or more photos\n";
      return static_cast<int>(ExitCode::kUsage);
    }
    return lidcal::cli::RunGuarded(
        "calib", std::cerr, [&] { return lidcal::cli::RunCalib(calib, std::cout, std::cerr); });
  }
  return static_cast<int>(ExitCode::kUsage);
}
