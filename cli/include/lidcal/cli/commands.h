// The `lidcal` subcommands as typed command structs and Run functions
// (STYLE.md rule 1: main only parses flags; tests call these directly).
// Each Run function writes its report to `out`, warnings to `err`, and returns
// an ExitCode; problems with inputs are thrown as InputError/OutputError and
// turned into one line and an exit code by RunGuarded.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include "lidcal/calib/calib.h"
#include "lidcal/core/error.h"
#include "lidcal/core/json_io.h"
#include "lidcal/fit/deformer.h"
#include "lidcal/fit/fit.h"
#include "lidcal/measure/measure.h"
#include "lidcal/place/place.h"

namespace lidcal::cli {

// lidcal check SESSION.json | lidcal check --image FILE...
// Loads and validates a session manifest (decoding every image it names) or
// individual images, and prints what they hold.
struct CheckCommand {
  std::string session;              // manifest path, or empty with `images`
  std::vector<std::string> images;  // image paths (--image)
  std::int64_t max_pixels = 100'000'000;
};
ExitCode RunCheck(const CheckCommand& command, std::ostream& out, std::ostream& err);

// lidcal calib SESSION.json -o calibration.json [--overlay DIR]
// lidcal calib --board BOARD.json IMAGE... -o calibration.json [--overlay DIR]
// Detects the board in every photo and writes calibration.json (DESIGN.md),
// plus one overlay PNG per photo into DIR, all or nothing. A board that is not
// found in the first photo is an outcome: one line, exit 5, nothing written.
struct CalibCommand {
  std::string session;              // manifest, or empty with board_file + images
  std::string board_file;           // BOARD.json: the manifest's board object without "image"
  std::vector<std::string> images;  // board photos (with board_file)
  std::string output;               // -o
  std::string overlay_dir;          // --overlay (created if missing)
  calib::CalibOptions options;
  std::int64_t max_pixels = 100'000'000;
};
ExitCode RunCalib(const CalibCommand& command, std::ostream& out, std::ostream& err);

// lidcal measure SESSION.json [--calibration calibration.json] -o measurements.json
// lidcal measure --image FACE.jpg -o measurements.json
// Finds the eyes (manifest ROIs, or automatically), the pupil, both lid margins
// and tips in every gaze photo, registers each photo to the 0° photo, and writes
// measurements.json (DESIGN.md) with displacements in mm when a calibration is
// given; --overlay DIR adds one PNG per photo, all or nothing. When no lid tip
// at all can be measured in the 0° photo (or the --image photo) that is an
// outcome: one line, exit 5, nothing written.
struct MeasureCommand {
  std::string session;      // manifest, or empty with `image`
  std::string image;        // --image: one photo, pixels only, eyes found automatically
  std::string calibration;  // --calibration (optional: without it no displacements)
  std::string output;       // -o
  std::string overlay_dir;  // --overlay (created if missing)
  measure::MeasureOptions options;
  std::int64_t max_pixels = 100'000'000;
};
ExitCode RunMeasure(const MeasureCommand& command, std::ostream& out, std::ostream& err);

// lidcal fit measurements.json --rig-def rig_def.json -o rig.json
// Fits k per muscle and measured angle (role fit) and writes rig.json.
struct FitCommand {
  std::string measurements;
  std::string rig_definition;
  std::string output;
  fit::FitOptions options;
  // "label": the manifest's gaze angles; "measured": the gaze check's
  // estimates (measurements.json's gaze_estimated_deg).
  std::string gaze = "label";
};
ExitCode RunFit(const FitCommand& command, std::ostream& out, std::ostream& err);

// lidcal place MESH.obj -o rig_def.json [--eyeballs EYES.obj] [--units mm|cm|m]
//   [--model eye_muscle|waters_linear] [--overlay DIR]
// Finds both eye openings of the face mesh, their canthi and margins, the
// eyeballs, and places the four lid muscles (place.h); writes the rig
// definition, naming MESH.obj relative to its folder. No pair of openings:
// exit 5 with the reason.
struct PlaceCommand {
  std::string mesh;
  std::string eyeballs;
  std::string output;
  std::string overlay_dir;  // PNGs of each eye's placement (place_right.png, place_left.png)
  place::PlaceOptions options;
};
ExitCode RunPlace(const PlaceCommand& command, std::ostream& out, std::ostream& err);

// lidcal deform rig.json MESH.obj --gaze-deg 7.5 -o out.obj
struct DeformCommand {
  std::string rig;
  std::string mesh;
  double gaze_deg = 0;
  std::string output;
  fit::DeformerOptions options;
};
ExitCode RunDeform(const DeformCommand& command, std::ostream& out, std::ostream& err);

// lidcal validate rig.json measurements.json -o validation.json
// Predicts each validation displacement from the rig and reports the errors.
// With --calibration, each comparison also gets the predicted tip in pixels
// (the 0° tip moved by the predicted displacement on the board plane); with
// --overlay DIR, every validation photo is drawn with its measured tips (green
// circles) and the predicted ones (red crosses). Photos are looked up in
// --photos (default: the folder of measurements.json).
struct ValidateCommand {
  std::string rig;
  std::string measurements;
  std::string output;
  std::string calibration;
  std::string overlay_dir;
  std::string photos_dir;
  std::int64_t max_pixels = 100'000'000;
};
ExitCode RunValidate(const ValidateCommand& command, std::ostream& out, std::ostream& err);

// lidcal run SESSION_DIR -o OUT_DIR [--no-overlays]
// lidcal run SESSION_DIR... -o OUT_DIR [-j N]    (batch)
// The main job: calib -> measure -> fit (when the manifest names a rig
// definition) -> validate (when there are validation photos), writing
// calibration.json, measurements.json, rig.json, validation.json, overlays/
// and report.html into OUT_DIR. A stage that fails stops the run with its
// reason and exit code; the files written before it stay valid. SESSION_DIR is
// a folder holding session.json, or the manifest itself.
// Batch: several sessions, or one folder whose subfolders are sessions. Each
// goes to OUT_DIR/<its folder name>/ (with run.log), N at a time; one failing
// does not stop the others. Progress goes to `err` (a live line on a
// terminal), a summary table of every session to `out`; the exit code is the
// first failure's, 0 when all succeed.
struct RunCommand {
  std::vector<std::string> sessions;
  std::string output_dir;
  bool overlays = true;
  int jobs = 1;
  calib::CalibOptions calib;
  measure::MeasureOptions measure;
  fit::FitOptions fit;
  std::int64_t max_pixels = 100'000'000;
};
ExitCode RunRun(const RunCommand& command, std::ostream& out, std::ostream& err);

// lidcal init DIR [--board BOARD.json] [--rig-def PATH] [--force]
// Writes a starter DIR/session.json for a folder of photos. File names give:
//   the board photo(s): the name contains board, checker, apriltag, aprilgrid,
//     chart or calib;
//   the gaze angle: up15 / dn15 / down15 (also up_15, up15deg; p or . for a
//     decimal point: up07p5 = up07.5 = +7.5), or +15deg / -7p5deg, or 0, 000, neutral,
//     straight, centre, front for 0 deg (case-insensitive).
// Several photos at one angle become one entry with a file list. Roles: 0 deg
// and the largest angles up and down are fit; angles in between are
// validation. Where no name says, the photos do: the board photo is the one
// where calib::IdentifyBoard sees a board (type and grid filled in, the mm
// left), and when no name gives an angle the gaze photos are ordered by their
// pupils' height (the middle one 0 deg, the rest spread evenly to +-15 deg,
// each with a "note" to check it). What is still unknown is written as a
// "FILL IN ..." string, which lidcal check then reports by field.
struct InitCommand {
  std::string dir;
  std::string board_file;      // --board: BOARD.json for the board block
  std::string rig_definition;  // --rig-def: written as rig_definition (relative to DIR)
  bool force = false;          // replace an existing session.json
};
ExitCode RunInit(const InitCommand& command, std::ostream& out, std::ostream& err);

// lidcal export rig.json [MESH.obj] -o OUT_DIR [--calibration calibration.json]
// The rig for the tools riggers use, so Blender, Maya or an engine can drive
// the lids from the eye's pitch without lidcal: driver_curves.json and .csv
// (k(θ) per muscle; linear, clamped), rig_morphs.glb (glTF 2.0 binary: the
// mesh in metres with each muscle's unit displacement field as a morph
// target named in extras.targetNames; weights k(θ) reproduce `deform` without
// --project-to-eyeball), and with --calibration camera.yml (the camera block
// as OpenCV FileStorage YAML). The mesh defaults to the rig's "mesh", taken
// relative to rig.json's folder.
struct ExportCommand {
  std::string rig;
  std::string mesh;
  std::string output_dir;
  std::string calibration;
  // "normalized": two targets per muscle (at the table's largest and smallest
  // k), weights in 0..1; "k": one unit target per muscle, weighted by k.
  std::string weights = "normalized";
};
ExitCode RunExport(const ExportCommand& command, std::ostream& out, std::ostream& err);

// The provenance block every output carries: tool version, SHA-256 of each
// input (name → hash, in the order given) and the effective options.
OrderedJson Provenance(const std::vector<std::pair<std::string, std::string>>& input_sha256,
                       const OrderedJson& options);

// Runs `body`, printing "lidcal <name>: <one-line reason>" to `err` for an
// InputError (exit 3), OutputError (4) or any other exception (70).
int RunGuarded(const std::string& name, std::ostream& err, const std::function<ExitCode()>& body);

}  // namespace lidcal::cli
