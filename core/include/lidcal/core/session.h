// The session manifest (`session.json`, DESIGN.md "Session manifest").
//
// LoadSession reads and fully validates a manifest: format, board spec complete
// and positive, exactly one 0° image, no angle twice within a role, every file
// present and a readable image of one common size (one fixed camera), eye ROIs
// inside the image and on the right sides (the subject's right eye appears on the
// image left). Every problem is an InputError naming the file and the field.
// Unknown fields are not errors; they are returned as warnings.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lidcal/core/image_io.h"
#include "lidcal/core/json_io.h"

namespace lidcal {

// A checkerboard: `cols` × `rows` inner corners, squares `square_mm` wide.
struct CheckerboardSpec {
  int cols = 0;
  int rows = 0;
  double square_mm = 0;
};

// A grid of AprilTags. Tag (c, r) (column c from the left, row r from the top)
// has id first_id + r * cols + c. `tag_mm` is the edge of the black border,
// `gap_mm` the white space between neighbouring tags' black borders.
struct AprilTagGridSpec {
  std::string family = "tag36h11";
  int cols = 0;
  int rows = 0;
  double tag_mm = 0;
  double gap_mm = 0;
  int first_id = 0;
};

struct BoardSpec {
  enum class Type { kCheckerboard, kAprilTagGrid };
  Type type = Type::kCheckerboard;
  CheckerboardSpec checkerboard;   // when type == kCheckerboard
  AprilTagGridSpec apriltag_grid;  // when type == kAprilTagGrid
};

// Families the AprilTag 3 library ships, with their number of codes.
struct AprilTagFamilyInfo {
  const char* name;
  int codes;
};
const std::vector<AprilTagFamilyInfo>& AprilTagFamilies();

// Parses and validates a board object (the manifest's `board` without `image`,
// or a BOARD.json file's root). Unknown members are appended to `warnings`.
BoardSpec ParseBoardSpec(const JsonView& board, std::vector<std::string>* warnings);
OrderedJson BoardSpecToJson(const BoardSpec& board);

enum class ImageRole { kFit, kValidation };
const char* ImageRoleName(ImageRole role);

// One gaze angle: one or more photos (`file` may be a string or a list).
struct GazeEntry {
  std::vector<std::filesystem::path> files;  // resolved against the manifest's folder
  double gaze_deg = 0;                       // upward positive
  ImageRole role = ImageRole::kFit;
};

// An eye's region of interest in pixels: columns [x, x + w), rows [y, y + h).
struct RoiPx {
  double x = 0, y = 0, w = 0, h = 0;
};

struct EyeRois {
  std::optional<RoiPx> right;  // the subject's right eye: image left
  std::optional<RoiPx> left;
};

struct Session {
  std::filesystem::path manifest_path;
  std::string subject;
  BoardSpec board;
  std::vector<std::filesystem::path> board_images;
  std::vector<GazeEntry> images;  // in manifest order
  EyeRois eyes;
  std::optional<std::filesystem::path> rig_definition;
  // Instead of a rig definition: the face mesh (and optionally its eyeballs)
  // that `run` places the muscles on (lidcal place), in `mesh_units`.
  std::optional<std::filesystem::path> mesh, eyeballs;
  std::string mesh_units = "mm";
  int image_width = 0;  // common size of the gaze photos (after orientation)
  int image_height = 0;
  std::vector<std::string>
      warnings;  // e.g. "session.json: images[0].gaze: unknown field (ignored)"

  // The entry with gaze_deg == 0 (there is exactly one).
  const GazeEntry& Neutral() const;
};

struct SessionLoadOptions {
  ImageLoadOptions image;  // limits used when reading image headers
  // Gaze angles outside [-max_abs_gaze_deg, max_abs_gaze_deg] are rejected.
  double max_abs_gaze_deg = 60;
  bool IsValid(std::string* why) const;
};

// Reads and validates `path`. Throws InputError.
Session LoadSession(const std::filesystem::path& path, const SessionLoadOptions& options = {});

}  // namespace lidcal
